"""Evaluation: numpy-only metrics (MPJPE, P-MPJPE, orientation, PCK, visibility), COCO keypoint AP and tables."""
