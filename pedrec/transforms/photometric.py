"""Photometric training augmentation of a uint8 RGB crop (numpy + OpenCV, no torch).

Labels never change: these are the appearance changes a camera and its pipeline make (colour, exposure, blur,
noise, resolution, compression) plus random erasing. Every draw comes from the generator it is given, so a
seeded stream gives the same crop; :class:`PhotometricConfig` with ``prob = 0`` (the default) is off.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

Range = tuple[float, float]


@dataclass(frozen=True)
class PhotometricConfig:
    """Ranges of the photometric chain. ``prob``: share of crops that get it at all; each step has its own share."""

    prob: float = 0.0
    brightness: float = 0.35  # multiply by U(1 - b, 1 + b)
    contrast: float = 0.35  # blend with the mean grey by U(1 - c, 1 + c)
    saturation: float = 0.5  # blend with the grey image by U(1 - s, 1 + s)
    hue_deg: float = 12.0  # rotate hue by U(-h, h) degrees
    gamma: float = 0.3  # gamma U(1 - g, 1 + g)
    gray_prob: float = 0.08
    blur_prob: float = 0.3
    blur_sigma_px: Range = (0.4, 1.6)
    lowres_prob: float = 0.3  # downscale then upscale: small people are soft in photographs
    lowres_scale: Range = (0.3, 0.8)
    noise_prob: float = 0.3
    noise_std: Range = (2.0, 10.0)  # 8-bit units
    jpeg_prob: float = 0.3
    jpeg_quality: Range = (25.0, 90.0)
    erase_prob: float = 0.3  # random erasing: 1-3 boxes of noise or a flat colour
    erase_area: Range = (0.02, 0.12)  # share of the crop per box

    def validate(self) -> None:
        """Raise ValueError naming the field when a value is out of range."""
        for name in ("prob", "gray_prob", "blur_prob", "lowres_prob", "noise_prob", "jpeg_prob", "erase_prob"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"{name}: {v} is not a probability in [0, 1]")
        for name in ("brightness", "contrast", "saturation", "gamma"):
            v = getattr(self, name)
            if not 0.0 <= v < 1.0:
                raise ValueError(f"{name}: {v} must be in [0, 1)")
        ranges = {
            "blur_sigma_px": (0.0, 20.0),
            "lowres_scale": (0.05, 1.0),
            "noise_std": (0.0, 100.0),
            "jpeg_quality": (5.0, 100.0),
            "erase_area": (0.0, 1.0),
        }
        for name, (lo, hi) in ranges.items():
            a, b = getattr(self, name)
            if not lo <= a <= b <= hi:
                raise ValueError(f"{name}: [{a}, {b}] must satisfy {lo} <= low <= high <= {hi}")


def _u(rng: np.random.Generator, r: Range) -> float:
    return float(rng.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])


def _colour(img: np.ndarray, rng: np.random.Generator, cfg: PhotometricConfig) -> np.ndarray:
    x = img.astype(np.float32)
    x *= 1.0 + cfg.brightness * (2.0 * rng.random() - 1.0)
    c = 1.0 + cfg.contrast * (2.0 * rng.random() - 1.0)
    x = (x - x.mean()) * c + x.mean()
    grey = x @ np.array([0.299, 0.587, 0.114], np.float32)
    s = 1.0 + cfg.saturation * (2.0 * rng.random() - 1.0)
    x = grey[..., None] + (x - grey[..., None]) * s
    x = np.clip(x, 0.0, 255.0)
    hue = cfg.hue_deg * (2.0 * rng.random() - 1.0)
    if cfg.hue_deg > 0 and abs(hue) > 0.5:
        hsv = cv2.cvtColor(x.astype(np.uint8), cv2.COLOR_RGB2HSV)
        hsv[..., 0] = ((hsv[..., 0].astype(np.int32) + int(round(hue / 2.0))) % 180).astype(np.uint8)  # OpenCV: 0-179
        x = cv2.cvtColor(hsv, cv2.COLOR_HSV2RGB).astype(np.float32)
    g = 1.0 + cfg.gamma * (2.0 * rng.random() - 1.0)
    x = 255.0 * (x / 255.0) ** g
    return np.clip(np.rint(x), 0, 255).astype(np.uint8)


def _erase(img: np.ndarray, rng: np.random.Generator, area: Range) -> np.ndarray:
    h, w = img.shape[:2]
    out = img.copy()
    for _ in range(int(rng.integers(1, 4))):
        a = _u(rng, area) * h * w
        aspect = float(np.exp(rng.uniform(np.log(0.3), np.log(3.3))))
        bh = int(min(h, max(1, round(np.sqrt(a * aspect)))))
        bw = int(min(w, max(1, round(np.sqrt(a / aspect)))))
        y0, x0 = int(rng.integers(0, h - bh + 1)), int(rng.integers(0, w - bw + 1))
        if rng.random() < 0.5:
            out[y0 : y0 + bh, x0 : x0 + bw] = rng.integers(0, 256, size=(bh, bw, 3), dtype=np.uint8)
        else:
            out[y0 : y0 + bh, x0 : x0 + bw] = rng.integers(0, 256, size=3, dtype=np.uint8)
    return out


def apply_photometric(crop: np.ndarray, rng: np.random.Generator, cfg: PhotometricConfig) -> np.ndarray:
    """The photometric chain on an HxWx3 uint8 RGB crop; returns a new array (the input is not changed)."""
    img = np.asarray(crop)
    if img.ndim != 3 or img.shape[2] != 3 or img.dtype != np.uint8:
        raise ValueError(f"expected an HxWx3 uint8 RGB crop, got {img.dtype} {img.shape}")
    # Draw every decision up front so that one step's draws never shift another's.
    u = rng.random(8)
    if cfg.prob <= 0.0 or u[0] >= cfg.prob:
        return img.copy()
    h, w = img.shape[:2]
    out = _colour(img, rng, cfg)
    if u[1] < cfg.gray_prob:
        grey = cv2.cvtColor(out, cv2.COLOR_RGB2GRAY)
        out = np.repeat(grey[..., None], 3, axis=2)
    if u[2] < cfg.lowres_prob:
        s = _u(rng, cfg.lowres_scale)
        small = cv2.resize(out, (max(4, round(w * s)), max(4, round(h * s))), interpolation=cv2.INTER_AREA)
        out = cv2.resize(small, (w, h), interpolation=cv2.INTER_LINEAR)
    if u[3] < cfg.blur_prob:
        sigma = _u(rng, cfg.blur_sigma_px)
        if sigma > 0:
            out = cv2.GaussianBlur(out, (0, 0), sigma)
    if u[4] < cfg.noise_prob:
        std = _u(rng, cfg.noise_std)
        noise = rng.normal(0.0, std, size=out.shape).astype(np.float32)
        out = np.clip(out.astype(np.float32) + noise, 0, 255).astype(np.uint8)
    if u[5] < cfg.jpeg_prob:
        q = int(round(_u(rng, cfg.jpeg_quality)))
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, q])
        if ok:
            out = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    if u[6] < cfg.erase_prob:
        out = _erase(out, rng, cfg.erase_area)
    return np.ascontiguousarray(out)
