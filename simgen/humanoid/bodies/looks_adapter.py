"""The one place where Anny bodies meet their appearance: the ``simgen.humanoid.looks`` package when it is there,
a plain fallback when it is not (flat colours per body region from the lofted body's ``Appearance``).

``sample_look(seed)``, ``paint(appearance, mesh)`` and ``accessories(appearance, mesh)`` are what the Anny
provider and the scenario planners call; the looks package plugs in behind them.
"""

from __future__ import annotations

import functools
from types import ModuleType

import numpy as np

from simgen.humanoid.appearance import Appearance, sample_appearance


@functools.lru_cache(maxsize=1)
def looks() -> ModuleType | None:
    """The looks package if it is installed and complete (sample_look, paint_texture, accessories), else None."""
    try:
        import simgen.humanoid.looks as mod
    except ImportError:
        return None
    if all(hasattr(mod, name) for name in ("sample_look", "paint_texture", "accessories")):
        return mod
    return None


@functools.lru_cache(maxsize=1)
def mesh_module() -> ModuleType:
    """The module that defines BodyMesh and REGIONS: looks' own, else the bodies package's mirror of it."""
    try:
        import simgen.humanoid.looks.mesh as mod
    except ImportError:
        import simgen.humanoid.bodies.body_mesh as mod
    return mod


def sample_look(seed: int) -> object:
    """The appearance of an Anny body for an appearance seed: a looks ``Look``, or an ``Appearance`` without it."""
    mod = looks()
    return mod.sample_look(seed) if mod is not None else sample_appearance(seed)


def appearance_to_dict(appearance: object) -> dict:
    mod = looks()
    if mod is not None and hasattr(mod, "look_to_dict") and not isinstance(appearance, Appearance):
        return mod.look_to_dict(appearance)
    return appearance.to_dict()  # type: ignore[attr-defined]


def paint(appearance: object | None, mesh: object, size: int = 1024) -> np.ndarray:
    """(size, size, 3) uint8 texture in UV space (row 0 = v = 1) for the body surface ``mesh`` (a BodyMesh)."""
    mod = looks()
    if mod is not None and appearance is not None and not isinstance(appearance, Appearance):
        return mod.paint_texture(appearance, mesh, size)
    return flat_texture(appearance if isinstance(appearance, Appearance) else Appearance(), mesh, min(size, 512))


def accessories(appearance: object | None, mesh: object) -> list:
    """Hair, hats, bags of a look (empty for the fallback appearance, which paints hair on the scalp)."""
    mod = looks()
    if mod is not None and appearance is not None and not isinstance(appearance, Appearance):
        return list(mod.accessories(appearance, mesh))
    return []


def region_colours(app: Appearance) -> dict[str, tuple[float, float, float]]:
    """Fallback colour of every body region for a lofted-style Appearance."""
    skin, shirt, trousers = app.skin_rgb, app.shirt.rgb, app.trousers.rgb
    hair = app.hair_rgb if app.hair_style != "bald" else skin
    arm = shirt if app.sleeves == "long" else skin
    leg = trousers if app.legwear == "long" else skin
    out = {
        "head": hair,
        "face": skin,
        "neck": skin,
        "eyes": app.eye_rgb,
        "eye_sockets": tuple(0.25 * c for c in skin),
        "mouth_inside": (0.35, 0.08, 0.08),
        "pelvis": trousers,
    }
    for r in ("chest", "belly", "upper_back", "lower_back"):
        out[r] = shirt
    for side in ("left", "right"):
        out[f"{side}_upper_arm"] = shirt
        out[f"{side}_forearm"] = arm
        out[f"{side}_hand"] = skin
        out[f"{side}_thigh"] = trousers
        out[f"{side}_shin"] = leg
        out[f"{side}_foot"] = app.shoes_rgb
    return out  # type: ignore[return-value]


def flat_texture(app: Appearance, mesh: object, size: int = 512) -> np.ndarray:
    """Paint each triangle of ``mesh`` (a BodyMesh) in UV space with the flat colour of its region."""
    import cv2

    regions = mesh_module().REGIONS
    colours = region_colours(app)
    img = np.zeros((size, size, 3), np.uint8)
    f, fuv = mesh.faces, mesh.face_uv  # type: ignore[attr-defined]
    face_region = mesh.region[f[:, 0]]  # type: ignore[attr-defined]
    px = np.stack([mesh.uv[:, 0] * size, (1.0 - mesh.uv[:, 1]) * size], axis=-1)  # type: ignore[attr-defined]
    tri = np.round(px[fuv] * 4).astype(np.int32)  # 2 bits of sub-pixel precision
    for r, name in enumerate(regions):
        sel = tri[face_region == r]
        if len(sel) == 0:
            continue
        rgb = tuple(int(round(255 * c)) for c in colours.get(name, app.skin_rgb))
        cv2.fillPoly(img, list(sel), rgb, lineType=cv2.LINE_8, shift=2)
        cv2.polylines(img, list(sel), True, rgb, thickness=2, lineType=cv2.LINE_8, shift=2)  # no seams between
    return img
