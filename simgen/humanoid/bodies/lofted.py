"""The lofted body: a skeleton from segment dimensions (``BodyParams``) and one rigid visual mesh per segment.

Visual geoms (group 1) are smooth lofted meshes per part plus primitive nose, eyes, ears and hair, massless and
collision-free. The collision geoms (capsules, boxes for the soles, an ellipsoid head) carry the anthropometric
segment masses (de Leva) and collide with the floor only. The PedRec sites lie strictly inside the body surface,
so each projects inside the person's silhouette from any view. This is the cheap baseline body of the
sim-to-real ladder (``humanoid.body_model: lofted``).
"""

from __future__ import annotations

import functools

import numpy as np

from simgen.humanoid import meshes
from simgen.humanoid.appearance import Appearance, add_materials, garment_texcoords, part_regions
from simgen.humanoid.body import BodyParams, Dimensions, dimensions
from simgen.humanoid.skeleton import MASS_SHARES, VISUAL_GROUP, Collider, Skeleton, body_part


def _side_sign(side: str) -> float:
    return 1.0 if side == "left" else -1.0


class _Sizes:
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


def _torso_profile(sz: _Sizes) -> np.ndarray:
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


def _torso_piece(profile: np.ndarray, t_len: float, zn0: float, zn1: float, origin_z: float, n: int) -> meshes.Mesh:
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
    return meshes.loft(rings, axis="z", n_around=18, exponent=2.3)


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


def _head_shape(z: np.ndarray) -> np.ndarray:
    """(half depth, half width, x centre) of the head at heights z (shares of the head height)."""
    return _head_interpolator()(z)


def _face_x(z: float, y: float) -> float:
    """x of the front of the head surface at height z and side offset y (shares of the head height)."""
    b, a, cx = _head_shape(np.array([z]))[0]
    return float(cx + b * np.sqrt(max(0.0, 1.0 - (y / a) ** 2)))


def _head_mesh(hh: float) -> meshes.Mesh:
    z = np.linspace(0.0, 0.99, 18)
    shape = _head_shape(z)
    rings = np.stack([z * hh, shape[:, 0] * hh, shape[:, 1] * hh, shape[:, 2] * hh, np.zeros(len(z))], axis=-1)
    return meshes.loft(rings, axis="z", n_around=28)


def _hand_mesh(length: float, w: float, t: float) -> meshes.Mesh:
    # the palm faces the thigh (y), so the hand is wide along x
    key = [(0.0, 0.6, 1.0), (0.3, 1.0, 1.0), (0.55, 0.98, 0.85), (0.8, 0.85, 0.7), (0.95, 0.55, 0.5), (1.0, 0.2, 0.25)]
    rings = np.array([(-0.08 * length + k * 1.06 * length, w * a, t * b, 0.0, 0.0) for k, a, b in key])
    return meshes.loft(rings, axis="-z", n_around=12)


def _shoe_meshes(d: Dimensions, sz: _Sizes) -> tuple[meshes.Mesh, meshes.Mesh, float]:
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

    def build(rows: list[tuple[float, float, float, float]]) -> meshes.Mesh:
        r = np.array([(x, hw, 0.5 * (zt - zb), 0.0, 0.5 * (zt + zb)) for x, hw, zb, zt in rows])
        return meshes.loft(r, axis="x", n_around=14, exponent=3.0)

    foot, toes = build(rear), build(front)  # front rows are already relative to the ball (toes origin)
    return foot, toes, ball


def _rest_z(body: object) -> float:
    """World height of a body's origin in the rest pose (all frames are aligned, so the z offsets add up)."""
    z = 0.0
    while body is not None and body.name != "world":  # type: ignore[attr-defined]
        z += float(body.pos[2])  # type: ignore[attr-defined]
        body = body.parent  # type: ignore[attr-defined]
    return z


