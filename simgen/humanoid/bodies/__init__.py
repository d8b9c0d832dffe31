"""Visual body providers: what a humanoid looks like on top of its skeleton, chosen by the body's type.

- ``BodyParams`` -> the lofted body (``simgen.humanoid.bodies.lofted``): one rigid mesh per segment.
- ``AnnyBody`` -> an Anny / MakeHuman mesh skinned to the skeleton (``simgen.humanoid.bodies.anny``).

Everything outside this package sees a body only through ``skeleton_of`` (the skeleton that inverse kinematics,
physics and the labels use), ``add_visuals`` (the model's visual elements) and the plain-data round trip
``body_to_dict`` / ``body_from_dict``. ``BODY_MODELS`` names the models a scenario can select
(``humanoid.body_model``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Union

from simgen.humanoid.body import BodyParams

if TYPE_CHECKING:
    from simgen.humanoid.bodies.anny import AnnyBody
    from simgen.humanoid.skeleton import Skeleton

BODY_MODELS: tuple[str, ...] = ("anny", "lofted")
Body = Union[BodyParams, "AnnyBody"]


def _is_anny(body: object) -> bool:
    from simgen.humanoid.bodies.anny import AnnyBody

    return isinstance(body, AnnyBody)


def skeleton_of(body: Body) -> Skeleton:
    """The simulated skeleton of a body (joint centres, sites, collision geoms, limits, mass)."""
    if isinstance(body, BodyParams):
        from simgen.humanoid.bodies.lofted import lofted_skeleton

        return lofted_skeleton(body)
    if _is_anny(body):
        from simgen.humanoid.bodies.anny import anny_skeleton

        return anny_skeleton(body)
    raise TypeError(f"unknown body type {type(body).__name__}; expected BodyParams or AnnyBody")


def add_visuals(spec: object, bodies: dict[str, object], body: Body, appearance: object | None) -> None:
    """Add the body's visual surface (meshes or skins, materials, textures) to the bodies of its skeleton."""
    if isinstance(body, BodyParams):
        from simgen.humanoid.appearance import Appearance
        from simgen.humanoid.bodies.lofted import add_lofted_visuals

        add_lofted_visuals(spec, bodies, body, appearance if appearance is not None else Appearance())
    elif _is_anny(body):
        from simgen.humanoid.bodies.anny import add_anny_visuals

        add_anny_visuals(spec, bodies, body, appearance)
    else:
        raise TypeError(f"unknown body type {type(body).__name__}; expected BodyParams or AnnyBody")


def body_to_dict(body: Body) -> dict[str, object]:
    """Plain data of a body (for manifests and trajectories); ``body_from_dict`` reads it back."""
    from simgen.humanoid.body import body_to_dict as lofted_to_dict

    if isinstance(body, BodyParams):
        return lofted_to_dict(body)
    if _is_anny(body):
        return body.to_dict()
    raise TypeError(f"unknown body type {type(body).__name__}; expected BodyParams or AnnyBody")


def body_from_dict(data: dict) -> Body:
    """The body written by ``body_to_dict`` (an Anny body carries ``"model": "anny"``)."""
    d = dict(data)
    if d.get("model") == "anny":
        from simgen.humanoid.bodies.anny import AnnyBody

        return AnnyBody.from_dict(d)
    if "joint_limits" in d:
        d["joint_limits"] = {k: tuple(v) for k, v in d["joint_limits"].items()}
    return BodyParams(**d)


def body_height(body: Body) -> float:
    """Standing height in metres."""
    return float(body.height)
