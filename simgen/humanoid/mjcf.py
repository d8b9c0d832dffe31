"""A humanoid as MuJoCo model: skeleton (``simgen.humanoid.skeleton``) + visual body (``simgen.humanoid.bodies``).

One actor is a body tree rooted at ``pelvis`` (free joint ``root``) with the hinges of
``simgen.humanoid.joints`` (qpos layout documented there), the PedRec sites ``pedrec_<joint>`` (group 4, hidden)
and collision geoms (group 3, hidden) carrying the masses, which collide with the floor (contype 1) but not with
each other. Its visual surface comes from the body's model (the registry ``simgen.humanoid.bodies``: the lofted body
has one rigid mesh per segment, an Anny body a skinned mesh). Visuals are massless and
collision-free; a person's own surface is in geom/skin group 1, what it carries in group 2.

Several actors go into one scene with ``add_actor`` (MjSpec.attach with a name prefix such as ``p0/``).
"""

from __future__ import annotations

import math

from simgen.humanoid.bodies import Body, add_visuals, default_body, skeleton_of
from simgen.humanoid.skeleton import (  # noqa: F401  (re-exported: the group constants of a humanoid model)
    COLLISION_GROUP,
    LOOSE_GROUP,
    MASS_SHARES,
    SITE_GROUP,
    SITE_PREFIX,
    VISUAL_GROUP,
    add_skeleton,
)


def actor_spec(body: Body | None = None, appearance: object | None = None, visual: bool = True) -> object:
    """A standalone ``mujoco.MjSpec`` holding one humanoid (names unprefixed) and its assets.

    ``visual=False`` leaves out the visual geoms, skins and textures (kinematics, sites and collision geoms only),
    which is all inverse kinematics and physics need, and is several times faster to build.
    """
    import mujoco

    body = body if body is not None else default_body()
    spec = mujoco.MjSpec()
    spec.compiler.degree = False
    spec.modelname = "humanoid"
    bodies = add_skeleton(spec, skeleton_of(body))
    if visual:
        add_visuals(spec, bodies, body, appearance)
    return spec


def humanoid_xml(body: Body | None = None, appearance: object | None = None) -> str:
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
    body: Body | None = None,
    appearance: object | None = None,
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
    body: Body | None = None,
    appearance: object | None = None,
    prefix: str = "person/",
    floor: bool = True,
) -> object:
    """A compiled ``mujoco.MjModel`` with one humanoid at the origin facing +x (and a floor)."""
    scene = scene_spec(floor=floor)
    add_actor(scene, body, appearance, prefix)
    return scene.compile()  # type: ignore[attr-defined]
