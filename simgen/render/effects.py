"""Camera effects applied to rendered frames, after rendering: the frame as a real camera would record it.

In order: motion blur along the per-pixel image motion of the frame (from the actual motion of the bodies and, for
a moving camera, of the camera), defocus blur, exposure, white balance, vignetting, shot and read noise, gamma /
tone curve, chromatic aberration, downscale-upscale (small distant people are soft in photographs) and a JPEG
re-compression at a random quality. The final JPEG quality of the shard is `jpeg_quality` (applied when the frame is
encoded). Every effect is drawn per frame from its own range and is off when its range is zero (or its share is 0);
the draws come from the effects' own random stream, so effects never change what else a seed produces, and labels
never depend on them. Everything is vectorised numpy/OpenCV.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

MOTION_SAMPLES = 5  # samples along each pixel's motion vector
MIN_BLUR_PX = 0.5  # below this longest motion the blur is skipped


@dataclass(frozen=True)
class CameraEffects:
    """The effects of one frame (all off by default)."""

    exposure_time_s: float = 0.0  # shutter time: motion blur length = image velocity x exposure time
    defocus_sigma: float = 0.0  # Gaussian blur, px
    exposure: float = 1.0  # gain
    white_balance: float = 0.0  # red/blue gain shift: +warmer, -cooler
    vignetting: float = 0.0  # brightness loss in the corners (0..1)
    shot_noise: float = 0.0  # Poisson-like noise: std = shot_noise * sqrt(255 * value) in 8-bit units
    read_noise: float = 0.0  # Gaussian noise std, 8-bit units
    gamma: float = 1.0  # output = input ** (1 / gamma)
    tone: float = 0.0  # S-curve strength (0 = linear)
    chromatic_px: float = 0.0  # red/blue channel scale offset at the image corner, px
    downscale: float = 1.0  # downscale factor before upscaling back (1 = off)
    recompress_quality: int = 0  # JPEG quality of an extra encode/decode (0 = off)
    jpeg_quality: int = 90  # quality of the shard's JPEG
    seed: int = 0  # noise pattern


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])


def sample_effects(rng: np.random.Generator, cfg, jpeg_quality: tuple[int, int]) -> CameraEffects:
    """Draw one frame's effects from the `sensor:` section of a scenario (simgen.scene.scenario_config.SensorConfig)."""
    blur = _u(rng, cfg.blur_sigma_px) if rng.random() < cfg.blur_share else 0.0
    down = _u(rng, cfg.downscale) if rng.random() < cfg.downscale_share else 1.0
    recompress = int(rng.integers(cfg.recompress_quality[0], cfg.recompress_quality[1] + 1))
    return CameraEffects(
        exposure_time_s=_u(rng, cfg.exposure_time_s),
        defocus_sigma=blur,
        exposure=_u(rng, cfg.exposure),
        white_balance=_u(rng, cfg.white_balance),
        vignetting=_u(rng, cfg.vignetting),
        shot_noise=_u(rng, cfg.shot_noise),
        read_noise=_u(rng, cfg.noise_std),
        gamma=_u(rng, cfg.gamma),
        tone=_u(rng, cfg.tone),
        chromatic_px=_u(rng, cfg.chromatic_aberration_px),
        downscale=down,
        recompress_quality=recompress if rng.random() < cfg.recompress_share else 0,
        jpeg_quality=int(rng.integers(jpeg_quality[0], jpeg_quality[1] + 1)),
        seed=int(rng.integers(0, 2**31)),
    )


NOISE_MARGIN = 64  # px: noise patterns are windows of a larger field at a per-frame offset
_NOISE_FIELDS: dict[tuple[int, ...], np.ndarray] = {}
_VIGNETTE: dict[tuple[int, int], np.ndarray] = {}
_VIGNETTE3: dict[tuple[int, int], np.ndarray] = {}
_GRIDS: dict[tuple[int, int], np.ndarray] = {}


