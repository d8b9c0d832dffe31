"""pedrec.nn.losses: hand-computed values, masking, skipping, uncertainty weighting, NaN safety."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import torch

from pedrec import codecs
from pedrec.nn.losses import (
    PedRecLoss,
    circular_l1,
    joints_l1,
    masked_mean,
    orientation_bins_ce,
    orientation_softargmax_l1,
    visibility_bce,
)
from pedrec.nn.model import PedRecNet, PedRecOutput

from .conftest import make_batch

FLAG_GROUPS = (
    "joints_2d_valid",
    "joints_3d_valid",
    "visibility_supported",
    "has_body_theta",
    "has_body_phi",
    "has_head_theta",
    "has_head_phi",
)


def fake_outputs(b: int, seed: int = 1, requires_grad: bool = False) -> PedRecOutput:
    """Random model-like outputs as leaf tensors."""
    g = torch.Generator().manual_seed(seed)
    shapes = {
        "joints_2d": (b, 26, 2),
        "joints_3d": (b, 26, 3),
        "visibility": (b, 26),
        "visibility_logits": (b, 26),
        "orientation": (b, 2, 2),
        "body_theta_logits": (b, 180),
        "body_phi_logits": (b, 360),
        "head_theta_logits": (b, 180),
        "head_phi_logits": (b, 360),
    }
    return PedRecOutput(**{k: torch.rand(s, generator=g).requires_grad_(requires_grad) for k, s in shapes.items()})


def test_joints_l1_hand_computed():
    pred = torch.tensor([[[0.1, 0.2], [0.5, 0.5], [0.0, 1.0]]])
    target = torch.tensor([[[0.2, 0.4], [0.9, 0.1], [float("nan"), float("nan")]]])
    valid = torch.tensor([[True, True, False]])
    # joint 0: (0.1 + 0.2) / 2 = 0.15; joint 1: (0.4 + 0.4) / 2 = 0.4; joint 2 ignored (NaN target)
    assert float(joints_l1(pred, target, valid)) == pytest.approx((0.15 + 0.4) / 2)
    assert joints_l1(pred, target, torch.zeros(1, 3, dtype=torch.bool)) is None


def test_visibility_bce_hand_computed():
    logits = torch.tensor([[0.0, 2.0, 5.0]])
    target = torch.tensor([[1.0, 0.0, float("nan")]])
    supported = torch.tensor([[1.0, 1.0, 0.0]])  # 0/1 numbers work as flags
    expected = (math.log(2.0) + math.log(1.0 + math.e**2)) / 2
    assert float(visibility_bce(logits, target, supported)) == pytest.approx(expected, rel=1e-6)


def test_circular_l1_values_and_seam():
    pred = torch.tensor([0.99, 0.25, 0.1, 0.01, 0.5])
    target = torch.tensor([0.01, 0.75, 0.3, 0.99, 0.5])
    torch.testing.assert_close(circular_l1(pred, target), torch.tensor([0.02, 0.5, 0.2, 0.02, 0.0]))


def test_orientation_l1_phi_at_seam_and_partial_labels():
    out = fake_outputs(2)
    orientation = torch.tensor([[[0.5, 0.99], [0.2, 0.4]], [[0.1, 0.3], [0.6, 0.02]]])
    out = out._replace(orientation=orientation)
    batch = make_batch(2)
    batch["body_orientation"] = torch.tensor([[0.4, 0.01], [0.0, 0.0]])
    batch["head_orientation"] = torch.tensor([[0.0, 0.0], [0.3, 0.97]])
    # sample 0: body theta and body phi; sample 1: head theta and head phi
    batch.update(
        has_body_theta=torch.tensor([True, False]),
        has_body_phi=torch.tensor([True, False]),
        has_head_theta=torch.tensor([False, True]),
        has_head_phi=torch.tensor([False, True]),
    )
    theta, phi = orientation_softargmax_l1(out.orientation, batch)
    assert float(theta) == pytest.approx((0.1 + 0.3) / 2)
    assert float(phi) == pytest.approx((0.02 + 0.05) / 2, abs=1e-6)  # across the seam, not 0.98 and 0.95
    loss = PedRecLoss("softargmax_l1", uncertainty=False)
    logs = loss.task_losses(out, batch)
    assert float(logs["orientation"]) == pytest.approx((0.2 + 0.035) / 2, abs=1e-6)
    batch["has_head_theta"] = torch.tensor([False, False])
    batch["has_body_theta"] = torch.tensor([False, False])
    logs = loss.task_losses(out, batch)
    assert "orientation_theta" not in logs
    assert float(logs["orientation"]) == pytest.approx(0.035, abs=1e-6)  # L_o falls back to the labelled part


def test_bins_ce_zero_at_soft_label_and_hand_computed_for_uniform():
    batch = make_batch(1)
    batch["body_orientation"] = torch.tensor([[0.25, 359.0 / 360]])
    batch["head_orientation"] = torch.tensor([[0.5, 0.1]])
    q_bt = codecs.theta_soft_labels(np.array([45.0]), 6.0)
    q_bp = codecs.phi_soft_labels(np.array([359.0]), 6.0)
    q_ht = codecs.theta_soft_labels(np.array([90.0]), 6.0)
    q_hp = codecs.phi_soft_labels(np.array([36.0]), 6.0)
    log = lambda q: torch.log(torch.tensor(q).clamp_min(1e-30))  # noqa: E731
    perfect = fake_outputs(1)._replace(
        body_theta_logits=log(q_bt), body_phi_logits=log(q_bp), head_theta_logits=log(q_ht), head_phi_logits=log(q_hp)
    )
    theta, phi = orientation_bins_ce(perfect, batch, phi_sigma_deg=6.0, theta_sigma_deg=6.0)
    assert float(theta) < 1e-4 and float(phi) < 1e-4
    uniform = perfect._replace(
        body_theta_logits=torch.zeros(1, 180),
        body_phi_logits=torch.zeros(1, 360),
        head_theta_logits=torch.zeros(1, 180),
        head_phi_logits=torch.zeros(1, 360),
    )

    theta, phi = orientation_bins_ce(uniform, batch, phi_sigma_deg=6.0, theta_sigma_deg=6.0)
    exp_theta = (math.log(180) + _neg_entropy(q_bt) + math.log(180) + _neg_entropy(q_ht)) / 2
    exp_phi = (math.log(360) + _neg_entropy(q_bp) + math.log(360) + _neg_entropy(q_hp)) / 2
    assert float(theta) == pytest.approx(exp_theta, rel=1e-4)
    assert float(phi) == pytest.approx(exp_phi, rel=1e-4)


def _neg_entropy(q: np.ndarray) -> float:
    q = q[q > 0].astype(np.float64)
    return float((q * np.log(q)).sum())


def test_uncertainty_weighting_hand_computed():
    out = fake_outputs(2)
    batch = make_batch(2)
    loss = PedRecLoss("softargmax_l1")
    s = torch.tensor([1.0, 2.0, 0.5, 3.0])  # joints_2d, joints_3d, orientation, visibility
    with torch.no_grad():
        loss.log_sigma.copy_(torch.log(s))
    parts = loss.task_losses(out, batch)
    total, logs = loss(out, batch)
    expected = (
        float(parts["joints_2d"]) / 2
        + float(parts["joints_3d"]) / 8
        + float(parts["orientation"]) / (2 * 0.25)
        + float(parts["visibility"]) / 9
        + math.log(1 + 1.0 * 2.0 * 0.5 * 3.0)
    )
    assert float(total.detach()) == pytest.approx(expected, rel=1e-5)
    assert logs["total"] == pytest.approx(expected, rel=1e-5)
    assert logs["sigma_joints_3d"] == pytest.approx(2.0)
    assert all(isinstance(v, float) for v in logs.values())
    # A batch without 3D labels: the 3D term and its sigma leave the total.
    batch["joints_3d_valid"][:] = False
    total, logs = loss(out, batch)
    assert "joints_3d" not in logs
    expected = (
        float(parts["joints_2d"]) / 2
        + float(parts["orientation"]) / (2 * 0.25)
        + float(parts["visibility"]) / 9
        + math.log(1 + 1.0 * 0.5 * 3.0)
    )
    assert float(total.detach()) == pytest.approx(expected, rel=1e-5)


def test_uncertainty_sigmas_get_gradients_and_plain_sum_option():
    out = fake_outputs(2)
    batch = make_batch(2, joints_3d_valid=False)
    loss = PedRecLoss()
    total, _ = loss(out, batch)
    total.backward()
    g = loss.log_sigma.grad
    assert g[0] != 0 and g[2] != 0 and g[3] != 0 and g[1] == 0  # absent task: no gradient on its sigma
    plain = PedRecLoss(uncertainty=False)
    total, logs = plain(out, batch)
    parts = plain.task_losses(out, batch)
    assert float(total.detach()) == pytest.approx(
        sum(float(parts[t]) for t in ("joints_2d", "orientation", "visibility"))
    )
    assert "sigma_joints_2d" not in logs


@pytest.mark.parametrize("orientation_loss", ["bins_ce", "softargmax_l1"])
def test_no_nan_loss_or_gradient_for_any_mix_of_missing_labels(orientation_loss):
    loss = PedRecLoss(orientation_loss)
    for combo in itertools.product([False, True], repeat=len(FLAG_GROUPS)):
        flags = dict(zip(FLAG_GROUPS, combo, strict=True))
        batch = make_batch(3, seed=sum(combo), **flags)
        out = fake_outputs(3, requires_grad=True)
        loss.zero_grad()
        total, logs = loss(out, batch)
        total.backward()
        assert torch.isfinite(total), flags
        assert all(math.isfinite(v) for v in logs.values()), flags
        for name, t in out._asdict().items():
            assert t.grad is None or torch.isfinite(t.grad).all(), (name, flags)
        assert torch.isfinite(loss.log_sigma.grad).all()
        present = {"joints_2d", "joints_3d", "visibility", "orientation"} & set(logs)
        assert ("joints_2d" in present) == flags["joints_2d_valid"]
        assert ("orientation" in present) == any(flags[k] for k in FLAG_GROUPS[3:])


def test_no_nan_through_the_model_with_no_labels(tiny_config):
    model = PedRecNet(tiny_config).train()
    out = model(torch.randn(2, 3, 64, 64))
    batch = make_batch(2, **{k: False for k in FLAG_GROUPS})
    total, logs = PedRecLoss()(out, batch)
    total.backward()
    assert float(total.detach()) == 0.0 and set(logs) == {"total"} | {k for k in logs if k.startswith("sigma_")}
    assert all(p.grad is None or torch.isfinite(p.grad).all() for p in model.parameters())


def test_masked_mean_and_batch_contract_errors():
    assert float(masked_mean(torch.tensor([1.0, 3.0, float("nan")]), torch.tensor([True, True, False]))) == 2.0
    out = fake_outputs(2)
    batch = make_batch(2)
    del batch["has_head_phi"]
    with pytest.raises(KeyError, match="has_head_phi"):
        PedRecLoss()(out, batch)
    batch = make_batch(2)
    batch["joints_3d"] = torch.zeros(2, 26, 2)
    with pytest.raises(ValueError, match="joints_3d"):
        PedRecLoss()(out, batch)
    with pytest.raises(ValueError, match="orientation_loss"):
        PedRecLoss("mse")
