"""PedRecNet building blocks: deconvolution blocks and the 2D, 3D, visibility and orientation heads."""

from __future__ import annotations

import torch
from torch import nn

from pedrec.codecs import PHI_BINS, THETA_BINS
from pedrec.nn.softargmax import soft_argmax_2d
from pedrec.skeleton import NUM_JOINTS


class DeconvBlock(nn.Sequential):
    """ConvTranspose2d(k=4, s=2, p=1, no bias) -> BN -> ReLU: doubles the spatial size."""

    def __init__(self, in_channels: int, out_channels: int) -> None:
        super().__init__(
            nn.ConvTranspose2d(in_channels, out_channels, kernel_size=4, stride=2, padding=1, bias=False),
            nn.BatchNorm2d(out_channels),
            nn.ReLU(inplace=True),
        )


class ConvBlock(nn.Sequential):
    """Conv2d(k=3, s=1, p=1, no bias) -> BN -> ReLU: keeps the spatial size (heads on a stride-4 backbone)."""

    def __init__(self, in_channels: int, out_channels: int) -> None:
        super().__init__(
            nn.Conv2d(in_channels, out_channels, kernel_size=3, padding=1, bias=False),
            nn.BatchNorm2d(out_channels),
            nn.ReLU(inplace=True),
        )


def head_block(in_channels: int, channels: int, upsample: bool) -> nn.Sequential:
    """A head's own block: a deconv (x2) on a trunk above stride 4, a 3x3 conv on one at stride 4."""
    return DeconvBlock(in_channels, channels) if upsample else ConvBlock(in_channels, channels)


class Pose2DHead(nn.Module):
    """Its own block (third deconv), 1x1 conv to one heatmap per joint, 2D soft-argmax.

    On a stride-4 trunk (no upsampling) a second 1x1 conv (``direct``) maps the trunk's features straight to heatmap
    logits and is added: where the backbone already computes heatmaps (BlazePose's decoder), a prior can fill it
    while the block's own conv starts at zero (:meth:`zero_block_output`), so training starts from the prior's 2D.
    """

    def __init__(self, channels: int, num_joints: int = NUM_JOINTS, in_channels: int | None = None,
                 upsample: bool = True) -> None:
        super().__init__()
        in_channels = in_channels or channels
        self.deconv = head_block(in_channels, channels, upsample)
        self.heatmap = nn.Conv2d(channels, num_joints, kernel_size=1)
        self.direct = None if upsample else nn.Conv2d(in_channels, num_joints, kernel_size=1)

    def zero_block_output(self) -> None:
        """Zero the block path's heatmap conv: the logits are then the direct conv's alone."""
        nn.init.zeros_(self.heatmap.weight)
        nn.init.zeros_(self.heatmap.bias)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """-> ((B, J, 2) [x, y] in [0, 1], (B, J, H, W) heatmap logits)."""
        logits = self.heatmap(self.deconv(x))
        if self.direct is not None:
            logits = logits + self.direct(x)
        coords, _ = soft_argmax_2d(logits)
        return coords, logits


class Pose3DHead(nn.Module):
    """Its own block (third deconv), 1x1 convs to a heatmap and a depth map per joint.

    x, y: 2D soft-argmax of the heatmap with y flipped to point up (y = 1 - v); z: the heatmap's softmax
    weights applied to the sigmoid of the depth map. All three in [0, 1] (see :mod:`pedrec.codecs`).
    """

    def __init__(self, channels: int, num_joints: int = NUM_JOINTS, in_channels: int | None = None,
                 upsample: bool = True) -> None:
        super().__init__()
        self.deconv = head_block(in_channels or channels, channels, upsample)
        self.heatmap = nn.Conv2d(channels, num_joints, kernel_size=1)
        self.depth = nn.Conv2d(channels, num_joints, kernel_size=1)

    def forward(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """-> ((B, J, 3) normalised [x, y, z], (B, J, H, W) heatmap logits)."""
        f = self.deconv(x)
        logits = self.heatmap(f)
        xy, probs = soft_argmax_2d(logits)
        z = (probs * torch.sigmoid(self.depth(f).float())).sum(dim=(2, 3)).clamp(0.0, 1.0)  # rounding can pass 1
        return torch.stack([xy[..., 0], 1.0 - xy[..., 1], z], dim=-1), logits


class VisibilityHead(nn.Module):
    """Joint visibility from the (detached) 2D and 3D heatmap logits.

    conv3x3 (no pad) -> ReLU -> conv3x3 (no pad) -> ReLU -> maxpool 2 -> dropout .25 -> FC 128 -> ReLU ->
    dropout .5 -> FC J. The first FC is sized from the heatmap size, so any input size works.
    """

    def __init__(self, in_channels: int, heatmap_size: tuple[int, int], num_joints: int = NUM_JOINTS) -> None:
        super().__init__()
        h, w = heatmap_size
        ph, pw = (h - 4) // 2, (w - 4) // 2
        if ph < 1 or pw < 1:
            raise ValueError(f"heatmap size {heatmap_size} is too small for the visibility head (need >= 6x6)")
        self.features = nn.Sequential(
            nn.Conv2d(in_channels, 64, kernel_size=3),
            nn.ReLU(inplace=True),
            nn.Conv2d(64, 64, kernel_size=3),
            nn.ReLU(inplace=True),
            nn.MaxPool2d(2),
            nn.Dropout(0.25),
        )
        self.classifier = nn.Sequential(
            nn.Linear(64 * ph * pw, 128),
            nn.ReLU(inplace=True),
            nn.Dropout(0.5),
            nn.Linear(128, num_joints),
        )

    def forward(self, heatmap_logits: torch.Tensor) -> torch.Tensor:
        """(B, C, H, W) -> (B, J) visibility logits."""
        return self.classifier(torch.flatten(self.features(heatmap_logits), 1))


class OrientationHead(nn.Module):
    """Body and head orientation bins from pooled visual features plus features of the (detached) 3D joints.

    Pose path: (B, 3, J) -> 3 x [ConvTranspose1d(k=3) -> BN -> ReLU], channels 3 -> 6 -> 12 -> 24, length
    J -> J + 6, flattened (768 for 26 joints). Four FCs on [visual, pose]: body theta / phi, head theta / phi.
    """

    def __init__(self, visual_channels: int, num_joints: int = NUM_JOINTS) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for cin, cout in ((3, 6), (6, 12), (12, 24)):
            layers += [nn.ConvTranspose1d(cin, cout, kernel_size=3), nn.BatchNorm1d(cout), nn.ReLU(inplace=True)]
        self.pose_features = nn.Sequential(*layers)
        width = visual_channels + 24 * (num_joints + 6)
        self.body_theta = nn.Linear(width, THETA_BINS)
        self.body_phi = nn.Linear(width, PHI_BINS)
        self.head_theta = nn.Linear(width, THETA_BINS)
        self.head_phi = nn.Linear(width, PHI_BINS)

    def forward(
        self, visual: torch.Tensor, joints_3d: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
        """visual (B, C), joints_3d (B, J, 3) -> logits body theta, body phi, head theta, head phi."""
        pose = torch.flatten(self.pose_features(joints_3d.transpose(1, 2)), 1)
        f = torch.cat([visual, pose.to(visual.dtype)], dim=1)
        return self.body_theta(f), self.body_phi(f), self.head_theta(f), self.head_phi(f)
