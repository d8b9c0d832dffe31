"""Camera sensor effects applied to rendered frames: background photos, exposure, blur, noise.

JPEG compression (the last artefact) happens when the frame is encoded into the shard.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np


@dataclass(frozen=True)
class SensorEffects:
    noise_std: float = 0.0  # Gaussian noise, 8-bit units
    blur_sigma: float = 0.0  # Gaussian blur sigma in px (0 = none)
    exposure: float = 1.0  # gain
    jpeg_quality: int = 90
    seed: int = 0


def sample_sensor(
    rng: np.random.Generator,
    noise_std: tuple[float, float],
    blur_share: float,
    blur_sigma: tuple[float, float],
    exposure: tuple[float, float],
    jpeg_quality: tuple[int, int],
) -> SensorEffects:
    """Draw the effects of one frame."""
    blur = float(rng.uniform(*blur_sigma)) if rng.random() < blur_share else 0.0
    return SensorEffects(
        noise_std=float(rng.uniform(*noise_std)),
        blur_sigma=blur,
        exposure=float(rng.uniform(*exposure)),
        jpeg_quality=int(rng.integers(jpeg_quality[0], jpeg_quality[1] + 1)),
        seed=int(rng.integers(0, 2**31)),
    )


def fit_background(photo: np.ndarray, width: int, height: int, rng: np.random.Generator) -> np.ndarray:
    """A random crop of `photo` covering the frame's aspect ratio, resized to width x height."""
    h, w = photo.shape[:2]
    target = width / height
    if w / h > target:
        cw, ch = int(h * target), h
    else:
        cw, ch = w, int(w / target)
    scale = rng.uniform(0.7, 1.0)
    cw, ch = max(8, int(cw * scale)), max(8, int(ch * scale))
    x0 = int(rng.integers(0, w - cw + 1))
    y0 = int(rng.integers(0, h - ch + 1))
    crop = photo[y0 : y0 + ch, x0 : x0 + cw]
    return cv2.resize(crop, (width, height), interpolation=cv2.INTER_AREA)


NOISE_MARGIN = 64  # px: noise patterns are windows of a larger field at a per-frame offset
_NOISE_FIELDS: dict[tuple[int, ...], np.ndarray] = {}


def _noise(shape: tuple[int, ...], seed: int) -> np.ndarray:
    """Unit Gaussian noise of `shape` for a frame: a window, at an offset drawn from `seed`, of a field made once
    per process from a fixed seed. Deterministic, and ~4x cheaper than drawing fresh noise for every frame."""
    field = _NOISE_FIELDS.get(shape)
    if field is None:
        big = (shape[0] + NOISE_MARGIN, shape[1] + NOISE_MARGIN) + tuple(shape[2:])
        field = _NOISE_FIELDS[shape] = np.random.default_rng(0x5EED).standard_normal(big, dtype=np.float32)
    dy, dx = np.random.default_rng(seed).integers(0, NOISE_MARGIN, 2)
    return np.ascontiguousarray(field[dy : dy + shape[0], dx : dx + shape[1]])


def apply_sensor(
    rgb: np.ndarray, fx: SensorEffects, background: np.ndarray | None = None, background_mask: np.ndarray | None = None
) -> np.ndarray:
    """Composite the background photo where `background_mask` is set, then exposure, blur and noise (uint8)."""
    img = rgb
    if background is not None and background_mask is not None:
        alpha = cv2.GaussianBlur(background_mask.astype(np.float32), (3, 3), 0.6)[..., None]  # soft edge
        img = (img * (1 - alpha) + background * alpha + 0.5).astype(np.uint8)
    if fx.exposure != 1.0:
        img = cv2.convertScaleAbs(img, alpha=fx.exposure)
    if fx.blur_sigma > 0:
        img = cv2.GaussianBlur(img, (0, 0), fx.blur_sigma)
    if fx.noise_std > 0:
        img = cv2.add(img, _noise(img.shape, fx.seed) * np.float32(fx.noise_std), dtype=cv2.CV_8U)
    return np.ascontiguousarray(img)
