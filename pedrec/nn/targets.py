"""Torch versions of the soft bin labels in :mod:`pedrec.codecs` (same constants, same bins), for the loss."""

from __future__ import annotations

import torch

from pedrec.codecs import PHI_BINS, PHI_RANGE_DEG, THETA_BINS, THETA_RANGE_DEG


def _centers_deg(num_bins: int, range_deg: float, device: torch.device) -> torch.Tensor:
    return (torch.arange(num_bins, device=device, dtype=torch.float32) + 0.5) * (range_deg / num_bins)


def phi_soft_labels(phi_norm: torch.Tensor, sigma_deg: float, num_bins: int = PHI_BINS) -> torch.Tensor:
    """(N,) phi / 360 -> (N, num_bins) circular-Gaussian soft labels (as :func:`pedrec.codecs.phi_soft_labels`)."""
    phi = phi_norm.float().unsqueeze(-1) * PHI_RANGE_DEG
    d = torch.remainder(_centers_deg(num_bins, PHI_RANGE_DEG, phi.device) - phi, PHI_RANGE_DEG)
    d = torch.minimum(d, PHI_RANGE_DEG - d)
    w = torch.exp(-0.5 * (d / sigma_deg) ** 2)
    return w / w.sum(dim=-1, keepdim=True)


def theta_soft_labels(theta_norm: torch.Tensor, sigma_deg: float, num_bins: int = THETA_BINS) -> torch.Tensor:
    """(N,) theta / 180 -> (N, num_bins) Gaussian soft labels (as :func:`pedrec.codecs.theta_soft_labels`)."""
    theta = theta_norm.float().unsqueeze(-1) * THETA_RANGE_DEG
    d = _centers_deg(num_bins, THETA_RANGE_DEG, theta.device) - theta
    w = torch.exp(-0.5 * (d / sigma_deg) ** 2)
    return w / w.sum(dim=-1, keepdim=True)
