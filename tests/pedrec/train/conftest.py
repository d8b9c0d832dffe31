"""Tiny datasets and configs for the training tests (tiny backbone input, a couple of steps per epoch)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from pedrec.config import deep_merge, from_dict
from pedrec.dataset.testing import make_dataset
from pedrec.train.config import TrainConfig

TINY_MODEL = {"backbone": "resnet18", "input_height": 64, "input_width": 32, "deconv_channels": 8}


@pytest.fixture(scope="session", autouse=True)
def _one_thread():
    torch.set_num_threads(1)  # the test machine's cores are shared; oversubscribed OpenMP crawls


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory) -> Path:
    return make_dataset(tmp_path_factory.mktemp("train_ds") / "ds", frames=6, persons_per_frame=2, seed=3)


@pytest.fixture(scope="session")
def tiny_dataset_b(tmp_path_factory) -> Path:
    return make_dataset(tmp_path_factory.mktemp("train_ds_b") / "ds_b", frames=4, persons_per_frame=1, seed=4)


def tiny_config_dict(dataset: Path, **overrides) -> dict:
    base = {
        "name": "tiny",
        "seed": 5,
        "precision": "fp32",
        "channels_last": False,
        "tensorboard": False,
        "data": {
            "train": [{"path": str(dataset), "name": "sim"}],
            "val": [{"path": str(dataset), "name": "val", "max_samples": 4}],
            "batch_size": 2,
            "val_batch_size": 4,
            "epoch_size": 4,
            "workers": 0,
        },
        "model": dict(TINY_MODEL),
        "stages": [{"name": "all", "frozen_epochs": 1, "unfrozen_epochs": 1, "lr": 1e-3}],
    }
    return deep_merge(base, overrides)


@pytest.fixture
def tiny_config(tiny_dataset):
    def make(**overrides) -> TrainConfig:
        return from_dict(tiny_config_dict(tiny_dataset, **overrides), TrainConfig)

    return make
