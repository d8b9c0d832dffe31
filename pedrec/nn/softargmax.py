"""Differentiable read-outs: 2D soft-argmax over heatmaps and linear / circular expectations over bins.

Coordinates use the pixel-centre convention of :mod:`pedrec.geometry`: heatmap column j has its centre at
normalised x = (j + 0.5) / W, so a read-out times the crop size is a crop pixel coordinate. (The reference
uses linspace(0, 1, W), which is off by up to half a heatmap pixel against that convention.)
All read-outs compute in float32, also under bf16 autocast.
"""

from __future__ import annotations

import math

import torch

#: Below this resultant length the circular mean is undefined; the read-out returns 0.5 there.
CIRCULAR_EPS: float = 1e-6


def bin_centers(n: int, device: torch.device | None = None) -> torch.Tensor:
    """(n,) normalised centres (i + 0.5) / n of n equal bins over [0, 1)."""
    return (torch.arange(n, device=device, dtype=torch.float32) + 0.5) / n


def soft_argmax_2d(logits: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """(B, J, H, W) heatmap logits -> ((B, J, 2) expected [x, y] in [0, 1], (B, J, H, W) probabilities).

    Softmax over all H*W pixels of each map, no temperature.
    """
    if logits.dim() != 4:
        raise ValueError(f"soft_argmax_2d expects (B, J, H, W), got shape {tuple(logits.shape)}")
    b, j, h, w = logits.shape
    probs = torch.softmax(logits.float().reshape(b, j, h * w), dim=-1).reshape(b, j, h, w)
    x = (probs.sum(dim=2) * bin_centers(w, logits.device)).sum(dim=-1)
    y = (probs.sum(dim=3) * bin_centers(h, logits.device)).sum(dim=-1)
    return torch.stack([x, y], dim=-1), probs


def linear_expectation(logits: torch.Tensor) -> torch.Tensor:
    """(..., n) bin logits -> (...,) expectation of the bin centres in [0, 1] (the reference read-out)."""
    probs = torch.softmax(logits.float(), dim=-1)
    # Elementwise product and sum rather than a matmul, which autocast would run in bf16.
    return (probs * bin_centers(logits.shape[-1], logits.device)).sum(dim=-1)


def circular_expectation(logits: torch.Tensor) -> torch.Tensor:
    """(..., n) periodic bin logits -> (...,) circular mean in [0, 1): the angle of the expected unit vector.

    Mass split across the 0/1 seam averages to the seam, not to 0.5 as the linear expectation does.
    """
    s, c = _expected_unit_vector(logits)
    # Keep atan2 (and its gradient) finite where the resultant vanishes, e.g. a uniform distribution.
    degenerate = (s * s + c * c) < CIRCULAR_EPS**2
    s_safe = torch.where(degenerate, torch.zeros_like(s), s)
    c_safe = torch.where(degenerate, torch.ones_like(c), c)
    mean = torch.remainder(torch.atan2(s_safe, c_safe) / (2.0 * math.pi), 1.0)
    mean = torch.where(mean >= 1.0, mean - 1.0, mean)  # float rounding of remainder(-tiny, 1)
    return torch.where(degenerate, torch.full_like(mean, 0.5), mean)


def circular_resultant(logits: torch.Tensor) -> torch.Tensor:
    """(..., n) periodic bin logits -> (...,) length in [0, 1] of the expected unit vector.

    A confidence: near 1 for a sharp single peak, near 0 for a flat or two-sided (e.g. front/back) distribution.
    """
    s, c = _expected_unit_vector(logits)
    return torch.sqrt(s * s + c * c)


def _expected_unit_vector(logits: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    probs = torch.softmax(logits.float(), dim=-1)
    ang = 2.0 * math.pi * bin_centers(logits.shape[-1], logits.device)
    return (probs * torch.sin(ang)).sum(dim=-1), (probs * torch.cos(ang)).sum(dim=-1)
