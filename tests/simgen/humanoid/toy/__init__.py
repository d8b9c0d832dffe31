"""A toy third body model, as a provider folder would hold one: a lofted skeleton of the body's height with one
coloured primitive per segment for its surface (each collision geom, 15% larger, in the visual group).

It exists to show that a body model is one folder plus one registry entry (``TOY``); tests register it with
``monkeypatch.setitem(BODY_MODELS, "toy", TOY)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simgen.humanoid.bodies import BodyModel
from simgen.humanoid.bodies.lofted import BodyParams, lofted_skeleton
from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS
from simgen.humanoid.skeleton import VISUAL_GROUP, Skeleton


@dataclass(frozen=True)
class ToyBody:
    """A toy body: its standing height (m) and joint limits."""

    height: float = 1.7
    joint_limits: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_JOINT_LIMITS))

    @property
    def mass(self) -> float:
        return toy_skeleton(self).mass


def toy_skeleton(body: ToyBody) -> Skeleton:
    """The lofted skeleton of a standard body of the toy's height."""
    return lofted_skeleton(BodyParams(height=body.height, joint_limits=dict(body.joint_limits)))


def sample_toy(seed: int) -> ToyBody:
    """A toy body 1.5-1.9 m tall."""
    return ToyBody(height=float(np.random.default_rng(seed).uniform(1.5, 1.9)))


def toy_colour(seed: int, body: ToyBody | None = None) -> tuple[float, float, float]:
    """The toy's appearance: one RGB colour."""
    r, g, b = np.random.default_rng(seed).uniform(0.2, 0.9, 3)
    return (float(r), float(g), float(b))


def add_toy_visuals(spec: object, bodies: dict[str, object], body: ToyBody, colour: object | None) -> None:
    """One primitive per collision geom, 15% larger, in the colour (grey without one)."""
    import mujoco

    rgba = [*(colour or (0.5, 0.5, 0.5)), 1.0]
    kinds = {"box": mujoco.mjtGeom.mjGEOM_BOX, "capsule": mujoco.mjtGeom.mjGEOM_CAPSULE,
             "ellipsoid": mujoco.mjtGeom.mjGEOM_ELLIPSOID}
    for c in toy_skeleton(body).colliders:
        where = {"fromto": list(c.fromto)} if c.fromto is not None else {"pos": list(c.pos)}
        bodies[c.body].add_geom(name=f"vis_{c.name}", type=kinds[c.kind], size=[1.15 * s for s in c.size],
                                rgba=rgba, group=VISUAL_GROUP, contype=0, conaffinity=0, density=0.0, **where)


def toy_to_dict(body: ToyBody) -> dict[str, object]:
    """``{"model": "toy", "height": ..., "joint_limits": ...}``."""
    return {"model": "toy", "height": body.height,
            "joint_limits": {k: [float(a), float(b)] for k, (a, b) in sorted(body.joint_limits.items())}}


def toy_from_dict(data: dict) -> ToyBody:
    """The body of ``toy_to_dict``'s data (without its ``model`` key)."""
    return ToyBody(float(data["height"]), {k: (float(a), float(b)) for k, (a, b) in data["joint_limits"].items()})


#: The toy's one registry entry.
TOY = BodyModel("toy", "a toy body of primitives (tests/simgen/humanoid/toy)", ToyBody, ToyBody, sample_toy,
                toy_colour, toy_skeleton, add_toy_visuals, toy_to_dict, toy_from_dict)
