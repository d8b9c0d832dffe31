"""The body models: one registry through which the scenario config, the planners, the humanoid builder
(``simgen.humanoid.mjcf``), the retarget and preview commands and the trajectories use a body model, so that a
model's name, its bodies and their plain data mean the same everywhere (shaped like ``pedrec.dataset.kinds``).

A body model is a provider folder (``lofted/``: one rigid lofted mesh per segment, the cheap baseline; ``anny/``:
an Anny / MakeHuman mesh skinned to the skeleton) and one :class:`BodyModel` entry in :data:`BODY_MODELS`. Outside
this package a body is seen only through its entry: ``sample_body`` / ``sample_appearance`` draw one from a seed,
``skeleton`` gives what inverse kinematics, physics and the labels use, ``add_visuals`` its surface, and
``to_dict`` / ``from_dict`` its plain data. A parameter walk goes one way: config -> registry -> provider.

Every body has ``height`` (m), ``mass`` (kg) and ``joint_limits`` (side-less hinge name -> degrees), see
:class:`Body`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

from simgen.humanoid.bodies import anny, lofted
from simgen.humanoid.skeleton import Skeleton


class Body(Protocol):
    """What simgen reads of any body besides its model's operations."""

    joint_limits: dict[str, tuple[float, float]]

    @property
    def height(self) -> float: ...

    @property
    def mass(self) -> float: ...


@dataclass(frozen=True)
class BodyModel:
    """One body model: its name, the type of its bodies and the operations the rest of simgen needs.

    sample_appearance(seed, body): an appearance for the seed, fitted to ``body`` where the model can (None: drawn
    from the seed alone). add_visuals(spec, bodies, body, appearance): the body's visual surface on the MuJoCo
    bodies of its skeleton (``simgen.humanoid.skeleton.add_skeleton``); appearance None: the model's plain default.
    to_dict must write ``"model": name`` (only lofted bodies, written before there were models, go without it);
    from_dict gets the data without that key.
    """

    name: str
    description: str
    body_type: type
    default: Callable[[], Body]
    sample_body: Callable[[int], Body]
    sample_appearance: Callable[[int, Body | None], object]
    skeleton: Callable[[Body], Skeleton]
    add_visuals: Callable[[object, dict[str, object], Body, object | None], None]
    to_dict: Callable[[Body], dict[str, object]]
    from_dict: Callable[[dict], Body]


#: Every body model, by name. A scenario selects one with ``humanoid.body_model``.
BODY_MODELS: dict[str, BodyModel] = {m.name: m for m in (
    BodyModel("anny", "skinned, textured Anny / MakeHuman bodies (simgen.humanoid.bodies.anny)", anny.AnnyBody,
              anny.AnnyBody, anny.sample_anny_body, anny.anny_look, anny.anny_skeleton, anny.add_anny_visuals,
              anny.AnnyBody.to_dict, anny.AnnyBody.from_dict),
    BodyModel("lofted", "the cheap baseline: one rigid lofted mesh per segment (simgen.humanoid.bodies.lofted)",
              lofted.BodyParams, lofted.BodyParams, lofted.sample_body, lofted.lofted_appearance,
              lofted.lofted_skeleton, lofted.add_lofted_visuals, lofted.params_to_dict, lofted.params_from_dict),
)}
#: The model of body dicts written without a ``"model"`` key (lofted bodies always were).
UNNAMED_MODEL = "lofted"
#: The model of a humanoid built without a body (``simgen.humanoid.mjcf.actor_spec(None)``).
DEFAULT_MODEL = "lofted"


def body_model_names() -> tuple[str, ...]:
    """The names of the registered body models."""
    return tuple(BODY_MODELS)


def body_model(name: str) -> BodyModel:
    """The registered model ``name``; an unknown name raises ValueError listing the known ones."""
    if name not in BODY_MODELS:
        raise ValueError(f"unknown body model {name!r}; known: {', '.join(BODY_MODELS)}")
    return BODY_MODELS[name]


def model_of(body: Body) -> BodyModel:
    """The model whose bodies are of ``body``'s type; TypeError for a body of no registered model."""
    for m in BODY_MODELS.values():
        if type(body) is m.body_type:
            return m
    known = ", ".join(f"{m.body_type.__name__} ({m.name})" for m in BODY_MODELS.values())
    raise TypeError(f"unknown body type {type(body).__name__}; expected one of {known}")


def default_body() -> Body:
    """The body of a humanoid built without one: the default model's standard body."""
    return body_model(DEFAULT_MODEL).default()


def skeleton_of(body: Body) -> Skeleton:
    """The simulated skeleton of a body (joint centres, sites, collision geoms, limits, mass)."""
    return model_of(body).skeleton(body)


def add_visuals(spec: object, bodies: dict[str, object], body: Body, appearance: object | None) -> None:
    """Add the body's visual surface (meshes or skins, materials, textures) to the bodies of its skeleton."""
    model_of(body).add_visuals(spec, bodies, body, appearance)


def body_to_dict(body: Body) -> dict[str, object]:
    """Plain data of a body (for manifests and trajectories); ``body_from_dict`` reads it back."""
    return model_of(body).to_dict(body)


def body_from_dict(data: dict) -> Body:
    """The body written by ``body_to_dict`` (its model named by ``"model"``, lofted where none is); the model's
    ``from_dict`` gets the data without the ``"model"`` key."""
    model = body_model(str(data.get("model", UNNAMED_MODEL)))
    return model.from_dict({k: v for k, v in data.items() if k != "model"})
