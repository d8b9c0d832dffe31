"""``Accessory``: a rigid or skinned extra mesh worn by a body (hair, headwear, glasses, bags, loose garments)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

RGB = tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class Accessory:
    """Geometry in the BodyMesh rest frame. skin: the REGIONS whose motion it follows (bodies skins it with the
    weights of the nearest body vertices of those regions); occludes: part of the person for segmentation and
    visibility. texture (S, S, 3) uint8 with per-vertex uv (v up) overrides rgb when given."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    rgb: RGB
    texture: np.ndarray | None
    uv: np.ndarray | None
    skin: tuple[str, ...]
    occludes: bool = True