def _noise(shape: tuple[int, ...], seed: int) -> np.ndarray:
    """Unit Gaussian noise of `shape` for a frame: a window, at an offset drawn from `seed`, of a field made once
    per process from a fixed seed. Deterministic, and ~4x cheaper than drawing fresh noise for every frame."""
    field = _NOISE_FIELDS.get(shape)
    if field is None:
        big = (shape[0] + NOISE_MARGIN, shape[1] + NOISE_MARGIN) + tuple(shape[2:])
        field = _NOISE_FIELDS[shape] = np.random.default_rng(0x5EED).standard_normal(big, dtype=np.float32)
    dy, dx = np.random.default_rng(seed).integers(0, NOISE_MARGIN, 2)
    return field[dy : dy + shape[0], dx : dx + shape[1]]


def _radius2(h: int, w: int) -> np.ndarray:
    """Squared distance from the image centre, 1 at the corners (cached per size)."""
    r = _VIGNETTE.get((h, w))
    if r is None:
        y, x = np.mgrid[0:h, 0:w].astype(np.float32)
        r = ((x - (w - 1) / 2) ** 2 + (y - (h - 1) / 2) ** 2) / ((w / 2) ** 2 + (h / 2) ** 2)
        _VIGNETTE[(h, w)] = r = r[..., None].astype(np.float32)
    return r


def _grid(h: int, w: int) -> np.ndarray:
    """(h, w, 2) float32 pixel coordinates (x, y), cached per size."""
    g = _GRIDS.get((h, w))
    if g is None:
        y, x = np.mgrid[0:h, 0:w].astype(np.float32)
        g = _GRIDS[(h, w)] = np.ascontiguousarray(np.stack([x, y], axis=-1))
    return g


def _vignette(h: int, w: int, strength: float, gain: np.ndarray) -> np.ndarray:
    """(h, w, 3) float32 multiplier gain * (1 - strength * r^2) (two per-channel scalar passes)."""
    r3 = _VIGNETTE3.get((h, w))
    if r3 is None:
        r3 = _VIGNETTE3[(h, w)] = np.ascontiguousarray(np.repeat(_radius2(h, w), 3, axis=2))
    g = [float(c) for c in gain]
    return cv2.add(cv2.multiply(r3, tuple(-strength * c for c in g) + (0.0,)), tuple(g) + (0.0,))


def _gain_lut(gain: np.ndarray) -> np.ndarray:
    """(256, 1, 3) uint8 lookup table of a per-channel gain (rounded, saturated)."""
    x = np.arange(256, dtype=np.float32)[:, None] * gain[None, :]
    return np.clip(x + 0.5, 0, 255).astype(np.uint8)[:, None, :]


def motion_blur(img: np.ndarray, flow: np.ndarray, samples: int = MOTION_SAMPLES) -> np.ndarray:
    """Average `img` along each pixel's motion vector `flow` (H, W, 2 px, centred on the pixel); only the box of
    moving pixels is resampled (a static camera sees only the people move), with one sample per pixel of the
    longest motion (2 to `samples`); below MIN_BLUR_PX of longest motion the frame is returned as it is."""
    speed = cv2.max(np.abs(flow[..., 0]), np.abs(flow[..., 1]))
    moving = speed >= 0.25
    rows = np.flatnonzero(moving.any(axis=1))
    if not rows.size or float(speed.max()) < MIN_BLUR_PX:
        return img
    out = img.copy()
    cols = np.flatnonzero(moving.any(axis=0))
    y0, y1, x0, x1 = rows[0], rows[-1] + 1, cols[0], cols[-1] + 1
    f = np.ascontiguousarray(flow[y0:y1, x0:x1])
    grid = np.ascontiguousarray(_grid(*img.shape[:2])[y0:y1, x0:x1])
    n = int(np.clip(np.ceil(float(speed[y0:y1, x0:x1].max())) + 1, 2, samples))
    acc = np.zeros((y1 - y0, x1 - x0, img.shape[2]), np.float32)
    coords = np.empty_like(grid)
    for s in np.linspace(-0.5, 0.5, n, dtype=np.float32):
        cv2.scaleAdd(f, float(s), grid, dst=coords)
        cv2.accumulate(cv2.remap(img, coords, None, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE), acc)
    out[y0:y1, x0:x1] = cv2.convertScaleAbs(acc, alpha=1.0 / n)
    return out


