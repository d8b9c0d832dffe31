"""Small valid inputs for every command (a dataset, a checkpoint, a training config, images, boxes, COCO,
MEBOW, persons.json, TUD), from which the malformed-input table derives its broken copies."""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.dataset.imageio import encode_image
from pedrec.dataset.testing import make_dataset

W, H = 96, 72


@dataclass(frozen=True)
class World:
    root: Path
    ds: Path  # a PedRec dataset: 4 frames, 2 persons each, 2 shards
    ckpt: Path  # an untrained tiny PedRecNet checkpoint (64x64, resnet18)
    config: Path  # a training config: ds, tiny model, 1 epoch of 2 steps, no validation
    images: Path  # a.png, b.png
    boxes: Path  # persons.json-style boxes for images/
    coco: Path  # a COCO keypoints file with images beside it (a.png, b.png)
    mebow: Path  # MEBOW labels of coco's annotations
    persons: Path  # a persons.json with images beside it
    tud: Path  # a TUD multiview folder (test split)


def _image(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.integers(0, 255, (H, W, 3), dtype=np.uint8)


def write_png(path: Path, seed: int = 0) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(encode_image(_image(seed)))
    return path


def _keypoints() -> list[float]:
    kp = []
    for j in range(17):
        kp += [20.0 + j, 10.0 + 3 * j, 2]
    return kp


def coco_dict() -> dict:
    return {
        "images": [{"id": 1, "file_name": "a.png", "width": W, "height": H},
                   {"id": 2, "file_name": "b.png", "width": W, "height": H}],
        "annotations": [
            {"id": 10, "image_id": 1, "category_id": 1, "iscrowd": 0, "bbox": [10.0, 5.0, 40.0, 60.0], "area": 2400.0,
             "keypoints": _keypoints(), "num_keypoints": 17},
            {"id": 11, "image_id": 2, "category_id": 1, "iscrowd": 0, "bbox": [30.0, 8.0, 30.0, 50.0], "area": 1500.0,
             "keypoints": _keypoints(), "num_keypoints": 17},
        ],
        "categories": [{"id": 1, "name": "person"}],
    }


def persons_list() -> list[dict]:
    return [
        {"id": "p0", "image": "images/a.png", "bbox": [10.0, 5.0, 40.0, 60.0], "keypoints_coco17": [
            [20.0 + j, 10.0 + 3 * j, 2] for j in range(17)], "keypoints_occlusion_labelled": True},
        {"id": "p1", "image": "images/b.png", "bbox": [30.0, 8.0, 30.0, 50.0]},
    ]


TUD_AL = """<?xml version="1.0"?>
<annotationlist>
<annotation><image><name>test/00001.png</name></image>
<annorect><x1>10</x1><y1>5</y1><x2>50</x2><y2>65</y2></annorect>
<annorect><x1>55</x1><y1>5</y1><x2>90</x2><y2>60</y2></annorect></annotation>
<annotation><image><name>test/00002.png</name></image>
<annorect><x1>20</x1><y1>10</y1><x2>60</x2><y2>70</y2></annorect></annotation>
</annotationlist>
"""
TUD_CSV = "image,angle\ntest_00001.png,10\ntest_00001.png,200\ntest_00002.png,90\n"


def tiny_checkpoint(path: Path, **model) -> Path:
    import torch

    from pedrec.nn import checkpoint
    from pedrec.nn.config import ModelConfig
    from pedrec.nn.model import PedRecNet

    torch.manual_seed(0)
    cfg = ModelConfig(**{"backbone": "resnet18", "input_height": 64, "input_width": 64, "deconv_channels": 8,
                         **model})
    return checkpoint.save(path, PedRecNet(cfg), cfg, {"epoch": 1})


def train_config_dict(ds: Path) -> dict:
    return {
        "name": "tiny", "seed": 1, "out": "run", "device": "cpu", "precision": "fp32", "channels_last": False,
        "tensorboard": False,
        "data": {"train": [{"path": str(ds), "name": "sim"}], "val": [], "batch_size": 2, "val_batch_size": 2,
                 "epoch_size": 4, "workers": 0},
        "model": {"backbone": "resnet18", "input_height": 64, "input_width": 64, "deconv_channels": 8},
        "augment": {"enabled": False},
        "stages": [{"name": "all", "frozen_epochs": 0, "unfrozen_epochs": 1}],
        "lr_find": {"steps": 3},
    }


def build_world(root: Path) -> World:
    import yaml

    root.mkdir(parents=True, exist_ok=True)
    ds = make_dataset(root / "ds", frames=4, persons_per_frame=2, shards=2, width=W, height=H, seed=1)
    ckpt = tiny_checkpoint(root / "ckpt" / "tiny.pt")
    config = root / "train.yaml"
    config.write_text(yaml.safe_dump(train_config_dict(ds)))
    images = root / "images"
    write_png(images / "a.png", 1)
    write_png(images / "b.png", 2)
    boxes = root / "boxes.json"
    boxes.write_text(json.dumps([{"image": "a.png", "bbox": [10, 5, 40, 60], "score": 0.9},
                                 {"image": "b.png", "bbox": [30, 8, 30, 50]}]))
    coco_dir = root / "coco"
    write_png(coco_dir / "a.png", 3)
    write_png(coco_dir / "b.png", 4)
    coco = coco_dir / "ann.json"
    coco.write_text(json.dumps(coco_dict()))
    mebow = coco_dir / "mebow.json"
    mebow.write_text(json.dumps({"1_10": 45, "2_11": 270}))
    pdir = root / "real"
    write_png(pdir / "images" / "a.png", 5)
    write_png(pdir / "images" / "b.png", 6)
    persons = pdir / "persons.json"
    persons.write_text(json.dumps(persons_list()))
    tud = root / "tud"
    write_png(tud / "test" / "00001.png", 7)
    write_png(tud / "test" / "00002.png", 8)
    (tud / "viewpoints_test.al").write_text(TUD_AL)
    (tud / "finalMeanAnnotationTUD.csv").write_text(TUD_CSV)
    return World(root, ds, ckpt, config, images, boxes, coco, mebow, persons, tud)


def copy_tree(src: Path, dst: Path) -> Path:
    shutil.copytree(src, dst)
    return dst
