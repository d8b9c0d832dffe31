"""torchvision ResNets without avgpool/fc; their ImageNet prior comes through torchvision's weights API.

``imagenet`` reads the file from torch's hub cache (``$TORCH_HOME/hub/checkpoints/<file name of the weights' URL>``)
when it is there and downloads it into the cache (with torchvision's hash check) only where a network is.
"""

from __future__ import annotations

import os
from functools import partial
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import torch
from torch import nn
from torch.hub import HASH_REGEX
from torchvision import models

from pedrec.nn.backbones.base import (
    IMAGENET,
    Backbone,
    BackboneFeatures,
    BackboneSpec,
    LoadReport,
    Prior,
    copy_matching,
)
from pedrec.nn.torchfile import read_state_dict

_PARTS = ("conv1", "bn1", "relu", "maxpool", "layer1", "layer2", "layer3", "layer4")


class ResNetBackbone(Backbone):
    """A ResNet's stem and four stages; (B, 3, H, W) -> (B, C, H/32, W/32); the embedding is its global mean.

    Submodule names match torchvision's, so a torchvision state dict loads without renaming.
    """

    out_stride = 32

    def __init__(self, resnet: nn.Module, out_channels: int) -> None:
        super().__init__(IMAGENET)
        for name in _PARTS:
            if not hasattr(resnet, name):
                raise ValueError(f"backbone module has no {name!r}; expected a torchvision-style ResNet")
            setattr(self, name, getattr(resnet, name))
        self.out_channels = self.embedding_dim = out_channels

    def forward_features(self, x: torch.Tensor) -> BackboneFeatures:
        x = self.maxpool(self.relu(self.bn1(self.conv1(self.native_input(x)))))
        f = self.layer4(self.layer3(self.layer2(self.layer1(x))))
        return BackboneFeatures(f, f.mean(dim=(2, 3)))

    def stages(self) -> list[tuple[str, list[str]]]:
        return [("stem", ["conv1.", "bn1."])] + [(f"layer{i}", [f"layer{i}."]) for i in range(1, 5)]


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


def imagenet_file(backbone: str, download: bool = True) -> Path:
    """The hub cache file of a ResNet's torchvision ImageNet weights, downloaded there first when missing and
    `download` allows (a network is needed once). FileNotFoundError naming the path when it cannot be had."""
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


def load_torchvision_file(backbone: Backbone, path: Path) -> LoadReport:
    """A torchvision ResNet state dict (fc is reported as unexpected)."""
    return copy_matching(backbone, read_state_dict(path), path)


def _spec(name: str, builder: Any, channels: int) -> BackboneSpec:
    prior = Prior("imagenet", f"torchvision's ImageNet classification weights of {name}",
                  source="torchvision weights API (torch hub cache; downloaded once where a network is)",
                  licence="BSD-3-Clause (torchvision)", locate=partial(imagenet_file, name),
                  load=load_torchvision_file)
    return BackboneSpec(builder=lambda: ResNetBackbone(builder(weights=None), channels), out_channels=channels,
                        out_stride=32, embedding_dim=channels, normalization=IMAGENET, native_input_size=(224, 224),
                        priors={"imagenet": prior}, description=f"torchvision {name}")


SPECS: dict[str, BackboneSpec] = {
    "resnet18": _spec("resnet18", models.resnet18, 512),
    "resnet34": _spec("resnet34", models.resnet34, 512),
    "resnet50": _spec("resnet50", models.resnet50, 2048),
    "resnet101": _spec("resnet101", models.resnet101, 2048),
}