def tone_lut(gamma: float, tone: float) -> np.ndarray:
    """The 256-entry uint8 curve of gamma (output = input ** (1 / gamma)) then the tone S-curve (smoothstep blend:
    more contrast in the mid-tones, soft shoulders)."""
    f = np.arange(256, dtype=np.float64) / 255.0
    if gamma != 1.0:
        f = f ** (1.0 / gamma)
    if tone > 0:
        f = f + tone * (f * f * (3 - 2 * f) - f)
    return np.clip(f * 255.0 + 0.5, 0, 255).astype(np.uint8)


def apply_effects(rgb: np.ndarray, fx: CameraEffects, flow_px_per_s: np.ndarray | None = None) -> np.ndarray:
    """The frame `rgb` (uint8 HxWx3) through the camera effects `fx`; `flow_px_per_s` (H, W, 2) is the image
    velocity of every pixel (px/s), blurred over `fx.exposure_time_s`."""
    img = rgb
    h, w = img.shape[:2]
    if flow_px_per_s is not None and fx.exposure_time_s > 0:
        img = motion_blur(img, flow_px_per_s * np.float32(fx.exposure_time_s))
    if fx.defocus_sigma > 0:
        img = cv2.GaussianBlur(img, (0, 0), fx.defocus_sigma)
    gain = np.array([1.0 + fx.white_balance, 1.0, 1.0 - fx.white_balance], np.float32) * np.float32(fx.exposure)
    if fx.vignetting > 0:  # gain x vignetting, one multiply (saturating, rounding)
        img = cv2.multiply(img, _vignette(h, w, fx.vignetting, gain), dtype=cv2.CV_8U)
    elif not np.allclose(gain, 1.0):  # a per-channel gain is a lookup
        img = cv2.LUT(img, _gain_lut(gain))
    if fx.shot_noise > 0 or fx.read_noise > 0:  # std = sqrt(read^2 + shot^2 * value) in 8-bit units
        lut = np.sqrt(np.float32(fx.read_noise**2) + np.float32(fx.shot_noise**2) * np.arange(256, dtype=np.float32))
        noise = cv2.multiply(cv2.LUT(img, lut), _noise(img.shape, fx.seed))
        img = cv2.add(img, noise, dtype=cv2.CV_8U)
    if fx.gamma != 1.0 or fx.tone > 0:
        img = cv2.LUT(img, tone_lut(fx.gamma, fx.tone))
    out = img if img is not rgb else rgb.copy()
    if fx.chromatic_px > 0:  # lateral chromatic aberration: red scaled out, blue in, about the centre
        s = fx.chromatic_px / (0.5 * float(np.hypot(w, h)))
        for c, k in ((0, 1 + s), (2, 1 - s)):  # (one plane at a time: cv2.split/merge cost more than the warps)
            m = np.float32([[k, 0, (1 - k) * (w - 1) / 2], [0, k, (1 - k) * (h - 1) / 2]])
            out[..., c] = cv2.warpAffine(np.ascontiguousarray(out[..., c]), m, (w, h), flags=cv2.INTER_LINEAR,
                                         borderMode=cv2.BORDER_REFLECT)
    if fx.downscale < 1.0:
        small = (max(1, round(w * fx.downscale)), max(1, round(h * fx.downscale)))
        # down to >= half size a bilinear sample is a 2x2 average, as good as (and 3x faster than) INTER_AREA
        down = cv2.INTER_LINEAR if fx.downscale >= 0.5 else cv2.INTER_AREA
        out = cv2.resize(cv2.resize(out, small, interpolation=down), (w, h), interpolation=cv2.INTER_LINEAR)
    if fx.recompress_quality > 0:
        ok, buf = cv2.imencode(".jpg", cv2.cvtColor(out, cv2.COLOR_RGB2BGR),
                               [cv2.IMWRITE_JPEG_QUALITY, int(fx.recompress_quality)])
        out = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    return np.ascontiguousarray(out)
