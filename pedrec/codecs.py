"""Network target encodings: the one definition of how labels map to network outputs and back.

Torch-free (numpy). The torch side (:mod:`pedrec.nn`) imports the constants defined here.

- 3D joints: hip-relative mm -> ``(mm + 1500) / 3000``; a +-1500 mm cube around the hip maps to [0, 1]^3.
- 2D joints: crop pixels (origin at the crop's top-left corner) -> divided by the crop size (W, H).
- Orientation: [theta, phi] degrees -> ``[theta / 180, phi / 360]``.
- Orientation bins: ``THETA_BINS`` bins over [0, 180) and ``PHI_BINS`` over [0, 360); bin ``i`` covers
  ``[i * w, (i + 1) * w)`` and its centre is ``(i + 0.5) * w``. Soft labels: a Gaussian over the theta bins and
  a circular (wrapped) Gaussian over the phi bins, each summing to 1.
"""

from __future__ import annotations

import numpy as np

#: Input normalisation of the RGB crops (ImageNet statistics, images in [0, 1]).
IMAGENET_MEAN: np.ndarray = np.array([0.485, 0.456, 0.406], dtype=np.float32)
IMAGENET_STD: np.ndarray = np.array([0.229, 0.224, 0.225], dtype=np.float32)
IMAGENET_MEAN.setflags(write=False)
IMAGENET_STD.setflags(write=False)
#: 3D target normalisation: ``(mm + JOINTS_3D_OFFSET_MM) / JOINTS_3D_RANGE_MM``.
JOINTS_3D_OFFSET_MM: float = 1500.0
JOINTS_3D_RANGE_MM: float = 3000.0
#: Angle ranges in degrees: theta in [0, 180], phi in [0, 360).
THETA_RANGE_DEG: float = 180.0
PHI_RANGE_DEG: float = 360.0
#: Number of orientation bins (1 degree each, as the reference).
THETA_BINS: int = 180
PHI_BINS: int = 360
#: Default soft-label widths in degrees for the bin classification loss.
DEFAULT_PHI_SIGMA_DEG: float = 8.0
DEFAULT_THETA_SIGMA_DEG: float = 8.0


def encode_joints_3d(joints_mm: np.ndarray) -> np.ndarray:
    """Hip-relative 3D joints in mm (..., 3) -> normalised network targets (..., 3)."""
    return (np.asarray(joints_mm, dtype=np.float32) + JOINTS_3D_OFFSET_MM) / JOINTS_3D_RANGE_MM


def decode_joints_3d(joints_norm: np.ndarray) -> np.ndarray:
    """Normalised 3D network output (..., 3) -> hip-relative mm (..., 3)."""
    return np.asarray(joints_norm, dtype=np.float32) * JOINTS_3D_RANGE_MM - JOINTS_3D_OFFSET_MM


def _crop_size(crop_size: tuple[float, float] | np.ndarray) -> np.ndarray:
    size = np.asarray(crop_size, dtype=np.float32).reshape(-1)
    if size.shape != (2,) or np.any(size <= 0):
        raise ValueError(f"crop_size must be (width, height) > 0, got {crop_size!r}")
    return size


def encode_joints_2d(joints_px: np.ndarray, crop_size: tuple[float, float] | np.ndarray) -> np.ndarray:
    """2D joints in crop pixels (..., 2) [x, y] -> normalised by the crop size (width, height)."""
    return np.asarray(joints_px, dtype=np.float32) / _crop_size(crop_size)


def decode_joints_2d(joints_norm: np.ndarray, crop_size: tuple[float, float] | np.ndarray) -> np.ndarray:
    """Normalised 2D network output (..., 2) -> crop pixels for a crop of (width, height)."""
    return np.asarray(joints_norm, dtype=np.float32) * _crop_size(crop_size)


