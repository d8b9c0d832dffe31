"""A tiny batch overfits: the summed task loss falls by >= 90% within a few hundred CPU steps."""

from __future__ import annotations

import pytest
import torch

from pedrec.nn.config import ModelConfig
from pedrec.nn.losses import PedRecLoss
from pedrec.nn.model import PedRecNet

from .conftest import make_batch


def _task_sum(model: PedRecNet, loss: PedRecLoss, images: torch.Tensor, batch: dict) -> float:
    model.eval()  # no dropout, running BN statistics
    with torch.no_grad():
        parts = loss.task_losses(model(images), batch)
    model.train()
    return sum(float(parts[t]) for t in ("joints_2d", "joints_3d", "visibility", "orientation"))


@pytest.mark.slow
def test_tiny_batch_overfits():
    torch.manual_seed(0)
    cfg = ModelConfig(backbone="resnet18", input_height=64, input_width=64, deconv_channels=32)
    model = PedRecNet(cfg)
    loss = PedRecLoss.from_config(cfg)
    images = torch.randn(4, 3, 64, 64, generator=torch.Generator().manual_seed(1))
    batch = make_batch(4, seed=2)
    batch["joints_2d_valid"][:, ::3] = False  # a mix of labelled and unlabelled joints and orientations
    batch["joints_2d"][~batch["joints_2d_valid"]] = float("nan")
    batch["has_head_theta"][1] = False
    batch["head_orientation"][1, 0] = float("nan")
    params = list(model.parameters()) + list(loss.parameters())
    opt = torch.optim.AdamW(params, lr=2e-3, weight_decay=0.0)
    start = _task_sum(model, loss, images, batch)
    steps, end = 0, start
    while steps < 400:
        for _ in range(25):
            opt.zero_grad(set_to_none=True)
            total, _ = loss(model(images), batch)
            total.backward()
            opt.step()
        steps += 25
        end = _task_sum(model, loss, images, batch)
        if end <= 0.1 * start:
            break
    print(f"overfit: {start:.3f} -> {end:.3f} in {steps} steps")
    assert end <= 0.1 * start, f"task loss {start:.3f} -> {end:.3f} after {steps} steps"
