"""AdamW parameter groups, the per-group 1cycle schedule and backbone freezing.

Groups: {backbone, rest} x {decay, no_decay}. Weight decay applies only to the weights of convolution,
transposed-convolution and linear layers; biases, BatchNorm affine parameters and the loss's learnable
sigmas get none (the reference had this inverted).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import torch
from torch import nn

_DECAY_TYPES = (nn.Conv1d, nn.Conv2d, nn.Conv3d, nn.ConvTranspose1d, nn.ConvTranspose2d, nn.ConvTranspose3d, nn.Linear)
GROUP_NAMES: tuple[str, ...] = ("backbone_decay", "backbone_no_decay", "rest_decay", "rest_no_decay")


def decay_parameter_names(module: nn.Module) -> set[str]:
    """Qualified names of the conv/linear weights of `module` (the parameters that get weight decay)."""
    names = set()
    for mname, m in module.named_modules():
        if isinstance(m, _DECAY_TYPES) and getattr(m, "weight", None) is not None:
            names.add(f"{mname}.weight" if mname else "weight")
    return names


def parameter_groups(model: nn.Module, extra: Iterable[nn.Parameter] = (), weight_decay: float = 1e-2) -> list[dict]:
    """AdamW groups named in GROUP_NAMES; `extra` (e.g. loss sigmas) joins rest_no_decay."""
    decay = decay_parameter_names(model)
    groups: dict[str, list[nn.Parameter]] = {g: [] for g in GROUP_NAMES}
    for name, p in model.named_parameters():
        part = "backbone" if name.startswith("backbone.") else "rest"
        groups[f"{part}_{'decay' if name in decay else 'no_decay'}"].append(p)
    groups["rest_no_decay"].extend(extra)
    return [
        {"name": g, "params": ps, "weight_decay": 0.0 if g.endswith("no_decay") else weight_decay}
        for g, ps in groups.items()
    ]


def build_optimizer(
    model: nn.Module,
    extra: Iterable[nn.Parameter] = (),
    weight_decay: float = 1e-2,
    betas: Sequence[float] = (0.9, 0.999),
    eps: float = 1e-8,
) -> torch.optim.AdamW:
    groups = parameter_groups(model, extra, weight_decay)
    return torch.optim.AdamW(groups, lr=0.0, betas=(float(betas[0]), float(betas[1])), eps=eps)


def one_cycle_lr(
    step: int, total: int, max_lr: float, pct_start: float = 0.3, div_factor: float = 25.0,
    final_div_factor: float = 1e4,
) -> float:
    """1cycle: cosine from max/div up to max over pct_start of the steps, then cosine down to max/(div*final_div)."""
    if total <= 0 or max_lr == 0.0:
        return 0.0
    start, end = max_lr / div_factor, max_lr / (div_factor * final_div_factor)
    up = max(int(round(pct_start * total)), 1) if pct_start > 0 else 0
    step = min(max(step, 0), total - 1)
    if step < up:
        t = step / up
        return start + (max_lr - start) * (1 - math.cos(math.pi * t)) / 2
    down = max(total - 1 - up, 1)
    t = (step - up) / down
    return end + (max_lr - end) * (1 + math.cos(math.pi * t)) / 2


@dataclass
class OneCycle:
    """Per-group 1cycle over `total` steps; `max_lrs` maps group name -> peak lr (missing groups: 0)."""

    optimizer: torch.optim.Optimizer
    max_lrs: dict[str, float]
    total: int
    pct_start: float = 0.3
    div_factor: float = 25.0
    final_div_factor: float = 1e4
    step_count: int = 0

    def __post_init__(self) -> None:
        self.apply()

    def lr_of(self, group: str, step: int | None = None) -> float:
        s = self.step_count if step is None else step
        return one_cycle_lr(s, self.total, self.max_lrs.get(group, 0.0), self.pct_start, self.div_factor,
                            self.final_div_factor)

    def apply(self) -> None:
        for g in self.optimizer.param_groups:
            g["lr"] = self.lr_of(g["name"])

    def step(self) -> None:
        self.step_count += 1
        self.apply()

    def state_dict(self) -> dict:
        return {"max_lrs": dict(self.max_lrs), "total": self.total, "step_count": self.step_count}

    def load_state_dict(self, state: dict) -> None:
        self.max_lrs = dict(state["max_lrs"])
        self.total, self.step_count = int(state["total"]), int(state["step_count"])
        self.apply()


def always_frozen_prefixes(model: nn.Module) -> tuple[str, ...]:
    """Parameter-name prefixes (within the backbone) of its leading ``config.frozen_stages`` stages."""
    n = int(getattr(getattr(model, "config", None), "frozen_stages", 0) or 0)
    if n == 0:
        return ()
    stages = model.backbone.stages()
    if n > len(stages):
        raise ValueError(f"frozen_stages: {n}, but backbone {model.config.backbone!r} has {len(stages)} stages "
                         f"({', '.join(name for name, _ in stages)})")
    return tuple(p for _, prefixes in stages[:n] for p in prefixes)


def set_backbone_frozen(model: nn.Module, frozen: bool) -> None:
    """Freeze (requires_grad False) or unfreeze the parameters under ``model.backbone``; the leading
    ``config.frozen_stages`` stages stay frozen either way."""
    always = always_frozen_prefixes(model)
    for name, p in model.backbone.named_parameters():
        p.requires_grad_(not frozen and not name.startswith(always))


def set_train_mode(model: nn.Module, frozen: bool, freeze_bn: bool = True) -> None:
    """model.train(); with a frozen backbone and freeze_bn, its BatchNorm layers stay in eval (stats fixed), and
    those of always-frozen stages do in any case."""
    model.train()
    always = always_frozen_prefixes(model)
    if freeze_bn:
        for name, m in model.backbone.named_modules():
            if isinstance(m, nn.modules.batchnorm._BatchNorm) and (frozen or (always and
                                                                              f"{name}.".startswith(always))):
                m.eval()