def encode_orientation(angles_deg: np.ndarray) -> np.ndarray:
    """[theta, phi] in degrees (..., 2) -> [theta / 180, phi / 360] (phi wrapped into [0, 360) first)."""
    a = np.asarray(angles_deg, dtype=np.float64)
    if a.shape[-1:] != (2,):
        raise ValueError(f"orientation must have a last axis of 2 (theta, phi), got shape {a.shape}")
    theta = a[..., 0] / THETA_RANGE_DEG
    phi = np.mod(a[..., 1], PHI_RANGE_DEG) / PHI_RANGE_DEG
    phi = np.where(phi >= 1.0, 0.0, phi)
    return np.stack([theta, phi], axis=-1).astype(np.float32)


def decode_orientation(orientation_norm: np.ndarray) -> np.ndarray:
    """Normalised [theta, phi] (..., 2) -> degrees, phi wrapped into [0, 360)."""
    o = np.asarray(orientation_norm, dtype=np.float64)
    theta = o[..., 0] * THETA_RANGE_DEG
    phi = np.mod(o[..., 1] * PHI_RANGE_DEG, PHI_RANGE_DEG)
    return np.stack([theta, np.where(phi >= PHI_RANGE_DEG, 0.0, phi)], axis=-1)


def bin_centers_deg(num_bins: int, range_deg: float) -> np.ndarray:
    """Centres of ``num_bins`` equal bins over [0, range_deg): ``(i + 0.5) * range_deg / num_bins``."""
    if num_bins < 1:
        raise ValueError(f"num_bins must be >= 1, got {num_bins}")
    return (np.arange(num_bins, dtype=np.float64) + 0.5) * (range_deg / num_bins)


def phi_soft_labels(
    phi_deg: np.ndarray, sigma_deg: float = DEFAULT_PHI_SIGMA_DEG, num_bins: int = PHI_BINS
) -> np.ndarray:
    """Circular-Gaussian soft labels (..., num_bins) over the phi bins, each row summing to 1.

    The distance from a bin centre to the label is the wrapped angular distance, so a label at 359 deg puts
    as much weight on the bin at 0.5 deg as on the one at 357.5 deg.
    """
    if sigma_deg <= 0:
        raise ValueError(f"sigma_deg must be > 0, got {sigma_deg}")
    phi = np.asarray(phi_deg, dtype=np.float64)[..., None]
    d = np.abs(np.mod(bin_centers_deg(num_bins, PHI_RANGE_DEG) - phi, PHI_RANGE_DEG))
    d = np.minimum(d, PHI_RANGE_DEG - d)
    w = np.exp(-0.5 * (d / sigma_deg) ** 2)
    return (w / w.sum(axis=-1, keepdims=True)).astype(np.float32)


def theta_soft_labels(
    theta_deg: np.ndarray, sigma_deg: float = DEFAULT_THETA_SIGMA_DEG, num_bins: int = THETA_BINS
) -> np.ndarray:
    """Gaussian soft labels (..., num_bins) over the theta bins (not wrapped), each row summing to 1."""
    if sigma_deg <= 0:
        raise ValueError(f"sigma_deg must be > 0, got {sigma_deg}")
    theta = np.asarray(theta_deg, dtype=np.float64)[..., None]
    d = bin_centers_deg(num_bins, THETA_RANGE_DEG) - theta
    w = np.exp(-0.5 * (d / sigma_deg) ** 2)
    return (w / w.sum(axis=-1, keepdims=True)).astype(np.float32)


def circular_expectation_deg(probs: np.ndarray, range_deg: float = PHI_RANGE_DEG) -> np.ndarray:
    """Circular mean (degrees in [0, range_deg)) of distributions (..., n) over n equal periodic bins."""
    p = np.asarray(probs, dtype=np.float64)
    ang = np.radians(bin_centers_deg(p.shape[-1], range_deg) * (360.0 / range_deg))
    mean = np.degrees(np.arctan2(p @ np.sin(ang), p @ np.cos(ang))) % 360.0
    mean = mean * (range_deg / 360.0)
    return np.where(mean >= range_deg, 0.0, mean)


def linear_expectation_deg(probs: np.ndarray, range_deg: float) -> np.ndarray:
    """Linear expectation (degrees) of distributions (..., n) over n equal bins covering [0, range_deg)."""
    p = np.asarray(probs, dtype=np.float64)
    return p @ bin_centers_deg(p.shape[-1], range_deg)
