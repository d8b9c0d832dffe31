"""Body parameters + appearance -> an articulated MuJoCo humanoid (MjSpec, MJCF text or MjModel).

One actor is a body tree rooted at ``pelvis`` (free joint ``root``) with the hinges of
``simgen.humanoid.joints`` (qpos layout documented there), three kinds of geoms and the PedRec sites:

- visual geoms (group 1): smooth lofted meshes per part plus primitive nose, eyes, ears and hair;
  massless and collision-free;
- collision geoms (group 3, hidden by MuJoCo's default geomgroup): capsules, boxes for the soles and an
  ellipsoid head, carrying the anthropometric segment masses (de Leva); they collide with the floor
  (contype 1) but not with each other (no self- or actor-actor contacts);
- sites ``pedrec_<joint>`` (group 4, hidden) for the 26 PedRec joints, each strictly inside the body
  surface so that its projection falls inside the person's silhouette from any view.

Several actors go into one scene with ``add_actor`` (MjSpec.attach with a name prefix such as ``p0/``).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from simgen.humanoid import meshes
from simgen.humanoid.appearance import Appearance, add_materials, garment_texcoords, part_regions
from simgen.humanoid.body import BodyParams, Dimensions, dimensions
from simgen.humanoid.joints import HINGES, ROOT_JOINT_NAME

#: Segment mass shares (de Leva 1996, rounded; sum 1).
MASS_SHARES: dict[str, float] = {
    "pelvis": 0.142,
    "lumbar": 0.139,
    "chest": 0.216,
    "neck": 0.012,
    "head": 0.069,
    "upper_arm": 0.028,
    "forearm": 0.016,
    "hand": 0.006,
    "thigh": 0.100,
    "shin": 0.0465,
    "foot": 0.0115,
    "toes": 0.003,
}
VISUAL_GROUP = 1
COLLISION_GROUP = 3
SITE_GROUP = 4
SITE_PREFIX = "pedrec_"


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


class _Builder:
    def __init__(self, spec: object, body: BodyParams, appearance: Appearance, visual: bool = True) -> None:
        import mujoco

        self.mj = mujoco
        self.with_visuals = visual
        self.spec = spec
        self.body = body
        self.app = appearance
        self.d = dimensions(body)
        self.sz = _Sizes(self.d)
        self.materials = add_materials(spec, appearance)
        self.regions = part_regions(appearance)
        self.damping = 0.5 * (self.d.mass / 70.0)

    # --- helpers ---
    def mesh_geom(self, b: object, part: str, name: str, mesh: meshes.Mesh, region: str | None = None) -> None:
        if not self.with_visuals:
            return
        region = region or self.regions[part]
        tex = mesh.texcoords
        garment = {"shirt": self.app.shirt, "trousers": self.app.trousers}.get(region)
        if garment is not None and garment.pattern != "plain":
            tex = garment_texcoords(garment, mesh.vertices, mesh.texcoords[:, 0], _rest_z(b))
        m = self.spec.add_mesh(name=f"mesh_{name}")
        m.uservert = mesh.vertices.ravel().tolist()
        m.userface = mesh.faces.ravel().tolist()
        m.usertexcoord = tex.ravel().tolist()
        self.visual(b, name, self.mj.mjtGeom.mjGEOM_MESH, region, meshname=f"mesh_{name}")

    def visual(self, b: object, name: str, gtype: object, region: str, **kw: object) -> None:
        if not self.with_visuals:
            return
        b.add_geom(
            name=f"vis_{name}",
            type=gtype,
            material=self.materials[region],
            group=VISUAL_GROUP,
            contype=0,
            conaffinity=0,
            density=0.0,
            **kw,
        )

    def collision(self, b: object, name: str, part: str, gtype: object, **kw: object) -> None:
        b.add_geom(
            name=f"col_{name}",
            type=gtype,
            group=COLLISION_GROUP,
            contype=2,
            conaffinity=1,
            mass=MASS_SHARES[part] * self.d.mass,
            rgba=[0.8, 0.3, 0.3, 0.4],
            condim=3,
            friction=[1.0, 0.02, 0.01],
            **kw,
        )

    def trunk_capsule(self, b: object, part: str, half_width: float, radius: float, z: float) -> None:
        """A left-right capsule filling a trunk section (kept at least a little long for very round bodies)."""
        half = max(0.2 * radius, half_width - radius)
        self.collision(
            b, part, part, self.mj.mjtGeom.mjGEOM_CAPSULE, fromto=[0, -half, z, 0, half, z], size=[radius, 0, 0]
        )

    def hinges(self, b: object, body_name: str) -> None:
        for h in HINGES:
            if h.body == body_name:
                lo, hi = self.body.joint_limits[h.limit_key]
                b.add_joint(
                    name=h.name,
                    type=self.mj.mjtJoint.mjJNT_HINGE,
                    axis=list(h.axis),
                    range=[math.radians(lo), math.radians(hi)],
                    limited=self.mj.mjtLimited.mjLIMITED_TRUE,
                    damping=self.damping,
                    armature=0.01,
                    frictionloss=0.02 * self.damping,
                )

    def site(self, b: object, joint: str, pos: tuple[float, float, float]) -> None:
        b.add_site(
            name=f"{SITE_PREFIX}{joint}",
            pos=list(pos),
            size=[0.01, 0.01, 0.01],
            group=SITE_GROUP,
            rgba=[0.1, 0.9, 0.1, 1.0],
        )

    # --- the tree ---
    def build(self) -> None:
        d, sz = self.d, self.sz
        t_len = d.torso
        profile = _torso_profile(sz)
        pelvis = self.spec.worldbody.add_body(name="pelvis", pos=[0.0, 0.0, d.hip_z])
        pelvis.add_freejoint(name=ROOT_JOINT_NAME)
        self.mesh_geom(pelvis, "pelvis", "pelvis", _torso_piece(profile, t_len, -0.15, 0.26, 0.0, 7))
        self.trunk_capsule(pelvis, "pelvis", sz.hips, 0.9 * sz.pelvis_depth, 0.0)
        self.site(pelvis, "hip_center", (0.0, 0.0, 0.0))

        lumbar = pelvis.add_body(name="lumbar", pos=[0.0, 0.0, d.lumbar_dz])
        self.hinges(lumbar, "lumbar")
        self.mesh_geom(lumbar, "lumbar", "lumbar", _torso_piece(profile, t_len, 0.12, 0.68, d.lumbar_dz, 7))
        zc = 0.5 * d.chest_dz
        self.trunk_capsule(lumbar, "lumbar", sz.waist, 0.9 * sz.waist_depth, zc)
        self.site(lumbar, "spine_center", (0.0, 0.0, 0.5 * t_len - d.lumbar_dz))

        chest = lumbar.add_body(name="chest", pos=[0.0, 0.0, d.chest_dz])
        self.hinges(chest, "chest")
        chest_origin = d.lumbar_dz + d.chest_dz
        self.mesh_geom(chest, "chest", "chest", _torso_piece(profile, t_len, 0.56, 1.08, chest_origin, 9))
        zc = 0.55 * d.shoulder_dz
        self.trunk_capsule(chest, "chest", sz.chest, 0.9 * sz.chest_depth, zc)

        self.neck_and_head(chest)
        for side in ("left", "right"):
            self.arm(chest, side)
            self.leg(pelvis, side)

    def neck_and_head(self, chest: object) -> None:
        mj, d, sz = self.mj, self.d, self.sz
        hh = d.head
        neck = chest.add_body(name="neck", pos=[0.0, 0.0, d.shoulder_dz])
        self.hinges(neck, "neck")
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
        self.mesh_geom(neck, "neck", "neck", meshes.loft(rings, axis="z", n_around=14))
        self.collision(
            neck, "neck", "neck", mj.mjtGeom.mjGEOM_CAPSULE, fromto=[0, 0, 0, 0, 0, d.neck], size=[0.8 * r, 0, 0]
        )
        self.site(neck, "neck", (0.0, 0.0, 0.0))

        head = neck.add_body(name="head", pos=[0.0, 0.0, d.neck])
        self.hinges(head, "head")
        self.mesh_geom(head, "head", "head", _head_mesh(hh))
        self.collision(
            head,
            "head",
            "head",
            mj.mjtGeom.mjGEOM_ELLIPSOID,
            pos=[0.0, 0.0, 0.52 * hh],
            size=[0.42 * hh, 0.31 * hh, 0.48 * hh],
        )
        e = mj.mjtGeom.mjGEOM_ELLIPSOID
        nose_x = _face_x(0.40, 0.0)
        self.visual(
            head, "nose", e, "skin", pos=[(nose_x - 0.01) * hh, 0.0, 0.40 * hh], size=[0.08 * hh, 0.045 * hh, 0.09 * hh]
        )
        self.site(head, "nose", ((nose_x + 0.04) * hh, 0.0, 0.40 * hh))
        eye_x = _face_x(0.55, 0.13) - 0.02  # the eye balls bulge 3% of the head height out of the face
        for side in ("left", "right"):
            sg = _side_sign(side)
            self.visual(
                head,
                f"{side}_eye",
                mj.mjtGeom.mjGEOM_SPHERE,
                "eyes",
                pos=[eye_x * hh, sg * 0.13 * hh, 0.55 * hh],
                size=[0.05 * hh, 0, 0],
            )
            self.visual(
                head,
                f"{side}_ear",
                e,
                "skin",
                pos=[-0.01 * hh, sg * 0.315 * hh, 0.5 * hh],
                size=[0.075 * hh, 0.04 * hh, 0.115 * hh],
            )
            self.site(head, f"{side}_eye", ((eye_x + 0.01) * hh, sg * 0.13 * hh, 0.55 * hh))
            self.site(head, f"{side}_ear", (-0.01 * hh, sg * 0.32 * hh, 0.5 * hh))
        self.site(head, "head_lower", (0.0, 0.0, 0.0))
        self.site(head, "head_upper", (-0.02 * hh, 0.0, 0.96 * hh))
        self.hair(head, hh)

    def hair(self, head: object, hh: float) -> None:
        style = self.app.hair_style
        if style == "bald":
            return
        e = self.mj.mjtGeom.mjGEOM_ELLIPSOID
        self.visual(head, "hair", e, "hair", pos=[-0.04 * hh, 0.0, 0.63 * hh], size=[0.45 * hh, 0.33 * hh, 0.41 * hh])
        if style == "long":
            self.visual(
                head, "hair_long", e, "hair", pos=[-0.22 * hh, 0.0, 0.38 * hh], size=[0.24 * hh, 0.31 * hh, 0.45 * hh]
            )
        elif style == "bun":
            self.visual(
                head,
                "hair_bun",
                self.mj.mjtGeom.mjGEOM_SPHERE,
                "hair",
                pos=[-0.44 * hh, 0.0, 0.72 * hh],
                size=[0.14 * hh, 0, 0],
            )

    def arm(self, chest: object, side: str) -> None:
        mj, d, sz = self.mj, self.d, self.sz
        sg = _side_sign(side)
        ua = chest.add_body(name=f"{side}_upper_arm", pos=[0.0, sg * d.shoulder_half, d.shoulder_dz - 0.012 * d.height])
        self.hinges(ua, f"{side}_upper_arm")
        self.mesh_geom(ua, "upper_arm", f"{side}_upper_arm", meshes.limb(d.upper_arm, sz.ua_top, sz.elbow, belly=0.08))
        self.collision(
            ua,
            f"{side}_upper_arm",
            "upper_arm",
            mj.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, 0, 0, 0, -d.upper_arm],
            size=[0.45 * (sz.ua_top + sz.elbow), 0, 0],
        )
        self.site(ua, f"{side}_shoulder", (0.0, 0.0, 0.0))

        fa = ua.add_body(name=f"{side}_forearm", pos=[0.0, 0.0, -d.upper_arm])
        self.hinges(fa, f"{side}_forearm")
        self.mesh_geom(fa, "forearm", f"{side}_forearm", meshes.limb(d.forearm, sz.elbow, sz.wrist, belly=0.12))
        self.collision(
            fa,
            f"{side}_forearm",
            "forearm",
            mj.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, 0, 0, 0, -d.forearm],
            size=[0.45 * (sz.elbow + sz.wrist), 0, 0],
        )
        self.site(fa, f"{side}_elbow", (0.0, 0.0, 0.0))

        hand = fa.add_body(name=f"{side}_hand", pos=[0.0, 0.0, -d.forearm])
        self.hinges(hand, f"{side}_hand")
        self.mesh_geom(hand, "hand", f"{side}_hand", _hand_mesh(d.hand, sz.hand_w, sz.hand_t))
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
        self.collision(
            hand,
            f"{side}_hand",
            "hand",
            mj.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, -0.15 * d.hand, 0, 0, -0.8 * d.hand],
            size=[0.8 * sz.hand_t, 0, 0],
        )
        self.site(hand, f"{side}_wrist", (0.0, 0.0, 0.0))
        self.site(hand, f"{side}_hand_end", (0.0, 0.0, -0.92 * d.hand))

    def leg(self, pelvis: object, side: str) -> None:
        mj, d, sz = self.mj, self.d, self.sz
        sg = _side_sign(side)
        th = pelvis.add_body(name=f"{side}_thigh", pos=[0.0, sg * d.hip_half, 0.0])
        self.hinges(th, f"{side}_thigh")
        self.mesh_geom(th, "thigh", f"{side}_thigh", meshes.limb(d.thigh, sz.thigh_top, sz.knee, belly=0.04, flat=0.92))
        self.collision(
            th,
            f"{side}_thigh",
            "thigh",
            mj.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, -0.1 * d.thigh, 0, 0, -d.thigh],
            size=[0.45 * (sz.thigh_top + sz.knee), 0, 0],
        )
        self.site(th, f"{side}_hip", (0.0, 0.0, 0.0))

        sh = th.add_body(name=f"{side}_shin", pos=[0.0, 0.0, -d.thigh])
        self.hinges(sh, f"{side}_shin")
        self.mesh_geom(sh, "shin", f"{side}_shin", meshes.limb(d.shin, sz.knee, sz.ankle, belly=0.16))
        self.collision(
            sh,
            f"{side}_shin",
            "shin",
            mj.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0, 0, 0, 0, 0, -d.shin],
            size=[0.45 * (sz.knee + sz.ankle), 0, 0],
        )
        self.site(sh, f"{side}_knee", (0.0, 0.0, 0.0))

        foot = sh.add_body(name=f"{side}_foot", pos=[0.0, 0.0, -d.shin])
        self.hinges(foot, f"{side}_foot")
        foot_mesh, toes_mesh, ball = _shoe_meshes(d, sz)
        self.mesh_geom(foot, "foot", f"{side}_foot", foot_mesh)
        fl, az, w = d.foot, d.ankle_z, sz.foot_half_w
        heel = -0.2 * fl
        box_h = 0.5 * min(0.25 * fl, az)
        self.collision(
            foot,
            f"{side}_foot",
            "foot",
            mj.mjtGeom.mjGEOM_BOX,
            pos=[0.5 * (heel + ball), 0.0, -az + box_h],
            size=[0.5 * (ball - heel), 0.85 * w, box_h],
        )
        self.site(foot, f"{side}_ankle", (0.0, 0.0, 0.0))

        toes = foot.add_body(name=f"{side}_toes", pos=[ball, 0.0, 0.0])
        self.hinges(toes, f"{side}_toes")
        self.mesh_geom(toes, "toes", f"{side}_toes", toes_mesh)
        tl = 0.22 * fl
        tb = 0.5 * 0.1 * fl
        self.collision(
            toes,
            f"{side}_toes",
            "toes",
            mj.mjtGeom.mjGEOM_BOX,
            pos=[0.45 * tl, 0.0, -az + tb],
            size=[0.45 * tl, 0.7 * w, tb],
        )
        self.site(toes, f"{side}_foot_end", (0.75 * tl, 0.0, -az + 0.06 * fl))


def actor_spec(body: BodyParams | None = None, appearance: Appearance | None = None, visual: bool = True) -> object:
    """A standalone ``mujoco.MjSpec`` holding one humanoid (names unprefixed) and its assets.

    ``visual=False`` leaves out the visual geoms and meshes (kinematics, sites and collision geoms only), which
    is all inverse kinematics and physics need, and is several times faster to build.
    """
    import mujoco

    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.modelname = "humanoid"
    _Builder(spec, body or BodyParams(), appearance or Appearance(), visual=visual).build()
    return spec


def humanoid_xml(body: BodyParams | None = None, appearance: Appearance | None = None) -> str:
    """The MJCF text of one humanoid (no floor, no light)."""
    return actor_spec(body, appearance).to_xml()  # type: ignore[attr-defined]


def scene_spec(floor: bool = True, sky: bool = True) -> object:
    """An empty scene: a light, an optional checkered floor plane (contype 1) and gradient sky; offscreen
    buffer 1280x960."""
    import mujoco

    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    if sky:
        spec.add_texture(
            name="sky",
            type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT,
            width=64,
            height=64,
            rgb1=[0.62, 0.72, 0.85],
            rgb2=[0.95, 0.95, 0.97],
        )
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
    spec.worldbody.add_light(
        name="sun",
        pos=[2.0, -2.0, 5.0],
        dir=[-0.35, 0.35, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        diffuse=[0.55, 0.55, 0.55],
        specular=[0.1, 0.1, 0.1],
        castshadow=False,
    )
    if floor:
        spec.add_texture(
            name="floor_tex",
            type=mujoco.mjtTexture.mjTEXTURE_2D,
            builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
            width=128,
            height=128,
            rgb1=[0.55, 0.57, 0.6],
            rgb2=[0.45, 0.47, 0.5],
        )
        mat = spec.add_material(name="floor_mat", texrepeat=[8, 8], reflectance=0.0)
        mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "floor_tex"
        spec.worldbody.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[20.0, 20.0, 0.1],
            material="floor_mat",
            contype=1,
            conaffinity=1,
            group=0,
        )
    return spec


def add_actor(
    scene: object,
    body: BodyParams | None = None,
    appearance: Appearance | None = None,
    prefix: str = "person/",
    pos: tuple[float, float] | tuple[float, float, float] = (0.0, 0.0),
    yaw_deg: float = 0.0,
) -> str:
    """Attach one humanoid to ``scene`` (an MjSpec) with names prefixed by ``prefix``, standing at ``pos``
    (x, y[, z]) and facing ``yaw_deg`` from +x towards +y; returns the prefix (the actor id)."""
    if not prefix or "/" not in prefix[-1:]:
        raise ValueError(f"add_actor: prefix must be non-empty and end with '/', got {prefix!r}")
    p = [float(v) for v in pos] + [0.0] * (3 - len(pos))
    half = math.radians(yaw_deg) / 2.0
    frame = scene.worldbody.add_frame(pos=p, quat=[math.cos(half), 0.0, 0.0, math.sin(half)])  # type: ignore[attr-defined]
    scene.attach(actor_spec(body, appearance), prefix=prefix, frame=frame)  # type: ignore[attr-defined]
    return prefix


def build_model(
    body: BodyParams | None = None,
    appearance: Appearance | None = None,
    prefix: str = "person/",
    floor: bool = True,
) -> object:
    """A compiled ``mujoco.MjModel`` with one humanoid at the origin facing +x (and a floor)."""
    scene = scene_spec(floor=floor)
    add_actor(scene, body, appearance, prefix)
    return scene.compile()  # type: ignore[attr-defined]
