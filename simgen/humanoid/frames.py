"""Body and head orientation of an actor, read from its pelvis and head frames (not from joint positions).

Definition (see docs/conventions.md, "Humanoid body and head frames"): in the rest pose every body
frame of the humanoid has x = forward (the facing direction), y = the body's left, z = up. The body
forward vector is the pelvis frame's x axis in world coordinates, the head (face) forward vector is the
head frame's x axis; the matching up vectors are the frames' z axes. Both are exact unit vectors.
"""

from __future__ import annotations

import numpy as np

from pedrec.skeleton import JOINT_NAMES
from simgen.humanoid.skeleton import SITE_PREFIX

PELVIS_BODY = "pelvis"
HEAD_BODY = "head"


def _axis(model: object, data: object, actor: str, body: str, column: int) -> np.ndarray:
    try:
        bid = model.body(f"{actor}{body}").id  # type: ignore[attr-defined]
    except KeyError:
        raise KeyError(f"no body {actor + body!r} in the model: is {actor!r} the actor's name prefix?") from None
    v = np.array(data.xmat[bid], dtype=np.float64).reshape(3, 3)[:, column]  # type: ignore[attr-defined]
    return v / np.linalg.norm(v)


def body_forward(model: object, data: object, actor: str) -> np.ndarray:
    """World-frame unit forward vector of the actor's body: the pelvis frame's x axis."""
    return _axis(model, data, actor, PELVIS_BODY, 0)


def body_up(model: object, data: object, actor: str) -> np.ndarray:
    """World-frame unit up vector of the actor's body: the pelvis frame's z axis."""
    return _axis(model, data, actor, PELVIS_BODY, 2)


def head_forward(model: object, data: object, actor: str) -> np.ndarray:
    """World-frame unit forward (face) vector of the actor's head: the head frame's x axis."""
    return _axis(model, data, actor, HEAD_BODY, 0)


def head_up(model: object, data: object, actor: str) -> np.ndarray:
    """World-frame unit up vector of the actor's head: the head frame's z axis."""
    return _axis(model, data, actor, HEAD_BODY, 2)


def pedrec_site_ids(model: object, actor: str) -> np.ndarray:
    """Site ids of the 26 PedRec joints of ``actor`` in ``pedrec.skeleton.JOINT_NAMES`` order."""
    ids = []
    for name in JOINT_NAMES:
        try:
            ids.append(model.site(f"{actor}{SITE_PREFIX}{name}").id)  # type: ignore[attr-defined]
        except KeyError:
            raise KeyError(f"no site {actor}{SITE_PREFIX}{name} in the model") from None
    return np.asarray(ids, dtype=np.int64)


def pedrec_joints_world(model: object, data: object, actor: str) -> np.ndarray:
    """(26, 3) world positions (metres) of the actor's PedRec joints (after mj_forward / mj_kinematics)."""
    return np.array(data.site_xpos[pedrec_site_ids(model, actor)], dtype=np.float64)  # type: ignore[attr-defined]


def actor_body_ids(model: object, actor: str) -> np.ndarray:
    """Ids of all bodies of ``actor`` (the subtree of its pelvis)."""
    root = model.body(f"{actor}{PELVIS_BODY}").id  # type: ignore[attr-defined]
    return np.flatnonzero(np.asarray(model.body_rootid) == root)  # type: ignore[attr-defined]


def actor_geom_ids(model: object, actor: str, group: int | None = None) -> np.ndarray:
    """Ids of the actor's geoms, optionally only those of one geom group (1 = visual, 3 = collision)."""
    bodies = actor_body_ids(model, actor)
    mask = np.isin(np.asarray(model.geom_bodyid), bodies)  # type: ignore[attr-defined]
    if group is not None:
        mask &= np.asarray(model.geom_group) == group  # type: ignore[attr-defined]
    return np.flatnonzero(mask)
