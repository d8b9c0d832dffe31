"""pedrec.nn.model, backbones and config: shapes, parameter counts, gradient semantics, bf16/channels_last."""

from __future__ import annotations

import pytest
import torch

from pedrec.nn.backbones import BACKBONES, backbone_channels, build_backbone
from pedrec.nn.config import ModelConfig
from pedrec.nn.model import PedRecNet, PedRecOutput, count_parameters

from .conftest import TINY

EXPECTED_SHAPES = {
    "joints_2d": (26, 2),
    "joints_3d": (26, 3),
    "visibility": (26,),
    "visibility_logits": (26,),
    "orientation": (2, 2),
    "body_theta_logits": (180,),
    "body_phi_logits": (360,),
    "head_theta_logits": (180,),
    "head_phi_logits": (360,),
}


@pytest.mark.parametrize("backbone", sorted(BACKBONES))
def test_output_shapes_and_ranges_for_every_backbone(backbone):
    side = max(64, BACKBONES[backbone].min_input_size)
    model = PedRecNet(ModelConfig(backbone=backbone, input_height=side, input_width=side, deconv_channels=8)).eval()
    with torch.no_grad():
        out = model(torch.randn(2, 3, side, side))
    assert isinstance(out, PedRecOutput)
    assert {k: tuple(v.shape) for k, v in out._asdict().items()} == {k: (2, *s) for k, s in EXPECTED_SHAPES.items()}
    for name in ("joints_2d", "joints_3d", "visibility", "orientation"):
        t = getattr(out, name)
        assert t.dtype == torch.float32 and ((t >= 0) & (t <= 1)).all(), name
    assert model.head_orientation.body_phi.in_features == BACKBONES[backbone].embedding_dim + 768


def test_resnet50_parameter_count_matches_reference():
    model = PedRecNet(ModelConfig())
    total = count_parameters(model)
    assert abs(total - 43.6e6) / 43.6e6 < 0.01, total
    assert count_parameters(model.backbone) == pytest.approx(23.5e6, rel=0.01)
    assert count_parameters(model.head_visibility) == pytest.approx(5.4e6, rel=0.02)
    assert count_parameters(model.head_orientation) == pytest.approx(3.0e6, rel=0.02)
    # 2048 x 8 x 6 at 256 x 192; FC sized from 64 x 48 heatmaps: 64 * 30 * 22 = 42240 inputs
    assert model.head_visibility.classifier[0].in_features == 42240
    assert model.head_orientation.body_phi.in_features == 2048 + 768


def test_backbone_feature_map_and_channels():
    assert backbone_channels("resnet18") == backbone_channels("resnet34") == 512
    assert backbone_channels("resnet50") == backbone_channels("resnet101") == 2048
    with torch.no_grad():
        f = build_backbone("resnet18").eval()(torch.randn(1, 3, 256, 192))
    assert f.shape == (1, 512, 8, 6)
    with pytest.raises(ValueError, match="unknown backbone"):
        build_backbone("vgg16")


def test_other_input_size_sizes_visibility_fc():
    model = PedRecNet(ModelConfig(backbone="resnet18", input_height=128, input_width=96, deconv_channels=8)).eval()
    assert model.heatmap_size == (32, 24)
    assert model.head_visibility.classifier[0].in_features == 64 * 14 * 10
    with torch.no_grad():
        out = model(torch.randn(1, 3, 128, 96))
    assert out.joints_2d.shape == (1, 26, 2)
    with pytest.raises(ValueError, match=r"\(B, 3, 128, 96\)"):
        model(torch.randn(1, 3, 64, 64))


def test_config_round_trip_and_errors():
    cfg = ModelConfig(**TINY, orientation_readout="linear", orientation_loss="softargmax_l1", pretrained="x.pth")
    d = cfg.to_dict()
    assert d["backbone"] == "resnet18" and d["orientation_readout"] == "linear" and d["pretrained"] == "x.pth"
    assert all(isinstance(v, (str, int, float, type(None))) for v in d.values())
    assert ModelConfig.from_dict(d) == cfg
    assert ModelConfig().orientation_readout == "circular" and ModelConfig().orientation_loss == "bins_ce"
    with pytest.raises(ValueError, match="unknown key"):
        ModelConfig.from_dict({**d, "depth": 3})
    with pytest.raises(ValueError, match="backbone"):
        ModelConfig(backbone="resnet9")
    with pytest.raises(ValueError, match="input_width"):
        ModelConfig(input_width=100)
    with pytest.raises(ValueError, match="orientation_readout"):
        ModelConfig(orientation_readout="mean")
    with pytest.raises(ValueError, match="orientation_loss"):
        ModelConfig(orientation_loss="mse")


