"""``paint_texture``: one body's UV texture for a Look (numpy / OpenCV only, deterministic).

Layers, bottom to top: skin (tone variation, redness, freckles), cavities and eyes, face detail (lash lines,
brows, lips, beard), scalp hair, socks, bottoms, the inner top, the outer layer, shoes; then the rest-pose
concavity shading. The texels are painted on a work raster of half the texture size (the body's texel density
at 512 is already finer than a 300 px tall person's pixels) and resized to the requested size, except the
eyes, which are painted at full size so the iris keeps its shape.
"""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.body_mesh import REGION_INDEX, BodyMesh
from simgen.humanoid.looks.complexion import paint_eyes, paint_face, paint_scalp, paint_skin
from simgen.humanoid.looks.fabric import Noise
from simgen.humanoid.looks.fields import body_fields, eye_fields
from simgen.humanoid.looks.garments import Ctx, paint_bottom, paint_shoes, paint_socks, paint_top
from simgen.humanoid.looks.look import Look


def paint_colours(look: Look, mesh: BodyMesh, work: int) -> tuple[np.ndarray, object]:
    """(N, 3) float32 sRGB of the covered texels of the work raster, and the fields used."""
    F = body_fields(mesh, work)
    noise = Noise(work, F.rows, F.cols, look.skin.tone_seed)
    col = np.empty((len(F.pos), 3), np.float32)
    paint_skin(col, F, look, noise)
    paint_eyes(col, F, look, noise)
    paint_face(col, F, look, noise)
    paint_scalp(col, F, look, noise)
    c = Ctx(F, noise)
    if look.bottom.kind != "none" and not look.top.tucked and look.top.kind != "tank":
        c.lowest_hem = c.zh + (look.bottom.rise - 0.035) * c.s  # no bare belly between top and bottoms
    paint_socks(col, c, look.socks)
    if look.top.tucked:
        paint_top(col, c, look.top, look)
        paint_bottom(col, c, look.bottom)
    else:
        paint_bottom(col, c, look.bottom)
        paint_top(col, c, look.top, look)
    if look.outer is not None:
        paint_top(col, c, look.outer, look)
    paint_shoes(col, c, look.shoes, look)
    col *= F.ao[:, None]
    return col, F


def _to_image(col: np.ndarray, F) -> np.ndarray:
    c8 = (np.clip(col, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return F.geo.raster.pad(c8)


def paint_texture(look: Look, mesh: BodyMesh, size: int = 1024) -> np.ndarray:
    """(size, size, 3) uint8 RGB texture in UV space, row 0 = v = 1, for mesh dressed as look."""
    if size < 64 or size & (size - 1):
        raise ValueError(f"paint_texture: size must be a power of two >= 64, got {size}")
    work = size // 2 if size >= 512 else size
    col, F = paint_colours(look, mesh, work)
    img = _to_image(col, F)
    if work != size:
        img = cv2.resize(img, (size, size), interpolation=cv2.INTER_LINEAR)
        _paint_eyes_full(img, look, mesh, size)
    return img


def _paint_eyes_full(img: np.ndarray, look: Look, mesh: BodyMesh, size: int) -> None:
    """Repaint the eyeball texels at the full texture size (they are few)."""
    E = eye_fields(mesh, size)
    if E is None:
        return
    noise = Noise(size, E.rows, E.cols, look.skin.tone_seed)
    col = np.zeros((len(E.pos), 3), np.float32)
    paint_eyes(col, E, look, noise)
    sel = E.region == REGION_INDEX["eyes"]
    flat = img.reshape(-1, 3)
    flat[E.geo.raster.texel[sel]] = (np.clip(col[sel], 0, 1) * 255 + 0.5).astype(np.uint8)
