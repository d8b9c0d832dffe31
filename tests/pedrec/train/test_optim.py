import math

import pytest
import torch
from torch import nn

from pedrec.nn import ModelConfig, PedRecLoss, build_model
from pedrec.train.optim import (
    OneCycle,
    build_optimizer,
    decay_parameter_names,
    one_cycle_lr,
    parameter_groups,
    set_backbone_frozen,
    set_train_mode,
)

from .conftest import TINY_MODEL


@pytest.fixture(scope="module")
def model():
    torch.manual_seed(0)
    return build_model(ModelConfig(**TINY_MODEL))


def test_weight_decay_only_on_conv_and_linear_weights(model):
    loss = PedRecLoss()
    groups = {g["name"]: g for g in parameter_groups(model, loss.parameters(), weight_decay=0.01)}
    ids = {name: {id(p) for p in g["params"]} for name, g in groups.items()}
    named = dict(model.named_parameters())
    assert groups["backbone_decay"]["weight_decay"] == groups["rest_decay"]["weight_decay"] == 0.01
    assert groups["backbone_no_decay"]["weight_decay"] == groups["rest_no_decay"]["weight_decay"] == 0.0
    assert id(named["backbone.conv1.weight"]) in ids["backbone_decay"]
    assert id(named["backbone.bn1.weight"]) in ids["backbone_no_decay"]
    assert id(named["backbone.bn1.bias"]) in ids["backbone_no_decay"]
    assert id(loss.log_sigma) in ids["rest_no_decay"]
    for mname, m in model.named_modules():
        full = f"{mname}.weight"
        if isinstance(m, (nn.Linear, nn.Conv2d, nn.ConvTranspose2d, nn.ConvTranspose1d, nn.Conv1d)):
            assert full in decay_parameter_names(model)
            if m.bias is not None:
                assert id(m.bias) in ids["backbone_no_decay"] | ids["rest_no_decay"]
        elif isinstance(m, nn.modules.batchnorm._BatchNorm):
            assert id(m.weight) not in ids["backbone_decay"] | ids["rest_decay"]
    # every parameter in exactly one group
    all_ids = [i for s in ids.values() for i in s]
    assert len(all_ids) == len(set(all_ids)) == len(named) + 1


def test_one_cycle_shape():
    total, peak = 100, 1e-2
    lrs = [one_cycle_lr(s, total, peak, pct_start=0.3, div_factor=25, final_div_factor=1e4) for s in range(total)]
    assert lrs[0] == pytest.approx(peak / 25)
    assert max(lrs) == pytest.approx(peak) and lrs.index(max(lrs)) == 30
    assert lrs[-1] == pytest.approx(peak / 25 / 1e4)
    assert all(a <= b for a, b in zip(lrs[:30], lrs[1:31], strict=True))  # warm-up rises
    assert all(a >= b for a, b in zip(lrs[30:-1], lrs[31:], strict=True))  # then anneals
    assert lrs[65] == pytest.approx(peak / 25 / 1e4 + (peak - peak / 25 / 1e4) * (1 + math.cos(math.pi * 35 / 69)) / 2)


def test_one_cycle_per_group(model):
    opt = build_optimizer(model, weight_decay=0.01)
    peaks = {"backbone_decay": 2e-4, "backbone_no_decay": 2e-4, "rest_decay": 4e-4, "rest_no_decay": 4e-4}
    sched = OneCycle(opt, peaks, total=10, pct_start=0.5)
    seen = {g["name"]: [] for g in opt.param_groups}
    for _ in range(10):
        for g in opt.param_groups:
            seen[g["name"]].append(g["lr"])
        sched.step()
    assert max(seen["backbone_decay"]) == pytest.approx(2e-4)
    assert max(seen["rest_decay"]) == pytest.approx(4e-4)
    assert seen["rest_no_decay"] == pytest.approx([2 * v for v in seen["backbone_no_decay"]])
    state = sched.state_dict()
    other = OneCycle(opt, {}, total=1)
    other.load_state_dict(state)
    assert other.step_count == 10 and opt.param_groups[0]["lr"] == pytest.approx(sched.lr_of("backbone_decay"))


@pytest.mark.slow
def test_frozen_backbone_gets_no_update_and_bn_stats_stay(model):
    torch.manual_seed(1)
    m = build_model(ModelConfig(**TINY_MODEL))
    opt = build_optimizer(m, weight_decay=0.01)
    for g in opt.param_groups:
        g["lr"] = 1e-2
    set_backbone_frozen(m, True)
    set_train_mode(m, frozen=True, freeze_bn=True)
    before = {k: v.clone() for k, v in m.state_dict().items()}
    out = m(torch.randn(2, 3, 64, 32))
    (out.joints_2d.sum() + out.orientation.sum()).backward()
    opt.step()
    after = m.state_dict()
    for k in before:
        if k.startswith("backbone."):
            assert torch.equal(before[k], after[k]), k  # weights and BN running stats
    assert not torch.equal(before["head_2d.heatmap.weight"], after["head_2d.heatmap.weight"])
    assert m.deconv_shared.training and not m.backbone.bn1.training
    set_backbone_frozen(m, False)
    set_train_mode(m, frozen=False)
    assert m.backbone.bn1.training and all(p.requires_grad for p in m.backbone.parameters())


def test_frozen_stages_stay_frozen_when_the_backbone_is_unfrozen():
    m = build_model(ModelConfig(**{**TINY_MODEL, "frozen_stages": 2}))  # stem and layer1 of the ResNet
    set_backbone_frozen(m, False)
    set_train_mode(m, frozen=False)
    frozen = {n for n, p in m.backbone.named_parameters() if not p.requires_grad}
    assert frozen and all(n.startswith(("conv1.", "bn1.", "layer1.")) for n in frozen)
    assert {n for n, _ in m.backbone.named_parameters() if n.startswith(("conv1.", "layer1."))} <= frozen
    assert all(p.requires_grad for n, p in m.backbone.named_parameters() if n.startswith("layer2."))
    assert not m.backbone.bn1.training and not m.backbone.layer1[0].bn1.training and m.backbone.layer2[0].bn1.training
    opt = build_optimizer(m, weight_decay=0.01)
    for g in opt.param_groups:
        g["lr"] = 1e-2
    before = m.backbone.layer1[0].conv1.weight.clone()
    out = m(torch.randn(2, 3, 64, 32))
    out.joints_2d.sum().backward()
    opt.step()
    assert torch.equal(before, m.backbone.layer1[0].conv1.weight)
    with pytest.raises(ValueError, match="frozen_stages: 9, but backbone 'resnet18' has 5 stages"):
        build_model(ModelConfig(**{**TINY_MODEL, "frozen_stages": 9}))
