"""Load pretrained weights from a local file: a torchvision ImageNet ResNet state dict or a Simple-Baselines
pose_resnet checkpoint. Nothing is downloaded. Loading is by name and shape; a report lists what matched."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import torch
from torch import nn

from pedrec.errors import InputError

_BACKBONE_PREFIXES = ("conv1.", "bn1.", "layer1.", "layer2.", "layer3.", "layer4.")
# Simple-Baselines deconv_layers: (ConvT, BN, ReLU) x 3 -> our two shared blocks and both heads' third block.
_SIMPLE_BASELINES_DECONV = {
    "deconv_layers.0.": ("deconv_shared.0.0.",),
    "deconv_layers.1.": ("deconv_shared.0.1.",),
    "deconv_layers.3.": ("deconv_shared.1.0.",),
    "deconv_layers.4.": ("deconv_shared.1.1.",),
    "deconv_layers.6.": ("head_2d.deconv.0.", "head_3d.deconv.0."),
    "deconv_layers.7.": ("head_2d.deconv.1.", "head_3d.deconv.1."),
}


@dataclass
class LoadReport:
    """What a pretrained file filled in. Keys are the model's names (matched, missing) or the file's."""

    path: str
    matched: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # backbone / deconv keys of the model not in the file
    unexpected: list[str] = field(default_factory=list)  # file keys with no place in the model
    shape_mismatch: list[str] = field(default_factory=list)  # "file_key -> model_key: file shape vs model shape"

    def summary(self, max_keys: int = 12) -> str:
        def listing(keys: list[str]) -> str:
            more = f" ... (+{len(keys) - max_keys} more)" if len(keys) > max_keys else ""
            return ", ".join(keys[:max_keys]) + more

        lines = [f"pretrained weights from {self.path}: {len(self.matched)} tensors matched"]
        lines.append(f"  missing ({len(self.missing)}): {listing(self.missing)}")
        lines.append(f"  unexpected ({len(self.unexpected)}): {listing(self.unexpected)}")
        if self.shape_mismatch:
            lines.append(f"  shape mismatch ({len(self.shape_mismatch)}): {listing(self.shape_mismatch)}")
        return "\n".join(lines)


def read_state_dict(path: str | Path) -> dict[str, torch.Tensor]:
    """Read a state dict with ``torch.load(weights_only=True)``; unwraps {"state_dict": ...} and "module."."""
    from pedrec.nn.checkpoint import torch_load

    path = Path(path)
    data = torch_load(path, what="pretrained weights")
    for key in ("state_dict", "model_state", "model"):
        if isinstance(data, dict) and isinstance(data.get(key), dict):
            data = data[key]
            break
    if not isinstance(data, dict) or not all(isinstance(v, torch.Tensor) for v in data.values()):
        raise InputError(f"{path}: not a state dict (a mapping of names to tensors)", path=path)
    out: dict[str, torch.Tensor] = {}
    for k, v in data.items():
        out[k[len("module.") :] if k.startswith("module.") else k] = v
    return out


def _targets(key: str) -> tuple[str, ...]:
    if key.startswith("backbone."):
        return (key,)
    if key.startswith(_BACKBONE_PREFIXES):
        return ("backbone." + key,)
    for src, dsts in _SIMPLE_BASELINES_DECONV.items():
        if key.startswith(src):
            return tuple(d + key[len(src) :] for d in dsts)
    return ()


def load_pretrained(model: nn.Module, path: str | Path) -> LoadReport:
    """Copy matching backbone (and Simple-Baselines deconv) tensors from ``path`` into ``model``."""
    source = read_state_dict(path)
    own = model.state_dict()
    report = LoadReport(str(path))
    update: dict[str, torch.Tensor] = {}
    for key, tensor in source.items():
        targets = [t for t in _targets(key) if t in own]
        if not targets:
            report.unexpected.append(key)
            continue
        for t in targets:
            if own[t].shape != tensor.shape:
                report.shape_mismatch.append(f"{key} -> {t}: {tuple(tensor.shape)} vs {tuple(own[t].shape)}")
            else:
                update[t] = tensor
                report.matched.append(t)
    model.load_state_dict(update, strict=False)
    loadable = [k for k in own if k.startswith("backbone.") or _is_deconv_key(k)]
    report.missing = [k for k in loadable if k not in update]
    return report


def _is_deconv_key(key: str) -> bool:
    return any(key.startswith(d) for dsts in _SIMPLE_BASELINES_DECONV.values() for d in dsts)
