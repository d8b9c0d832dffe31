"""PedRecNet: one network for 2D pose, 3D pose, joint visibility and body/head orientation of a person crop."""

from __future__ import annotations

from typing import NamedTuple

import torch
from torch import nn

from pedrec.nn.backbones import build_backbone
from pedrec.nn.config import ModelConfig
from pedrec.nn.heads import DeconvBlock, OrientationHead, Pose2DHead, Pose3DHead, VisibilityHead
from pedrec.nn.pretrained import load_pretrained
from pedrec.nn.softargmax import circular_expectation, linear_expectation
from pedrec.skeleton import NUM_JOINTS


class PedRecOutput(NamedTuple):
    """Network outputs; all float32. Normalised units as in :mod:`pedrec.codecs`.

    joints_2d (B, 26, 2): [x / W, y / H] of the crop.            joints_3d (B, 26, 3): (mm + 1500) / 3000.
    visibility (B, 26): probability that the joint is visible.   visibility_logits (B, 26).
    orientation (B, 2, 2): [body, head] x [theta / 180, phi / 360].
    body_theta_logits / head_theta_logits (B, 180), body_phi_logits / head_phi_logits (B, 360).
    """

    joints_2d: torch.Tensor
    joints_3d: torch.Tensor
    visibility: torch.Tensor
    visibility_logits: torch.Tensor
    orientation: torch.Tensor
    body_theta_logits: torch.Tensor
    body_phi_logits: torch.Tensor
    head_theta_logits: torch.Tensor
    head_phi_logits: torch.Tensor


def upsamplings(out_stride: int) -> int:
    """Deconvolutions (x2 each) from a backbone's stride to the heads' stride 4."""
    n = max(int(out_stride).bit_length() - 1 - 2, 0)
    if out_stride != 4 << n:
        raise ValueError(f"backbone stride must be 4 times a power of 2, got {out_stride}")
    return n


class PedRecNet(nn.Module):
    """backbone -> shared deconvs -> separate 2D / 3D heads, each with its own last block; visibility and
    orientation heads. With a stride-32 backbone (the paper): 2 shared deconvs and one per head; with a stride-4
    one (BlazePose's decoder): none shared and a 3x3 conv block per head.

    Gradient semantics: the visibility head sees detached heatmap logits and the orientation head detached 3D
    joints, so neither trains the pose path through those inputs; the orientation head's pooled visual
    features are not detached and do train the backbone.
    """

    def __init__(self, config: ModelConfig | None = None) -> None:
        super().__init__()
        self.config = config if config is not None else ModelConfig()
        cfg = self.config
        self.backbone = build_backbone(cfg.backbone)
        n_stages = len(self.backbone.stages())
        if cfg.frozen_stages > n_stages:
            raise ValueError(f"frozen_stages: {cfg.frozen_stages}, but backbone {cfg.backbone!r} has {n_stages} "
                             f"stages ({', '.join(name for name, _ in self.backbone.stages())})")
        c = cfg.deconv_channels
        n_up = upsamplings(self.backbone.out_stride)
        shared = [DeconvBlock(self.backbone.out_channels if i == 0 else c, c) for i in range(n_up - 1)]
        self.deconv_shared = nn.Sequential(*shared)
        head_in = c if shared else self.backbone.out_channels
        self.head_2d = Pose2DHead(c, NUM_JOINTS, in_channels=head_in, upsample=n_up > 0)
        self.head_3d = Pose3DHead(c, NUM_JOINTS, in_channels=head_in, upsample=n_up > 0)
        self.heatmap_size = (cfg.input_height // 4, cfg.input_width // 4)
        self.head_visibility = VisibilityHead(2 * NUM_JOINTS, self.heatmap_size, NUM_JOINTS)
        self.head_orientation = OrientationHead(self.backbone.embedding_dim, NUM_JOINTS)
        self._readout = circular_expectation if cfg.orientation_readout == "circular" else linear_expectation

    def forward(self, images: torch.Tensor) -> PedRecOutput:
        """(B, 3, H, W) ImageNet-normalised crops of the configured size -> :class:`PedRecOutput`."""
        h, w = self.config.input_size
        if not torch.jit.is_tracing() and (images.dim() != 4 or tuple(images.shape[1:]) != (3, h, w)):
            raise ValueError(f"PedRecNet expects (B, 3, {h}, {w}) input, got {tuple(images.shape)}")
        features, embedding = self.backbone.forward_features(images)
        shared = self.deconv_shared(features)
        joints_2d, logits_2d = self.head_2d(shared)
        joints_3d, logits_3d = self.head_3d(shared)
        vis_logits = self.head_visibility(torch.cat([logits_2d, logits_3d], dim=1).detach()).float()
        bt, bp, ht, hp = (t.float() for t in self.head_orientation(embedding, joints_3d.detach()))
        orientation = torch.stack(
            [
                torch.stack([linear_expectation(bt), self._readout(bp)], dim=-1),
                torch.stack([linear_expectation(ht), self._readout(hp)], dim=-1),
            ],
            dim=1,
        )
        return PedRecOutput(
            joints_2d=joints_2d,
            joints_3d=joints_3d,
            visibility=torch.sigmoid(vis_logits),
            visibility_logits=vis_logits,
            orientation=orientation,
            body_theta_logits=bt,
            body_phi_logits=bp,
            head_theta_logits=ht,
            head_phi_logits=hp,
        )


def build_model(config: ModelConfig | None = None, load_pretrained_weights: bool = True) -> PedRecNet:
    """Build a PedRecNet; loads ``config.pretrained`` (a prior of the backbone or a local file) when set and asked
    to."""
    model = PedRecNet(config)
    if load_pretrained_weights and model.config.pretrained:
        report = load_pretrained(model, model.config.pretrained)
        print(report.summary())
    return model


def count_parameters(module: nn.Module) -> int:
    """Number of parameters (trainable or not)."""
    return sum(p.numel() for p in module.parameters())
