"""PedRecNet model configuration: a dataclass that round-trips through a plain dict."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from pedrec.codecs import DEFAULT_PHI_SIGMA_DEG, DEFAULT_THETA_SIGMA_DEG
from pedrec.geometry import check_orientation_frame

ORIENTATION_READOUTS: tuple[str, ...] = ("circular", "linear")
ORIENTATION_LOSSES: tuple[str, ...] = ("bins_ce", "softargmax_l1")


@dataclass
class ModelConfig:
    """How to build a PedRecNet.

    backbone: a name in :data:`pedrec.nn.backbones.BACKBONES`.
    input_height / input_width: crop size in pixels (must be multiples of 32).
    deconv_channels: width of the deconvolution trunk and heads (256 in the paper).
    orientation_readout: "circular" (expectation of unit vectors over the phi bins) or "linear" (the reference).
    orientation_loss: "bins_ce" (cross-entropy on circular-Gaussian soft labels) or "softargmax_l1" (the paper).
    phi_sigma_deg / theta_sigma_deg: soft-label widths for "bins_ce".
    orientation_frame: the frame of the phi the network learns: "camera" (the PedRec labels) or "allocentric"
      (relative to the viewing ray through the hip, :func:`pedrec.geometry.change_phi_frame`).
    pretrained: ``imagenet`` (torchvision's ImageNet weights of the backbone, from torch's hub cache or downloaded),
      a local file with torchvision ImageNet or Simple-Baselines pose_resnet weights, or None.
    """

    backbone: str = "resnet50"
    input_height: int = 256
    input_width: int = 192
    deconv_channels: int = 256
    orientation_readout: str = "circular"
    orientation_loss: str = "bins_ce"
    phi_sigma_deg: float = DEFAULT_PHI_SIGMA_DEG
    theta_sigma_deg: float = DEFAULT_THETA_SIGMA_DEG
    orientation_frame: str = "camera"
    pretrained: str | None = None

    def __post_init__(self) -> None:
        self.validate()

    def validate(self) -> None:
        from pedrec.nn.backbones import BACKBONES  # local: backbones imports torch

        if self.backbone not in BACKBONES:
            raise ValueError(f"model config: unknown backbone {self.backbone!r}; choose from {sorted(BACKBONES)}")
        for key in ("input_height", "input_width"):
            v = getattr(self, key)
            if not isinstance(v, int) or v < 32 or v % 32:
                raise ValueError(f"model config: {key} must be a positive multiple of 32, got {v!r}")
        if not isinstance(self.deconv_channels, int) or self.deconv_channels < 1:
            raise ValueError(f"model config: deconv_channels must be a positive int, got {self.deconv_channels!r}")
        if self.orientation_readout not in ORIENTATION_READOUTS:
            raise ValueError(
                f"model config: orientation_readout must be one of {ORIENTATION_READOUTS}, "
                f"got {self.orientation_readout!r}"
            )
        if self.orientation_loss not in ORIENTATION_LOSSES:
            raise ValueError(
                f"model config: orientation_loss must be one of {ORIENTATION_LOSSES}, got {self.orientation_loss!r}"
            )
        for key in ("phi_sigma_deg", "theta_sigma_deg"):
            if not float(getattr(self, key)) > 0:
                raise ValueError(f"model config: {key} must be > 0, got {getattr(self, key)!r}")
        check_orientation_frame(self.orientation_frame, "model config: orientation_frame")

    @property
    def input_size(self) -> tuple[int, int]:
        """(height, width) of the input crop."""
        return self.input_height, self.input_width

    def to_dict(self) -> dict[str, Any]:
        """A plain dict (str/int/float/None values) for YAML files and checkpoints."""
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ModelConfig:
        """Build from a plain dict; unknown keys raise ValueError naming them."""
        if not isinstance(data, dict):
            raise ValueError(f"model config must be a mapping, got {type(data).__name__}")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"model config: unknown key(s) {unknown}; known keys are {sorted(known)}")
        return cls(**data)
