"""What every backbone is and carries: the module interface, its input normalisation, its priors.

A backbone takes the crops the data pipeline makes, (B, 3, H, W) RGB normalised with ImageNet mean and std
(:data:`pedrec.codecs.IMAGENET_MEAN`), and turns them into its own input normalisation as its first step, so one
image convention holds from the readers to ONNX. It returns a feature map at its ``out_stride`` (the pose heads
upsample it to stride 4) and an embedding vector (what the orientation head sees).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import torch
from torch import nn

from pedrec.codecs import IMAGENET_MEAN, IMAGENET_STD


@dataclass(frozen=True)
class Normalization:
    """A network's input: RGB in [0, 1], then (x - mean) / std per channel."""

    mean: tuple[float, float, float]
    std: tuple[float, float, float]


IMAGENET = Normalization(tuple(float(v) for v in IMAGENET_MEAN), tuple(float(v) for v in IMAGENET_STD))
UNIT = Normalization((0.0, 0.0, 0.0), (1.0, 1.0, 1.0))  # RGB in [0, 1] as it is
TF_BYTE = Normalization((127 / 255,) * 3, (128 / 255,) * 3)  # (x * 255 - 127) / 128, TensorFlow's EfficientNets


class BackboneFeatures(NamedTuple):
    features: torch.Tensor  # (B, C, H / stride, W / stride)
    embedding: torch.Tensor  # (B, E)


class Backbone(nn.Module):
    """Base class: re-normalises the ImageNet-normalised input to `normalization`, then :meth:`features`."""

    out_channels: int
    out_stride: int
    embedding_dim: int

    def __init__(self, normalization: Normalization) -> None:
        super().__init__()
        self.normalization = normalization
        mean, std = torch.tensor(normalization.mean), torch.tensor(normalization.std)
        im_mean, im_std = torch.from_numpy(IMAGENET_MEAN.copy()), torch.from_numpy(IMAGENET_STD.copy())
        # native = ((x * im_std + im_mean) - mean) / std = x * scale + shift
        self._identity = normalization == IMAGENET
        self.register_buffer("input_scale", (im_std / std).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("input_shift", ((im_mean - mean) / std).view(1, 3, 1, 1), persistent=False)

    def native_input(self, x: torch.Tensor) -> torch.Tensor:
        """ImageNet-normalised crops -> this backbone's own input normalisation."""
        if self._identity:
            return x
        return x * self.input_scale.to(x.dtype) + self.input_shift.to(x.dtype)

    def forward_features(self, x: torch.Tensor) -> BackboneFeatures:
        """(B, 3, H, W) ImageNet-normalised -> features at out_stride and the embedding."""
        raise NotImplementedError

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """The feature map only (what speed probes and benchmarks time)."""
        return self.forward_features(x).features

    def stages(self) -> list[tuple[str, list[str]]]:
        """(stage name, parameter-name prefixes) in input-to-output order, for freezing leading stages."""
        raise NotImplementedError


@dataclass
class LoadReport:
    """What a weights file filled in. Keys are the model's names (matched, missing) or the file's."""

    path: str
    matched: list[str] = field(default_factory=list)
    missing: list[str] = field(default_factory=list)  # loadable keys of the model not in the file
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


@dataclass(frozen=True)
class Prior:
    """Pretrained weights of a backbone: where the file comes from, under which licence, and how to load it.

    locate() -> the local file (an InputError naming what to install when it is not there; never a download
    unless the prior says so). load(backbone, path) -> LoadReport, with keys prefixed by the model's "backbone.".
    init_heads(model, path) -> the names of the model's head tensors it filled, for a prior that also carries
    head weights (BlazePose's landmark heatmaps); None for a backbone-only prior.
    """

    name: str
    description: str
    source: str
    licence: str
    locate: Callable[[], Path]
    load: Callable[[Backbone, Path], LoadReport]
    init_heads: Callable[[nn.Module, Path], list[str]] | None = None


@dataclass(frozen=True)
class BackboneSpec:
    """A registered backbone: how to build it (random weights) and what it is."""

    builder: Callable[[], Backbone]
    out_channels: int
    out_stride: int
    embedding_dim: int
    normalization: Normalization
    native_input_size: tuple[int, int]  # (H, W) the prior was trained at
    priors: dict[str, Prior] = field(default_factory=dict)
    description: str = ""
    min_input_size: int = 32  # the smallest input side the graph runs at
    #: the prior whose loader reads a local file given as ``model.pretrained`` (strictly, like the prior); None:
    #: such a file is matched by name and shape (torchvision / Simple-Baselines ResNet files)
    files_as: str | None = None


def copy_matching(module: nn.Module, state: dict[str, torch.Tensor], path: str | Path, prefix: str = "backbone.",
                  loadable: list[str] | None = None) -> LoadReport:
    """Copy the tensors of `state` (already in `module`'s names) whose name and shape match; the report's keys get
    `prefix` (the module's place in the model). `loadable`: the module keys a full file would fill (default all)."""
    own = module.state_dict()
    report = LoadReport(str(path))
    update: dict[str, torch.Tensor] = {}
    for key, tensor in state.items():
        if key not in own:
            report.unexpected.append(key)
        elif own[key].shape != tensor.shape:
            report.shape_mismatch.append(f"{key} -> {prefix}{key}: {tuple(tensor.shape)} vs {tuple(own[key].shape)}")
        else:
            update[key] = tensor
            report.matched.append(prefix + key)
    module.load_state_dict(update, strict=False)
    report.missing = [prefix + k for k in (loadable if loadable is not None else own) if k not in update]
    return report
