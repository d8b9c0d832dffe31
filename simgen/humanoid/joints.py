"""The humanoid's joint table: hinge names, axes, default limits and the qpos layout.

Every actor has a free root joint on the pelvis followed by 40 hinges, always in the order of
``HINGES``; ball-like joints (spine, neck, head, shoulders, wrists, hips) are three hinges in the
order flex, lateral/abduction, rotation; MuJoCo composes them as R = R_flex R_lat R_rot (intrinsic: each
later hinge turns about its axis as already moved by the earlier ones). In the rest pose (all hinges 0)
the body stands upright with the arms hanging at the sides, and every body frame is aligned with the
pelvis frame: x forward (the facing direction), y to the body's left, z up.

Sign conventions (positive angle, degrees in limits):
- ``*_flex``: spine/neck/head bend forward; shoulder/hip swing the limb forward; elbow and knee bend;
  wrist bends towards the palm (the palms face the thighs); ankle raises the toes; toes bend up.
- ``*_lat`` (spine, neck, head): bend towards the body's left.  ``*_abd``: limb away from the midline.
- ``*_rot``: spine/neck/head twist towards the body's left; limbs rotate outwards (external rotation).
- ``wrist_dev``: the hand tilts towards the thumb side (forward); ``ankle_inv``: the sole turns towards
  the midline.
Right-side hinges use the mirrored axis of their left twin, so equal angles give mirror poses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Hinge:
    """One hinge: its name, the body it moves, its axis in that body's frame and the side-less key of its limits.

    The group tables below hold side-less hinges (axes for the left side, ``limit_key`` = name); ``HINGES`` holds
    the concrete hinges of one actor (side-prefixed names and bodies, mirrored axes on the right)."""

    name: str
    body: str
    axis: tuple[float, float, float]
    limit_key: str = ""

    def __post_init__(self) -> None:
        if not self.limit_key:
            object.__setattr__(self, "limit_key", self.name)

    def on_side(self, side: str) -> Hinge:
        """The hinge of one side: ``left_``/``right_`` names and bodies; the right side mirrors the axis."""
        axis = self.axis if side == "left" else _mirror(self.axis)
        return Hinge(f"{side}_{self.name}", f"{side}_{self.body}", axis, self.limit_key)


_h = Hinge
_X, _Y, _Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)
_NX, _NY, _NZ = (-1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)

# Per side-less joint group, in kinematic order. Axes are for the left side.
_CENTRAL = [
    _h("lumbar_flex", "lumbar", _Y),
    _h("lumbar_lat", "lumbar", _NX),
    _h("lumbar_rot", "lumbar", _Z),
    _h("chest_flex", "chest", _Y),
    _h("chest_lat", "chest", _NX),
    _h("chest_rot", "chest", _Z),
    _h("neck_flex", "neck", _Y),
    _h("neck_lat", "neck", _NX),
    _h("neck_rot", "neck", _Z),
    _h("head_flex", "head", _Y),
    _h("head_lat", "head", _NX),
    _h("head_rot", "head", _Z),
]
_ARM = [
    _h("shoulder_flex", "upper_arm", _NY),
    _h("shoulder_abd", "upper_arm", _X),
    _h("shoulder_rot", "upper_arm", _Z),
    _h("elbow_flex", "forearm", _NY),
    _h("wrist_rot", "hand", _Z),
    _h("wrist_flex", "hand", _NX),
    _h("wrist_dev", "hand", _NY),
]
_LEG = [
    _h("hip_flex", "thigh", _NY),
    _h("hip_abd", "thigh", _X),
    _h("hip_rot", "thigh", _Z),
    _h("knee_flex", "shin", _Y),
    _h("ankle_flex", "foot", _NY),
    _h("ankle_inv", "foot", _NX),
    _h("toe_flex", "toes", _NY),
]

#: Default joint limits in degrees, keyed by side-less hinge name (both sides share them).
DEFAULT_JOINT_LIMITS: dict[str, tuple[float, float]] = {
    "lumbar_flex": (-30.0, 60.0),
    "lumbar_lat": (-30.0, 30.0),
    "lumbar_rot": (-35.0, 35.0),
    "chest_flex": (-20.0, 40.0),
    "chest_lat": (-20.0, 20.0),
    "chest_rot": (-25.0, 25.0),
    "neck_flex": (-50.0, 60.0),
    "neck_lat": (-40.0, 40.0),
    "neck_rot": (-70.0, 70.0),
    "head_flex": (-30.0, 30.0),
    "head_lat": (-20.0, 20.0),
    "head_rot": (-20.0, 20.0),
    "shoulder_flex": (-60.0, 180.0),
    "shoulder_abd": (-40.0, 180.0),
    "shoulder_rot": (-90.0, 90.0),
    "elbow_flex": (-5.0, 150.0),
    "wrist_rot": (-90.0, 90.0),
    "wrist_flex": (-70.0, 80.0),
    "wrist_dev": (-30.0, 30.0),
    "hip_flex": (-30.0, 125.0),
    "hip_abd": (-30.0, 50.0),
    "hip_rot": (-45.0, 45.0),
    "knee_flex": (-5.0, 150.0),
    "ankle_flex": (-50.0, 30.0),
    "ankle_inv": (-25.0, 35.0),
    "toe_flex": (-40.0, 60.0),
}

SIDES: tuple[str, str] = ("left", "right")


def validate_joint_limits(limits: dict[str, tuple[float, float]], owner: str) -> None:
    """Raise ValueError naming ``<owner>.joint_limits`` and the hinge when the limit table is incomplete or bad."""
    unknown = sorted(set(limits) - set(DEFAULT_JOINT_LIMITS))
    if unknown:
        known = sorted(DEFAULT_JOINT_LIMITS)
        raise ValueError(f"{owner}.joint_limits: unknown hinge name(s) {unknown}; known: {known}")
    missing = sorted(set(DEFAULT_JOINT_LIMITS) - set(limits))
    if missing:
        raise ValueError(f"{owner}.joint_limits: missing hinge name(s) {missing}")
    for name, limit in limits.items():
        try:
            lo, hi = (float(v) for v in limit)
        except (TypeError, ValueError):
            raise ValueError(f"{owner}.joint_limits[{name!r}] must be a (lower, upper) pair, got {limit!r}") from None
        if not (-180.0 <= lo < hi <= 180.0):
            raise ValueError(f"{owner}.joint_limits[{name!r}]=({lo}, {hi}) needs -180 <= lower < upper <= 180")
        if not lo <= 0.0 <= hi:
            raise ValueError(f"{owner}.joint_limits[{name!r}]=({lo}, {hi}) must contain the rest angle 0")


def sample_joint_limits(rng: np.random.Generator, child: bool) -> dict[str, tuple[float, float]]:
    """The default limits widened or narrowed by one random flexibility (0.85-1.1, 8% more for a child), each
    within [-180, 180] degrees; draws one number from ``rng``."""
    flex = float(rng.uniform(0.85, 1.1)) * (1.08 if child else 1.0)
    return {
        k: (max(-180.0, lo * flex) if lo < 0 else lo, min(180.0, hi * flex) if hi > 0 else hi)
        for k, (lo, hi) in DEFAULT_JOINT_LIMITS.items()
    }


def _mirror(axis: tuple[float, float, float]) -> tuple[float, float, float]:
    # Mirroring across the sagittal (x-z) plane maps a rotation axis a to (-a_x, a_y, -a_z).
    return (-axis[0] + 0.0, axis[1], -axis[2] + 0.0)


def _build_hinges() -> tuple[Hinge, ...]:
    return tuple(_CENTRAL) + tuple(h.on_side(side) for group in (_ARM, _LEG) for side in SIDES for h in group)


#: All hinges of one actor in qpos order (after the 7 free-joint coordinates).
HINGES: tuple[Hinge, ...] = _build_hinges()
HINGE_NAMES: tuple[str, ...] = tuple(h.name for h in HINGES)
NUM_HINGES: int = len(HINGES)
ROOT_JOINT_NAME: str = "root"
#: qpos entries of one actor: 3 root position + 4 root quaternion (w, x, y, z) + one per hinge.
ACTOR_NQ: int = 7 + NUM_HINGES


def actor_qpos_slice(model: object, actor: str) -> slice:
    """The contiguous qpos slice of one actor (free joint first, then ``HINGE_NAMES``)."""
    jid = model.joint(f"{actor}{ROOT_JOINT_NAME}").id  # type: ignore[attr-defined]
    start = int(model.jnt_qposadr[jid])  # type: ignore[attr-defined]
    return slice(start, start + ACTOR_NQ)


def hinge_qpos_addresses(model: object, actor: str) -> np.ndarray:
    """qpos address of every hinge of ``actor`` in ``HINGE_NAMES`` order, shape (NUM_HINGES,)."""
    return np.array(
        [model.jnt_qposadr[model.joint(f"{actor}{n}").id] for n in HINGE_NAMES],  # type: ignore[attr-defined]
        dtype=np.int64,
    )