def lofted_skeleton(params: BodyParams) -> Skeleton:
    """The skeleton of a lofted body: joint centres, sites and collision geoms from its segment dimensions."""
    d = dimensions(params)
    sz = _Sizes(d)
    offsets: dict[str, tuple[float, float, float]] = {
        "pelvis": (0.0, 0.0, d.hip_z),
        "lumbar": (0.0, 0.0, d.lumbar_dz),
        "chest": (0.0, 0.0, d.chest_dz),
        "neck": (0.0, 0.0, d.shoulder_dz),
        "head": (0.0, 0.0, d.neck),
    }
    sites: dict[str, tuple[str, tuple[float, float, float]]] = {
        "hip_center": ("pelvis", (0.0, 0.0, 0.0)),
        "spine_center": ("lumbar", (0.0, 0.0, 0.5 * d.torso - d.lumbar_dz)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
    }
    cols: list[Collider] = []

    def col(name: str, body: str, kind: str, size, **kw) -> None:
        cols.append(Collider(name, body, kind, MASS_SHARES[body_part(body)] * d.mass, tuple(size), **kw))

    def trunk_capsule(body: str, half_width: float, radius: float, z: float) -> None:
        """A left-right capsule filling a trunk section (kept at least a little long for very round bodies)."""
        half = max(0.2 * radius, half_width - radius)
        col(body, body, "capsule", (radius, 0.0, 0.0), fromto=(0.0, -half, z, 0.0, half, z))

    trunk_capsule("pelvis", sz.hips, 0.9 * sz.pelvis_depth, 0.0)
    trunk_capsule("lumbar", sz.waist, 0.9 * sz.waist_depth, 0.5 * d.chest_dz)
    trunk_capsule("chest", sz.chest, 0.9 * sz.chest_depth, 0.55 * d.shoulder_dz)
    col("neck", "neck", "capsule", (0.8 * sz.neck, 0.0, 0.0), fromto=(0.0, 0.0, 0.0, 0.0, 0.0, d.neck))
    hh = d.head
    col("head", "head", "ellipsoid", (0.42 * hh, 0.31 * hh, 0.48 * hh), pos=(0.0, 0.0, 0.52 * hh))
    nose_x = _face_x(0.40, 0.0)
    eye_x = _face_x(0.55, 0.13) - 0.02  # the eye balls bulge 3% of the head height out of the face
    sites["nose"] = ("head", ((nose_x + 0.04) * hh, 0.0, 0.40 * hh))
    for side in ("left", "right"):
        sg = _side_sign(side)
        sites[f"{side}_eye"] = ("head", ((eye_x + 0.01) * hh, sg * 0.13 * hh, 0.55 * hh))
        sites[f"{side}_ear"] = ("head", (-0.01 * hh, sg * 0.32 * hh, 0.5 * hh))
    sites["head_lower"] = ("head", (0.0, 0.0, 0.0))
    sites["head_upper"] = ("head", (-0.02 * hh, 0.0, 0.96 * hh))
    for side in ("left", "right"):
        sg = _side_sign(side)
        ua, fa, hand = f"{side}_upper_arm", f"{side}_forearm", f"{side}_hand"
        offsets[ua] = (0.0, sg * d.shoulder_half, d.shoulder_dz - 0.012 * d.height)
        offsets[fa] = (0.0, 0.0, -d.upper_arm)
        offsets[hand] = (0.0, 0.0, -d.forearm)
        col(ua, ua, "capsule", (0.45 * (sz.ua_top + sz.elbow), 0, 0), fromto=(0, 0, 0, 0, 0, -d.upper_arm))
        col(fa, fa, "capsule", (0.45 * (sz.elbow + sz.wrist), 0, 0), fromto=(0, 0, 0, 0, 0, -d.forearm))
        col(hand, hand, "capsule", (0.8 * sz.hand_t, 0, 0), fromto=(0, 0, -0.15 * d.hand, 0, 0, -0.8 * d.hand))
        sites[f"{side}_shoulder"] = (ua, (0.0, 0.0, 0.0))
        sites[f"{side}_elbow"] = (fa, (0.0, 0.0, 0.0))
        sites[f"{side}_wrist"] = (hand, (0.0, 0.0, 0.0))
        sites[f"{side}_hand_end"] = (hand, (0.0, 0.0, -0.92 * d.hand))

        th, sh, foot, toes = (f"{side}_{b}" for b in ("thigh", "shin", "foot", "toes"))
        fl, az, w = d.foot, d.ankle_z, sz.foot_half_w
        ball = 0.56 * fl
        offsets[th] = (0.0, sg * d.hip_half, 0.0)
        offsets[sh] = (0.0, 0.0, -d.thigh)
        offsets[foot] = (0.0, 0.0, -d.shin)
        offsets[toes] = (ball, 0.0, 0.0)
        col(th, th, "capsule", (0.45 * (sz.thigh_top + sz.knee), 0, 0), fromto=(0, 0, -0.1 * d.thigh, 0, 0, -d.thigh))
        col(sh, sh, "capsule", (0.45 * (sz.knee + sz.ankle), 0, 0), fromto=(0, 0, 0, 0, 0, -d.shin))
        heel = -0.2 * fl
        box_h = 0.5 * min(0.25 * fl, az)
        col(foot, foot, "box", (0.5 * (ball - heel), 0.85 * w, box_h), pos=(0.5 * (heel + ball), 0.0, -az + box_h))
        tl = 0.22 * fl
        tb = 0.5 * 0.1 * fl
        col(toes, toes, "box", (0.45 * tl, 0.7 * w, tb), pos=(0.45 * tl, 0.0, -az + tb))
        sites[f"{side}_hip"] = (th, (0.0, 0.0, 0.0))
        sites[f"{side}_knee"] = (sh, (0.0, 0.0, 0.0))
        sites[f"{side}_ankle"] = (foot, (0.0, 0.0, 0.0))
        sites[f"{side}_foot_end"] = (toes, (0.75 * tl, 0.0, -az + 0.06 * fl))
    return Skeleton(offsets, sites, tuple(cols), dict(params.joint_limits), d.mass, d.height)


class _Visuals:
    """Adds the lofted visual meshes, face primitives and hair of one body to the bodies of its skeleton."""

    def __init__(self, spec: object, bodies: dict[str, object], params: BodyParams, appearance: Appearance) -> None:
        import mujoco

        self.mj = mujoco
        self.spec = spec
        self.bodies = bodies
        self.app = appearance
        self.d = dimensions(params)
        self.sz = _Sizes(self.d)
        self.materials = add_materials(spec, appearance)
        self.regions = part_regions(appearance)

    def mesh_geom(self, body: str, name: str, mesh: meshes.Mesh, region: str | None = None) -> None:
        b = self.bodies[body]
        region = region or self.regions[body_part(body)]
        tex = mesh.texcoords
        garment = {"shirt": self.app.shirt, "trousers": self.app.trousers}.get(region)
        if garment is not None and garment.pattern != "plain":
            tex = garment_texcoords(garment, mesh.vertices, mesh.texcoords[:, 0], _rest_z(b))
        m = self.spec.add_mesh(name=f"mesh_{name}")  # type: ignore[attr-defined]
        m.uservert = mesh.vertices.ravel().tolist()
        m.userface = mesh.faces.ravel().tolist()
        m.usertexcoord = tex.ravel().tolist()
        self.visual(body, name, self.mj.mjtGeom.mjGEOM_MESH, region, meshname=f"mesh_{name}")

    def visual(self, body: str, name: str, gtype: object, region: str, **kw: object) -> None:
        self.bodies[body].add_geom(  # type: ignore[attr-defined]
            name=f"vis_{name}",
            type=gtype,
            material=self.materials[region],
            group=VISUAL_GROUP,
            contype=0,
            conaffinity=0,
            density=0.0,
            **kw,
        )

    def build(self) -> None:
        d, sz = self.d, self.sz
        t_len = d.torso
        profile = _torso_profile(sz)
        self.mesh_geom("pelvis", "pelvis", _torso_piece(profile, t_len, -0.15, 0.26, 0.0, 7))
        self.mesh_geom("lumbar", "lumbar", _torso_piece(profile, t_len, 0.12, 0.68, d.lumbar_dz, 7))
        chest_origin = d.lumbar_dz + d.chest_dz
        self.mesh_geom("chest", "chest", _torso_piece(profile, t_len, 0.56, 1.08, chest_origin, 9))
        self.neck_and_head()
        for side in ("left", "right"):
            self.arm(side)
            self.leg(side)

    def neck_and_head(self) -> None:
        mj, d, sz = self.mj, self.d, self.sz
        hh = d.head
        r = sz.neck
        rings = np.array(
            [
                (-0.05 * d.torso, 0.8 * r, 0.8 * r, 0.0, 0.0),
                (-0.03 * d.torso, r, r, 0.0, 0.0),
                (0.5 * d.neck, 0.95 * r, 0.95 * r, 0.0, 0.0),
                (d.neck + 0.2 * hh, 0.95 * r, 0.95 * r, 0.0, 0.0),
                (d.neck + 0.3 * hh, 0.7 * r, 0.7 * r, 0.0, 0.0),
            ]
        )
        self.mesh_geom("neck", "neck", meshes.loft(rings, axis="z", n_around=14))
        self.mesh_geom("head", "head", _head_mesh(hh))
        e = mj.mjtGeom.mjGEOM_ELLIPSOID
        nose_x = _face_x(0.40, 0.0)
        self.visual(
            "head",
            "nose",
            e,
            "skin",
            pos=[(nose_x - 0.01) * hh, 0.0, 0.40 * hh],
            size=[0.08 * hh, 0.045 * hh, 0.09 * hh],
        )
        eye_x = _face_x(0.55, 0.13) - 0.02
        for side in ("left", "right"):
            sg = _side_sign(side)
            self.visual(
                "head",
                f"{side}_eye",
                mj.mjtGeom.mjGEOM_SPHERE,
                "eyes",
                pos=[eye_x * hh, sg * 0.13 * hh, 0.55 * hh],
                size=[0.05 * hh, 0, 0],
            )
            self.visual(
                "head",
                f"{side}_ear",
                e,
                "skin",
                pos=[-0.01 * hh, sg * 0.315 * hh, 0.5 * hh],
                size=[0.075 * hh, 0.04 * hh, 0.115 * hh],
            )
        self.hair(hh)

    def hair(self, hh: float) -> None:
        style = self.app.hair_style
        if style == "bald":
            return
        e = self.mj.mjtGeom.mjGEOM_ELLIPSOID
        self.visual("head", "hair", e, "hair", pos=[-0.04 * hh, 0.0, 0.63 * hh], size=[0.45 * hh, 0.33 * hh, 0.41 * hh])
        if style == "long":
            self.visual(
                "head", "hair_long", e, "hair", pos=[-0.22 * hh, 0.0, 0.38 * hh], size=[0.24 * hh, 0.31 * hh, 0.45 * hh]
            )
        elif style == "bun":
            self.visual(
                "head",
                "hair_bun",
                self.mj.mjtGeom.mjGEOM_SPHERE,
                "hair",
                pos=[-0.44 * hh, 0.0, 0.72 * hh],
                size=[0.14 * hh, 0, 0],
            )

    def arm(self, side: str) -> None:
        mj, d, sz = self.mj, self.d, self.sz
        sg = _side_sign(side)
        ua, fa, hand = f"{side}_upper_arm", f"{side}_forearm", f"{side}_hand"
        self.mesh_geom(ua, ua, meshes.limb(d.upper_arm, sz.ua_top, sz.elbow, belly=0.08))
        self.mesh_geom(fa, fa, meshes.limb(d.forearm, sz.elbow, sz.wrist, belly=0.12))
        self.mesh_geom(hand, hand, _hand_mesh(d.hand, sz.hand_w, sz.hand_t))
        # the thumb: on the front edge of the hand, angled forward and towards the palm (the midline)
        self.visual(
            hand,
            f"{side}_thumb",
            mj.mjtGeom.mjGEOM_CAPSULE,
            "skin",
            fromto=[
                0.75 * sz.hand_w,
                -sg * 0.3 * sz.hand_t,
                -0.12 * d.hand,
                1.05 * sz.hand_w,
                -sg * 0.9 * sz.hand_t,
                -0.5 * d.hand,
            ],
            size=[0.8 * sz.hand_t, 0, 0],
        )

    def leg(self, side: str) -> None:
        d, sz = self.d, self.sz
        th, sh, foot, toes = (f"{side}_{b}" for b in ("thigh", "shin", "foot", "toes"))
        self.mesh_geom(th, th, meshes.limb(d.thigh, sz.thigh_top, sz.knee, belly=0.04, flat=0.92))
        self.mesh_geom(sh, sh, meshes.limb(d.shin, sz.knee, sz.ankle, belly=0.16))
        foot_mesh, toes_mesh, _ = _shoe_meshes(d, sz)
        self.mesh_geom(foot, foot, foot_mesh)
        self.mesh_geom(toes, toes, toes_mesh)


def add_lofted_visuals(spec: object, bodies: dict[str, object], params: BodyParams, appearance: Appearance) -> None:
    """Add the visual meshes and materials of a lofted body to its skeleton's bodies (from ``add_skeleton``)."""
    _Visuals(spec, bodies, params, appearance).build()
