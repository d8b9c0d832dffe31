"""The shapes of a lofted body: segment radii and widths from its dimensions (``Sizes``), the torso and head
profiles, and the head, hand and shoe meshes (``simgen.humanoid.bodies.lofted.loft``)."""

from __future__ import annotations

import functools

import numpy as np

from simgen.humanoid.bodies.lofted import loft
from simgen.humanoid.bodies.lofted.params import Dimensions


def side_sign(side: str) -> float:
    """+1 for the body's left (+y), -1 for its right."""
    return 1.0 if side == "left" else -1.0


class Sizes:
    """Radii and widths (metres) of a body; adult references scaled by height and girth."""

    def __init__(self, d: Dimensions) -> None:
        s = d.height / 1.75
        g = d.girth
        self.thigh_top = 0.074 * s * g**1.2
        self.knee = 0.048 * s * g**0.8
        self.ankle = 0.031 * s * g**0.4
        self.ua_top = 0.045 * s * g**1.15
        self.elbow = 0.034 * s * g**0.8
        self.wrist = 0.025 * s * g**0.4
        self.neck = 0.052 * s * g**0.7
        self.hips = max(1.85 * d.hip_half * g**1.1, d.hip_half + 0.75 * self.thigh_top)
        self.pelvis_depth = 0.105 * s * g**1.3
        self.waist = min(0.135 * s * g**1.5, self.hips * 1.05)
        self.waist_depth = 0.095 * s * g**2.2
        self.chest = min(0.15 * s * g**1.1, d.shoulder_half - 0.45 * self.ua_top)
        self.chest = max(self.chest, 0.6 * d.shoulder_half)
        self.chest_depth = 0.105 * s * g**1.5
        self.shoulder_top = d.shoulder_half + 0.35 * self.ua_top
        self.foot_half_w = 0.19 * d.foot * g**0.3
        self.hand_w = 0.046 * s * g**0.3
        self.hand_t = 0.017 * s * g**0.4


def torso_profile(sz: Sizes) -> np.ndarray:
    """Key sections (zn, half width (y), half depth (x), x centre) with zn = 0 at the hip joints and 1 at the
    neck base; the pelvis, lumbar and chest pieces are overlapping slices of it."""
    h, dp, w, dw, c, dc, st = (
        sz.hips,
        sz.pelvis_depth,
        sz.waist,
        sz.waist_depth,
        sz.chest,
        sz.chest_depth,
        sz.shoulder_top,
    )
    return np.array(
        [
            (-0.15, 0.45 * h, 0.45 * dp, -0.005),
            (-0.10, 0.85 * h, 0.8 * dp, -0.01),
            (0.00, 1.00 * h, 1.0 * dp, -0.012),
            (0.14, 0.97 * h, 0.97 * dp, -0.008),
            (0.32, w, dw, 0.0),
            (0.48, 1.01 * w, 1.03 * dw, 0.004),
            (0.66, c, dc, 0.006),
            (0.84, 1.02 * c, 0.97 * dc, 0.0),
            (0.95, 0.93 * st, 0.78 * dc, -0.005),
            (1.03, 0.80 * st, 0.58 * dc, -0.01),
            (1.08, 0.45 * st, 0.36 * dc, -0.01),
        ]
    )


def torso_piece(profile: np.ndarray, t_len: float, zn0: float, zn1: float, origin_z: float, n: int) -> loft.Mesh:
    """The slice zn0..zn1 of the torso profile (``n`` rings) as a mesh whose origin sits at ``origin_z``."""
    zn = np.linspace(zn0, zn1, n)
    rings = np.stack(
        [
            zn * t_len - origin_z,
            np.interp(zn, profile[:, 0], profile[:, 2]),  # a = x half-depth
            np.interp(zn, profile[:, 0], profile[:, 1]),  # b = y half-width
            np.interp(zn, profile[:, 0], profile[:, 3]) * t_len / 0.5,  # x centres are given for a 0.5 m torso
            np.zeros_like(zn),
        ],
        axis=-1,
    )
    # round the two end sections so the cut edges hide inside the neighbour piece
    rings[0, 1:3] *= 0.8
    rings[-1, 1:3] *= 0.8
    return loft.loft(rings, axis="z", n_around=18, exponent=2.3)


