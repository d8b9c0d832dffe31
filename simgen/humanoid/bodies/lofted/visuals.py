"""The lofted body's visuals: one rigid lofted mesh per segment plus primitive nose, eyes, ears and hair.

Visual geoms (group 1) are massless and collision-free, coloured and patterned by the body's ``Appearance``.
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid.bodies.lofted import loft
from simgen.humanoid.bodies.lofted.appearance import Appearance, add_materials, garment_texcoords, part_regions
from simgen.humanoid.bodies.lofted.params import BodyParams, dimensions
from simgen.humanoid.bodies.lofted.shapes import (
    Sizes,
    face_x,
    hand_mesh,
    head_mesh,
    shoe_meshes,
    side_sign,
    torso_piece,
    torso_profile,
)
from simgen.humanoid.skeleton import VISUAL_GROUP, body_part


def _rest_z(body: object) -> float:
    """World height of a body's origin in the rest pose (all frames are aligned, so the z offsets add up)."""
    z = 0.0
    while body is not None and body.name != "world":  # type: ignore[attr-defined]
        z += float(body.pos[2])  # type: ignore[attr-defined]
        body = body.parent  # type: ignore[attr-defined]
    return z



class _Visuals:
    """Adds the lofted visual meshes, face primitives and hair of one body to the bodies of its skeleton."""

    def __init__(self, spec: object, bodies: dict[str, object], params: BodyParams, appearance: Appearance) -> None:
        import mujoco

        self.mj = mujoco
        self.spec = spec
        self.bodies = bodies
        self.app = appearance
        self.d = dimensions(params)
        self.sz = Sizes(self.d)
        self.materials = add_materials(spec, appearance)
        self.regions = part_regions(appearance)

    def mesh_geom(self, body: str, name: str, mesh: loft.Mesh, region: str | None = None) -> None:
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
        profile = torso_profile(sz)
        self.mesh_geom("pelvis", "pelvis", torso_piece(profile, t_len, -0.15, 0.26, 0.0, 7))
        self.mesh_geom("lumbar", "lumbar", torso_piece(profile, t_len, 0.12, 0.68, d.lumbar_dz, 7))
        chest_origin = d.lumbar_dz + d.chest_dz
        self.mesh_geom("chest", "chest", torso_piece(profile, t_len, 0.56, 1.08, chest_origin, 9))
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
        self.mesh_geom("neck", "neck", loft.loft(rings, axis="z", n_around=14))
        self.mesh_geom("head", "head", head_mesh(hh))
        e = mj.mjtGeom.mjGEOM_ELLIPSOID
        nose_x = face_x(0.40, 0.0)
        self.visual(
            "head",
            "nose",
            e,
            "skin",
            pos=[(nose_x - 0.01) * hh, 0.0, 0.40 * hh],
            size=[0.08 * hh, 0.045 * hh, 0.09 * hh],
        )
        eye_x = face_x(0.55, 0.13) - 0.02
        for side in ("left", "right"):
            sg = side_sign(side)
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
        sg = side_sign(side)
        ua, fa, hand = f"{side}_upper_arm", f"{side}_forearm", f"{side}_hand"
        self.mesh_geom(ua, ua, loft.limb(d.upper_arm, sz.ua_top, sz.elbow, belly=0.08))
        self.mesh_geom(fa, fa, loft.limb(d.forearm, sz.elbow, sz.wrist, belly=0.12))
        self.mesh_geom(hand, hand, hand_mesh(d.hand, sz.hand_w, sz.hand_t))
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
        self.mesh_geom(th, th, loft.limb(d.thigh, sz.thigh_top, sz.knee, belly=0.04, flat=0.92))
        self.mesh_geom(sh, sh, loft.limb(d.shin, sz.knee, sz.ankle, belly=0.16))
        foot_mesh, toes_mesh, _ = shoe_meshes(d, sz)
        self.mesh_geom(foot, foot, foot_mesh)
        self.mesh_geom(toes, toes, toes_mesh)


def add_lofted_visuals(
    spec: object, bodies: dict[str, object], params: BodyParams, appearance: Appearance | None = None
) -> None:
    """Add the visual meshes and materials of a lofted body to its skeleton's bodies (from ``add_skeleton``); no
    appearance: the default ``Appearance()``."""
    _Visuals(spec, bodies, params, appearance if appearance is not None else Appearance()).build()
