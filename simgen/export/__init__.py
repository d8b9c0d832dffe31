"""Exports of PedRec-format datasets to other tools' formats: COCO keypoints JSON and USD scenes."""
