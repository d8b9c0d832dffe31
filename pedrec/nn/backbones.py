"""Backbone registry: torchvision ResNets without avgpool/fc, built with random weights (nothing downloaded)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import nn
from torchvision import models


@dataclass(frozen=True)
class BackboneSpec:
    """How to build a backbone and how many channels its last feature map has (stride 32)."""

    builder: Callable[[], nn.Module]
    out_channels: int


#: name -> spec. Register more with :func:`register_backbone`.
BACKBONES: dict[str, BackboneSpec] = {
    "resnet18": BackboneSpec(lambda: models.resnet18(weights=None), 512),
    "resnet34": BackboneSpec(lambda: models.resnet34(weights=None), 512),
    "resnet50": BackboneSpec(lambda: models.resnet50(weights=None), 2048),
    "resnet101": BackboneSpec(lambda: models.resnet101(weights=None), 2048),
}


def register_backbone(name: str, builder: Callable[[], nn.Module], out_channels: int) -> None:
    """Add a ResNet-like backbone (a module with conv1, bn1, relu, maxpool, layer1..layer4)."""
    if name in BACKBONES:
        raise ValueError(f"backbone {name!r} is already registered")
    BACKBONES[name] = BackboneSpec(builder, int(out_channels))


class ResNetBackbone(nn.Module):
    """A ResNet's stem and four stages; (B, 3, H, W) -> (B, C, H/32, W/32).

    Submodule names match torchvision's, so a torchvision state dict loads without renaming.
    """

    def __init__(self, resnet: nn.Module, out_channels: int) -> None:
        super().__init__()
        for name in ("conv1", "bn1", "relu", "maxpool", "layer1", "layer2", "layer3", "layer4"):
            if not hasattr(resnet, name):
                raise ValueError(f"backbone module has no {name!r}; expected a torchvision-style ResNet")
            setattr(self, name, getattr(resnet, name))
        self.out_channels = out_channels

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = self.maxpool(self.relu(self.bn1(self.conv1(x))))
        return self.layer4(self.layer3(self.layer2(self.layer1(x))))


def build_backbone(name: str) -> ResNetBackbone:
    """Build a registered backbone with random weights."""
    if name not in BACKBONES:
        raise ValueError(f"unknown backbone {name!r}; choose from {sorted(BACKBONES)}")
    spec = BACKBONES[name]
    return ResNetBackbone(spec.builder(), spec.out_channels)


def backbone_channels(name: str) -> int:
    """Channels of the backbone's last feature map."""
    if name not in BACKBONES:
        raise ValueError(f"unknown backbone {name!r}; choose from {sorted(BACKBONES)}")
    return BACKBONES[name].out_channels
