"""Load pretrained weights: a local file (a torchvision ImageNet ResNet state dict or a Simple-Baselines
pose_resnet checkpoint) or ``imagenet``, torchvision's ImageNet weights of the configured backbone.

``imagenet`` goes through torchvision's weights API: the file is read from torch's hub cache
(``$TORCH_HOME/hub/checkpoints/<file name of the weights' URL>``) when it is there, and downloaded into it when a
network is (with torchvision's hash check). Every file is read with ``torch.load(weights_only=True)``. Loading is
by name and shape; a report lists what matched."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import torch
from torch import nn
from torch.hub import HASH_REGEX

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


#: The keyword of ``model.pretrained`` that means torchvision's ImageNet weights of the backbone.
IMAGENET = "imagenet"


def imagenet_weights(backbone: str) -> Any:
    """torchvision's default ImageNet weights enum member of a backbone name (e.g. ResNet18_Weights.IMAGENET1K_V1)."""
    from torchvision.models import get_model_weights

    try:
        return get_model_weights(backbone).DEFAULT
    except (ValueError, KeyError, AttributeError):
        raise ValueError(f"model.pretrained: imagenet: torchvision has no ImageNet weights for {backbone!r}") from None


def hub_cache_path(url: str) -> Path:
    """Where torch's hub keeps the file of a weights URL (what torchvision's weights API downloads to)."""
    return Path(torch.hub.get_dir()) / "checkpoints" / os.path.basename(urlparse(url).path)


def resolve_pretrained(spec: str, backbone: str, download: bool = True) -> Path:
    """The local file of ``model.pretrained``: a path as given, or for ``imagenet`` the hub cache file of the
    backbone's torchvision weights, downloaded there first when missing and `download` allows (a network is needed
    once). Raises FileNotFoundError naming the path when the file is not there and cannot be fetched."""
    if spec != IMAGENET:
        return Path(spec)
    weights = imagenet_weights(backbone)
    path = hub_cache_path(weights.url)
    if path.is_file():
        return path
    if not download:
        raise FileNotFoundError(f"model.pretrained: imagenet: {path} is not there (torch's hub cache)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        hash_prefix = HASH_REGEX.search(path.name)
        torch.hub.download_url_to_file(weights.url, str(path), hash_prefix.group(1) if hash_prefix else None,
                                       progress=True)
    except Exception as exc:  # offline, proxy, disk full, hash mismatch: one line naming where the file goes
        raise FileNotFoundError(
            f"model.pretrained: imagenet: {path} is not in torch's hub cache and could not be downloaded from "
            f"{weights.url} ({type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}); put the file "
            "there or give a local path"
        ) from None
    return path


def _targets(key: str) -> tuple[str, ...]:
    if key.startswith("backbone."):
        return (key,)
    if key.startswith(_BACKBONE_PREFIXES):
        return ("backbone." + key,)
    for src, dsts in _SIMPLE_BASELINES_DECONV.items():
        if key.startswith(src):
            return tuple(d + key[len(src) :] for d in dsts)
    return ()


def load_pretrained(model: nn.Module, path: str | Path, backbone: str | None = None) -> LoadReport:
    """Copy matching backbone (and Simple-Baselines deconv) tensors from ``path`` into ``model``.

    ``path`` may be ``imagenet`` (:func:`resolve_pretrained`), which needs the ``backbone`` name (default: the
    model's ``config.backbone``)."""
    if str(path) == IMAGENET:
        backbone = backbone or model.config.backbone  # type: ignore[attr-defined]
        path = resolve_pretrained(IMAGENET, backbone)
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
