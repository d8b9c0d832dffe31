"""Putting rendered people on real photographs.

Backdrop compositing: the scene is rendered as usual (same geometry, so the same labels), but its ground, road,
sidewalks and facades are flat grey shadow catchers. In the output, every pixel of a catcher shows the photograph,
darkened by the catcher's shadow factor (rendered brightness over its unshadowed brightness), so people and props
cast their shadows onto the photo; people and props stay rendered, and the sky shows the photo. The photo is placed
so that its horizon row lies on the rendered horizon (given by the camera pitch) and, for panorama views with a
known field of view, at the scale of the rendered camera, so that people stand on its ground at a plausible size.

Sky compositing (any folder of photos without geometry): a fitted photo only where nothing was rendered.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from simgen.labels.visibility import BACKGROUND

PANORAMA_FOCAL = 256.0  # px: the 90-degree, 512 px cube faces of the shipped panorama views


@dataclass(frozen=True)
class Placement:
    """Where a photo goes in the frame: scale and the top-left of the frame in the scaled photo (px)."""

    scale: float
    x0: float
    y0: float


def horizon_row(height: int, fovy_deg: float, pitch_rad: float) -> float:
    """Image row (px from the top) of the horizon of a camera pitched by `pitch_rad` (up positive)."""
    f = 0.5 * height / np.tan(np.radians(fovy_deg) / 2)
    return 0.5 * height + f * np.tan(pitch_rad)


def place_photo(
    photo_hw: tuple[int, int],
    horizon_frac: float,
    width: int,
    height: int,
    horizon_px: float,
    rng: np.random.Generator,
    focal_px: float | None = None,
    photo_focal: float | None = None,
    zoom: tuple[float, float] = (1.0, 1.3),
) -> Placement:
    """Scale and offset of a photo (h, w) so that it covers the frame and its horizon row lands on `horizon_px`
    (as close as covering allows); with both focal lengths known, the scale makes the photo's camera match."""
    ph, pw = photo_hw
    cover = max(width / pw, height / ph)
    if focal_px is not None and photo_focal is not None:
        scale = max(cover, focal_px / photo_focal)
    else:
        scale = cover * float(rng.uniform(*zoom))
    y0 = horizon_frac * ph * scale - horizon_px
    y0 = float(np.clip(y0, 0.0, ph * scale - height))
    x0 = float(rng.uniform(0.0, max(0.0, pw * scale - width)))
    return Placement(scale, x0, y0)


def warp_photo(photo: np.ndarray, p: Placement, width: int, height: int) -> np.ndarray:
    """The frame-sized view of `photo` under placement `p` (area-averaged when shrinking)."""
    m = np.float32([[p.scale, 0, -p.x0], [0, p.scale, -p.y0]])
    interp = cv2.INTER_AREA if p.scale < 1 else cv2.INTER_LINEAR
    return cv2.warpAffine(photo, m, (width, height), flags=interp, borderMode=cv2.BORDER_REFLECT)


def world_heights(depth: np.ndarray, K: np.ndarray, cam_to_world_mm: np.ndarray) -> np.ndarray:
    """(H, W) world height (m) of the surface seen at each pixel, from the depth map (m along the camera axis)."""
    H, W = depth.shape
    v, u = np.mgrid[0:H, 0:W].astype(np.float32)
    z = depth.astype(np.float32)
    x = (u + 0.5 - np.float32(K[0, 2])) * z / np.float32(K[0, 0])
    y = (np.float32(K[1, 2]) - v - 0.5) * z / np.float32(K[1, 1])
    R = cam_to_world_mm[2, :3].astype(np.float32)
    return R[0] * x + R[1] * y + R[2] * z + np.float32(cam_to_world_mm[2, 3] / 1000.0)


def shadow_factor(rgb: np.ndarray, catcher_id: np.ndarray, flat: np.ndarray | None = None) -> np.ndarray:
    """(H, W) brightness of each catcher pixel over its catcher's unshadowed brightness (1 elsewhere).

    A flat, untextured, non-specular surface under directional lights has one colour where it is lit; the 95th
    percentile of each catcher's brightness is that colour, and shadows are darker in proportion. `flat` limits
    this to the horizontal faces (the kerbs' and facades' sides keep the photo as it is)."""
    luma = rgb.astype(np.float32) @ np.float32([0.299, 0.587, 0.114])
    out = np.ones(luma.shape, np.float32)
    sel = catcher_id >= 0 if flat is None else (catcher_id >= 0) & flat
    for cid in np.unique(catcher_id[sel]):
        m = sel & (catcher_id == cid)
        ref = float(np.percentile(luma[m], 95))
        if ref > 1.0:
            out[m] = np.clip(luma[m] / ref, 0.0, 1.0)
    return out


FLAT_HEIGHTS_M = (0.0, 0.12)  # the ground and road, the sidewalk tops (simgen.scene.world.SIDEWALK_HEIGHT)


def composite_backdrop(
    rgb: np.ndarray,
    photo_view: np.ndarray,
    owner: np.ndarray,
    catcher_id: np.ndarray,
    heights: np.ndarray | None = None,
    shadows: bool = True,
) -> np.ndarray:
    """Rendered people and props over the photo: catchers show the photo times their shadow factor, the sky shows
    the photo, everything else stays rendered. `catcher_id` (H, W) numbers the catcher surfaces (-1 elsewhere);
    `heights` (H, W, world z in m) picks their horizontal faces, where shadows are caught."""
    flat = None
    if heights is not None:
        flat = np.zeros(heights.shape, bool)
        for z in FLAT_HEIGHTS_M:
            flat |= np.abs(heights - z) < 0.015
    factor = shadow_factor(rgb, catcher_id, flat) if shadows else np.ones(owner.shape, np.float32)
    show = (catcher_id >= 0) | (owner == BACKGROUND)
    alpha = cv2.GaussianBlur(show.astype(np.float32), (3, 3), 0.6)  # soft silhouettes, as a lens gives
    photo = photo_view.astype(np.float32) * factor[..., None]
    out = rgb.astype(np.float32) * (1 - alpha[..., None]) + photo * alpha[..., None]
    return np.clip(out + 0.5, 0, 255).astype(np.uint8)


def composite_sky(rgb: np.ndarray, photo_view: np.ndarray, owner: np.ndarray) -> np.ndarray:
    """The photo where nothing was rendered (the sky), with a soft edge."""
    alpha = cv2.GaussianBlur((owner == BACKGROUND).astype(np.float32), (3, 3), 0.6)[..., None]
    return (rgb * (1 - alpha) + photo_view * alpha + 0.5).astype(np.uint8)