def _grads(module: torch.nn.Module) -> list[torch.Tensor | None]:
    return [p.grad for p in module.parameters()]


def _has_grad(module: torch.nn.Module) -> bool:
    return any(g is not None and bool(g.abs().sum() > 0) for g in _grads(module))


def test_visibility_head_does_not_train_the_pose_path(tiny_config):
    model = PedRecNet(tiny_config).train()
    model(torch.randn(2, 3, 64, 64)).visibility_logits.sum().backward()
    assert _has_grad(model.head_visibility)
    for part in (model.backbone, model.deconv_shared, model.head_2d, model.head_3d, model.head_orientation):
        assert not _has_grad(part)


def test_orientation_head_reaches_backbone_but_not_through_joints(tiny_config):
    model = PedRecNet(tiny_config).train()
    out = model(torch.randn(2, 3, 64, 64))
    (out.body_phi_logits.sum() + out.head_theta_logits.sum() + out.orientation.sum()).backward()
    assert _has_grad(model.backbone)  # pooled visual features are not detached
    assert _has_grad(model.head_orientation.pose_features)  # the joint features feed the head ...
    for part in (model.deconv_shared, model.head_3d, model.head_2d, model.head_visibility):
        assert not _has_grad(part)  # ... but no gradient flows back through the detached 3D joints


def test_pose_heads_train_backbone_and_deconvs(tiny_config):
    model = PedRecNet(tiny_config).train()
    out = model(torch.randn(2, 3, 64, 64))
    (out.joints_3d.sum() + out.joints_2d.sum()).backward()
    for part in (model.backbone, model.deconv_shared, model.head_2d, model.head_3d):
        assert _has_grad(part)
    assert not _has_grad(model.head_orientation) and not _has_grad(model.head_visibility)


def test_bf16_autocast_and_channels_last_forward(tiny_config):
    model = PedRecNet(tiny_config).eval()
    x = torch.randn(2, 3, 64, 64)
    with torch.no_grad():
        ref = model(x)
        model = model.to(memory_format=torch.channels_last)
        with torch.autocast("cpu", dtype=torch.bfloat16):
            out = model(x.to(memory_format=torch.channels_last))
    for name, t in out._asdict().items():
        assert t.dtype == torch.float32 and torch.isfinite(t).all(), name
    assert (out.joints_2d - ref.joints_2d).abs().max() < 0.05
    assert (out.joints_3d - ref.joints_3d).abs().max() < 0.05


def test_bf16_channels_last_training_step(tiny_config):
    model = PedRecNet(tiny_config).train().to(memory_format=torch.channels_last)
    with torch.autocast("cpu", dtype=torch.bfloat16):
        out = model(torch.randn(2, 3, 64, 64).to(memory_format=torch.channels_last))
        loss = out.joints_2d.sum() + out.visibility_logits.sum() + out.body_phi_logits.logsumexp(-1).sum()
    loss.backward()
    assert all(torch.isfinite(p.grad).all() for p in model.parameters() if p.grad is not None)


def test_same_seed_same_model(tiny_config):
    torch.manual_seed(7)
    a = PedRecNet(tiny_config).eval()
    torch.manual_seed(7)
    b = PedRecNet(tiny_config).eval()
    x = torch.randn(1, 3, 64, 64)
    with torch.no_grad():
        torch.testing.assert_close(a(x).joints_3d, b(x).joints_3d, rtol=0, atol=0)


def test_model_config_works_as_a_yaml_config_schema():
    from pedrec.config import ConfigError, from_dict

    cfg = from_dict({"backbone": "resnet34", "input_height": 128, "input_width": 96, "pretrained": None}, ModelConfig)
    assert cfg == ModelConfig(backbone="resnet34", input_height=128, input_width=96)
    with pytest.raises(ConfigError, match="input_width"):
        from_dict({"input_width": 100}, ModelConfig, source="model.yaml")