_HEAD_KEYS = np.array(
    [  # (z, half depth x, half width y, x centre) as shares of the head height (chin to top)
        (0.00, 0.09, 0.10, 0.15),
        (0.05, 0.19, 0.19, 0.12),
        (0.15, 0.31, 0.26, 0.06),
        (0.30, 0.40, 0.295, 0.03),
        (0.50, 0.45, 0.32, 0.0),
        (0.70, 0.44, 0.31, -0.02),
        (0.86, 0.36, 0.26, -0.03),
        (0.95, 0.22, 0.16, -0.03),
        (0.99, 0.08, 0.06, -0.03),
    ]
)


@functools.lru_cache(maxsize=1)
def _head_interpolator():
    from scipy.interpolate import PchipInterpolator

    return PchipInterpolator(_HEAD_KEYS[:, 0], _HEAD_KEYS[:, 1:], axis=0)  # smooth, without overshoot


def head_shape(z: np.ndarray) -> np.ndarray:
    """(half depth, half width, x centre) of the head at heights z (shares of the head height)."""
    return _head_interpolator()(z)


def face_x(z: float, y: float) -> float:
    """x of the front of the head surface at height z and side offset y (shares of the head height)."""
    b, a, cx = head_shape(np.array([z]))[0]
    return float(cx + b * np.sqrt(max(0.0, 1.0 - (y / a) ** 2)))


def head_mesh(hh: float) -> loft.Mesh:
    """The head, chin at the origin, ``hh`` metres high."""
    z = np.linspace(0.0, 0.99, 18)
    shape = head_shape(z)
    rings = np.stack([z * hh, shape[:, 0] * hh, shape[:, 1] * hh, shape[:, 2] * hh, np.zeros(len(z))], axis=-1)
    return loft.loft(rings, axis="z", n_around=28)


def hand_mesh(length: float, w: float, t: float) -> loft.Mesh:
    """A flat hand hanging from the wrist (-z): ``length`` long, ``w`` half wide, ``t`` half thick."""
    # the palm faces the thigh (y), so the hand is wide along x
    key = [(0.0, 0.6, 1.0), (0.3, 1.0, 1.0), (0.55, 0.98, 0.85), (0.8, 0.85, 0.7), (0.95, 0.55, 0.5), (1.0, 0.2, 0.25)]
    rings = np.array([(-0.08 * length + k * 1.06 * length, w * a, t * b, 0.0, 0.0) for k, a, b in key])
    return loft.loft(rings, axis="-z", n_around=12)


def shoe_meshes(d: Dimensions, sz: Sizes) -> tuple[loft.Mesh, loft.Mesh, float]:
    """Shoe pieces in the foot frame (ankle at the origin) and the toes frame; returns the ball x too."""
    fl, az, w = d.foot, d.ankle_z, sz.foot_half_w
    heel, ball, tip = -0.22 * fl, 0.56 * fl, 0.78 * fl
    z0 = -az - 0.004  # the sole sits 4 mm into the floor plane so no gap shows between shoe and ground
    # (x, half width, z bottom, z top)
    rear = [
        (heel, 0.55 * w, z0 + 0.01 * fl, z0 + 0.42 * fl),
        (heel + 0.06 * fl, 0.85 * w, z0, z0 + 0.5 * fl),
        (0.05 * fl, 0.92 * w, z0, z0 + 0.52 * fl),
        (0.3 * fl, w, z0, z0 + 0.36 * fl),
        (ball + 0.04 * fl, w, z0, z0 + 0.24 * fl),
    ]
    front = [
        (-0.04 * fl, w, z0, z0 + 0.24 * fl),
        (0.1 * fl, 0.92 * w, z0, z0 + 0.2 * fl),
        (0.18 * fl, 0.7 * w, z0 + 0.01 * fl, z0 + 0.15 * fl),
        (tip - ball, 0.3 * w, z0 + 0.03 * fl, z0 + 0.1 * fl),
    ]

    def build(rows: list[tuple[float, float, float, float]]) -> loft.Mesh:
        r = np.array([(x, hw, 0.5 * (zt - zb), 0.0, 0.5 * (zt + zb)) for x, hw, zb, zt in rows])
        return loft.loft(r, axis="x", n_around=14, exponent=3.0)

    foot, toes = build(rear), build(front)  # front rows are already relative to the ball (toes origin)
    return foot, toes, ball

