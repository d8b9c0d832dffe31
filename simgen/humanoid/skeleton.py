"""The simulated skeleton of a humanoid, independent of how its surface looks.

A ``Skeleton`` is plain data: the body tree (rest-pose offsets; in the rest pose every body frame is aligned
with the pelvis frame, see ``simgen.humanoid.joints``), the PedRec joint sites, the collision geoms that carry
the masses (for inverse kinematics, ground contact and fall physics) and the joint limits. A visual body
provider (``simgen.humanoid.bodies``) makes one from its own geometry (the lofted body from segment dimensions,
an Anny body from its mesh) and later adds its visuals to the bodies ``add_skeleton`` created. Inverse
kinematics, physics, the labeller and the orientation frames only ever see what is here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from simgen.humanoid.joints import HINGES, ROOT_JOINT_NAME

VISUAL_GROUP = 1  # a person's own surface: body meshes and skins, hair and hats
LOOSE_GROUP = 2  # things a person carries (bags, backpacks): their own pixels, but no joint's surface
COLLISION_GROUP = 3  # hidden by MuJoCo's default geomgroup
SITE_GROUP = 4
SITE_PREFIX = "pedrec_"

Vec3 = tuple[float, float, float]

#: Segment mass shares (de Leva 1996, rounded; sum 1), by body name without side.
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

#: The body tree, parents first: (body, parent). Names without side prefix repeat per side.
BODY_TREE: tuple[tuple[str, str | None], ...] = (
    ("pelvis", None),
    ("lumbar", "pelvis"),
    ("chest", "lumbar"),
    ("neck", "chest"),
    ("head", "neck"),
    *(
        (f"{s}_{b}", p if p in ("chest", "pelvis") else f"{s}_{p}")
        for s in ("left", "right")
        for b, p in (("upper_arm", "chest"), ("forearm", "upper_arm"), ("hand", "forearm"))
    ),
    *(
        (f"{s}_{b}", p if p in ("chest", "pelvis") else f"{s}_{p}")
        for s in ("left", "right")
        for b, p in (("thigh", "pelvis"), ("shin", "thigh"), ("foot", "shin"), ("toes", "foot"))
    ),
)
BODY_NAMES: tuple[str, ...] = tuple(b for b, _ in BODY_TREE)
BODY_PARENT: dict[str, str | None] = dict(BODY_TREE)


def body_part(body: str) -> str:
    """The side-less part name of a body (``left_thigh`` -> ``thigh``)."""
    return body.removeprefix("left_").removeprefix("right_")


@dataclass(frozen=True)
class Collider:
    """One collision geom: box (pos, half sizes), capsule (fromto, radius) or ellipsoid (pos, half axes)."""

    name: str  # the geom is named col_<name>
    body: str
    kind: str  # "box" | "capsule" | "ellipsoid"
    mass: float
    size: Vec3
    pos: Vec3 = (0.0, 0.0, 0.0)
    fromto: tuple[float, float, float, float, float, float] | None = None


@dataclass(frozen=True)
class Skeleton:
    """A humanoid's skeleton: ``offsets`` body -> rest position of its origin in its parent's frame (all frames
    aligned in the rest pose), ``sites`` PedRec joint -> (body, position in that body's frame), collision geoms,
    joint limits (side-less hinge name -> degrees), total mass (kg) and standing height (m)."""

    offsets: dict[str, Vec3]
    sites: dict[str, tuple[str, Vec3]]
    colliders: tuple[Collider, ...]
    joint_limits: dict[str, tuple[float, float]]
    mass: float
    height: float
    damping: float = field(default=-1.0)

    def __post_init__(self) -> None:
        missing = [b for b in BODY_NAMES if b not in self.offsets]
        if missing:
            raise ValueError(f"Skeleton: no offset for body/bodies {missing}")
        if self.damping < 0:
            object.__setattr__(self, "damping", 0.5 * self.mass / 70.0)

    def rest_positions(self) -> dict[str, Vec3]:
        """World position of every body origin in the rest pose (pelvis origin as given by its offset)."""
        out: dict[str, Vec3] = {}
        for body, parent in BODY_TREE:
            off = self.offsets[body]
            base = out[parent] if parent else (0.0, 0.0, 0.0)
            out[body] = (base[0] + off[0], base[1] + off[1], base[2] + off[2])
        return out


def add_skeleton(spec: object, skeleton: Skeleton) -> dict[str, object]:
    """Add the body tree, hinges, collision geoms and PedRec sites to an ``mujoco.MjSpec``; returns name -> body."""
    import mujoco

    bodies: dict[str, object] = {}
    for name, parent in BODY_TREE:
        host = spec.worldbody if parent is None else bodies[parent]  # type: ignore[attr-defined]
        body = host.add_body(name=name, pos=list(skeleton.offsets[name]))
        if parent is None:
            body.add_freejoint(name=ROOT_JOINT_NAME)
        bodies[name] = body
    for h in HINGES:
        lo, hi = skeleton.joint_limits[h.limit_key]
        bodies[h.body].add_joint(  # type: ignore[attr-defined]
            name=h.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=list(h.axis),
            range=[math.radians(lo), math.radians(hi)],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
            damping=skeleton.damping,
            armature=0.01,
            frictionloss=0.02 * skeleton.damping,
        )
    kinds = {
        "box": mujoco.mjtGeom.mjGEOM_BOX,
        "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
        "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID,
    }
    for c in skeleton.colliders:
        kw: dict[str, object] = {"size": list(c.size)}
        if c.fromto is not None:
            kw["fromto"] = list(c.fromto)
        else:
            kw["pos"] = list(c.pos)
        bodies[c.body].add_geom(  # type: ignore[attr-defined]
            name=f"col_{c.name}",
            type=kinds[c.kind],
            group=COLLISION_GROUP,
            contype=2,
            conaffinity=1,
            mass=c.mass,
            rgba=[0.8, 0.3, 0.3, 0.4],
            condim=3,
            friction=[1.0, 0.02, 0.01],
            **kw,
        )
    for joint, (body, pos) in skeleton.sites.items():
        bodies[body].add_site(  # type: ignore[attr-defined]
            name=f"{SITE_PREFIX}{joint}",
            pos=list(pos),
            size=[0.01, 0.01, 0.01],
            group=SITE_GROUP,
            rgba=[0.1, 0.9, 0.1, 1.0],
        )
    return bodies
