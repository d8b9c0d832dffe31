"""The one place where Anny bodies meet their appearance: a ``simgen.humanoid.looks`` Look (the default), or a
lofted body's ``Appearance`` painted as flat colours per body region (a cheap, plain fallback).

``anny_look(seed, body)``, ``paint(appearance, mesh)`` and ``accessories(appearance, mesh)`` are what the Anny
provider and its registry entry (``simgen.humanoid.bodies``) call.
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid import looks
from simgen.humanoid.bodies.anny.body import AnnyBody, age_years
from simgen.humanoid.bodies.lofted.appearance import Appearance
from simgen.humanoid.looks.body_mesh import REGIONS, BodyMesh
from simgen.readonly import read_only_cache


def anny_look(seed: int, body: AnnyBody | None = None) -> looks.Look:
    """The Look of an appearance seed; with a body it fits the body's age and sex (a child gets a child's
    clothes), otherwise those are drawn from the seed too."""
    if body is None:
        return looks.sample_look(seed)
    return looks.sample_look(seed, age_years=age_years(body.age), femininity=float(body.gender))


def _is_look(appearance: object | None) -> bool:
    """A looks Look (painted and dressed), as opposed to the fallback: a lofted Appearance or none."""
    return appearance is not None and not isinstance(appearance, Appearance)


def paint(appearance: object | None, mesh: BodyMesh, size: int = 1024) -> np.ndarray:
    """(size, size, 3) uint8 texture in UV space (row 0 = v = 1) for the body surface ``mesh`` (a BodyMesh)."""
    if _is_look(appearance):
        return looks.paint_texture(appearance, mesh, size)
    return flat_texture(appearance if appearance is not None else Appearance(), mesh, min(size, 512))


def accessories(appearance: object | None, mesh: BodyMesh) -> list:
    """Hair, hats, bags of a look (empty for the fallback appearance, which paints hair on the scalp)."""
    if _is_look(appearance):
        return list(looks.accessories(appearance, mesh))
    return []


#: Fallback paint classes beyond REGIONS: scalp hair and the iris.
_HAIR, _IRIS = "hair", "iris"


def region_colours(app: Appearance) -> dict[str, tuple[float, float, float]]:
    """Fallback colour of every body region (and hair, iris) for a lofted-style Appearance."""
    skin, shirt, trousers = app.skin_rgb, app.shirt.rgb, app.trousers.rgb
    arm = shirt if app.sleeves == "long" else skin
    leg = trousers if app.legwear == "long" else skin
    out = {
        "head": skin,
        _HAIR: app.hair_rgb if app.hair_style != "bald" else skin,
        "face": skin,
        "neck": skin,
        "eyes": (0.93, 0.92, 0.9),
        _IRIS: app.eye_rgb if sum(app.eye_rgb) > 0.3 else (0.25, 0.17, 0.1),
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


def _classes() -> tuple[str, ...]:
    return (*REGIONS, _HAIR, _IRIS)


@read_only_cache(maxsize=8)
def paint_classes(mesh: BodyMesh, size: int = 512) -> np.ndarray:
    """(size, size) uint8 paint class per texel (index into REGIONS + hair, iris; 255 where unused), row 0 =
    v = 1: each triangle takes the class of its region, the scalp above the ears is hair, the front of the eyes
    iris. Computed once per body surface."""
    import cv2

    classes = _classes()
    ri = {name: i for i, name in enumerate(classes)}
    v, f, lm = mesh.vertices, mesh.faces, mesh.landmarks
    cls = mesh.region[f[:, 0]].astype(np.int64)
    centre = v[f].mean(axis=1)
    hs = max(float(lm["head_top"][2] - lm["chin"][2]) / 0.23, 0.3)  # head size (1 for an adult)
    ear = 0.5 * (lm["left_ear"] + lm["right_ear"])
    head = cls == ri["head"]
    hair = (centre[:, 2] > ear[2] + 0.025 * hs) | (
        (centre[:, 0] < ear[0] - 0.02 * hs) & (centre[:, 2] > ear[2] - 0.05 * hs)
    )
    cls[head & hair] = ri[_HAIR]
    # Anny's eyes: a cornea shell over the eyeball whose UVs shrink to a spot, so a texture cannot draw a pupil on
    # it; the front (the cornea, within 40 degrees of the gaze) takes the iris colour, the rest is white
    eye_vertex = mesh.region == ri["eyes"]
    for side, sign in (("left", 1.0), ("right", -1.0)):
        ball = eye_vertex & (sign * v[:, 1] > 0)
        if not ball.any():
            continue
        c = v[ball].mean(axis=0)
        gaze = lm[f"{side}_eye"] - c
        d = centre - c
        cos = (d @ gaze) / np.maximum(np.linalg.norm(d, axis=1) * np.linalg.norm(gaze), 1e-12)
        cls[(cls == ri["eyes"]) & (sign * centre[:, 1] > 0) & (cos > np.cos(np.radians(40.0)))] = ri[_IRIS]
    img = np.full((size, size), 255, np.uint8)
    px = np.stack([mesh.uv[:, 0] * size, (1.0 - mesh.uv[:, 1]) * size], axis=-1)
    tri = np.round(px[mesh.face_uv] * 4).astype(np.int32)  # 2 sub-pixel bits
    for c in range(len(classes)):
        sel = list(tri[cls == c])
        if sel:
            cv2.fillPoly(img, sel, c, lineType=cv2.LINE_8, shift=2)
    for _ in range(2):  # grow the islands by two texels, so texture filtering at their edges finds no gaps
        for axis, step in ((0, 1), (0, -1), (1, 1), (1, -1)):
            shifted = np.roll(img, step, axis=axis)
            gap = (img == 255) & (shifted != 255)
            img[gap] = shifted[gap]
    return img


def flat_texture(app: Appearance, mesh: BodyMesh, size: int = 512) -> np.ndarray:
    """The fallback texture: every paint class of ``mesh`` (``paint_classes``) in its flat colour."""
    colours = region_colours(app)
    lut = np.zeros((256, 3), np.uint8)
    lut[:] = np.round(255 * np.asarray(app.skin_rgb))
    for i, name in enumerate(_classes()):
        lut[i] = np.round(255 * np.asarray(colours.get(name, app.skin_rgb)))
    return lut[paint_classes(mesh, size)]
