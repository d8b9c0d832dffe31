"""Fixtures shared by the pedrec tests: untrained tiny checkpoints and one torch thread for a module."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest


@pytest.fixture(scope="module")
def one_torch_thread():
    """Tiny models run far faster on one thread on a shared CPU; restored afterwards."""
    import torch

    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


@pytest.fixture(scope="module")
def make_tiny_checkpoint(tmp_path_factory) -> Callable[..., Path]:
    """make(orientation_frame="camera") -> the path of an untrained ResNet-18 PedRecNet (64x64 input, 8 deconv
    channels, weights seeded with 0) saved by pedrec.nn.checkpoint.save."""

    def make(orientation_frame: str = "camera") -> Path:
        import torch

        from pedrec.nn import checkpoint
        from pedrec.nn.config import ModelConfig
        from pedrec.nn.model import PedRecNet

        torch.manual_seed(0)
        cfg = ModelConfig(backbone="resnet18", input_height=64, input_width=64, deconv_channels=8,
                          orientation_frame=orientation_frame)
        path = tmp_path_factory.mktemp("ckpt") / f"tiny_{orientation_frame}.pt"
        return checkpoint.save(path, PedRecNet(cfg), cfg, {"epoch": 1})

    return make


@pytest.fixture(scope="module")
def tiny_checkpoint(make_tiny_checkpoint) -> Path:
    return make_tiny_checkpoint()
