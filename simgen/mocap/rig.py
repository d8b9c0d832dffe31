"""The built-in humanoid rig of the procedural motions: a CMU-like hierarchy for a 1.75 m person.

World and rest pose: Z-up right-handed metres (MuJoCo's), the person faces +x with +y to their left, standing with
the arms hanging; the ankles are 0.08 m and the toe points 0.01 m above the ground z = 0, the head's end site
(crown) 1.75 m. Local joint axes equal the world axes in the rest pose, so a joint's
x rotation rolls (abduction/lateral bend), y pitches (flexion; +y tips +z toward +x and +x toward -z) and z yaws.
"""

from __future__ import annotations

import numpy as np

# name, parent, offset (m) in the parent's frame
_BONES: list[tuple[str, str | None, tuple[float, float, float]]] = [
    ("Hips", None, (0.0, 0.0, 0.0)),
    ("LeftUpLeg", "Hips", (0.0, 0.09, -0.06)),
    ("LeftLeg", "LeftUpLeg", (0.0, 0.0, -0.43)),
    ("LeftFoot", "LeftLeg", (0.0, 0.0, -0.42)),
    ("LeftToeBase", "LeftFoot", (0.12, 0.0, -0.07)),
    ("RightUpLeg", "Hips", (0.0, -0.09, -0.06)),
    ("RightLeg", "RightUpLeg", (0.0, 0.0, -0.43)),
    ("RightFoot", "RightLeg", (0.0, 0.0, -0.42)),
    ("RightToeBase", "RightFoot", (0.12, 0.0, -0.07)),
    ("Spine", "Hips", (0.0, 0.0, 0.10)),
    ("Spine1", "Spine", (0.0, 0.0, 0.18)),
    ("Neck", "Spine1", (0.0, 0.0, 0.24)),
    ("Head", "Neck", (0.01, 0.0, 0.10)),
    ("LeftShoulder", "Spine1", (0.0, 0.03, 0.20)),
    ("LeftArm", "LeftShoulder", (0.0, 0.15, 0.0)),
    ("LeftForeArm", "LeftArm", (0.0, 0.0, -0.30)),
    ("LeftHand", "LeftForeArm", (0.0, 0.0, -0.26)),
    ("LeftFingers", "LeftHand", (0.0, 0.0, -0.09)),
    ("LeftThumb", "LeftHand", (0.025, 0.0, -0.03)),
    ("RightShoulder", "Spine1", (0.0, -0.03, 0.20)),
    ("RightArm", "RightShoulder", (0.0, -0.15, 0.0)),
    ("RightForeArm", "RightArm", (0.0, 0.0, -0.30)),
    ("RightHand", "RightForeArm", (0.0, 0.0, -0.26)),
    ("RightFingers", "RightHand", (0.0, 0.0, -0.09)),
    ("RightThumb", "RightHand", (0.025, 0.0, -0.03)),
]

_END_SITES: dict[str, tuple[float, float, float]] = {
    "LeftToeBase": (0.05, 0.0, 0.0),
    "RightToeBase": (0.05, 0.0, 0.0),
    "Head": (0.02, 0.0, 0.14),
    "LeftFingers": (0.0, 0.0, -0.08),
    "RightFingers": (0.0, 0.0, -0.08),
    "LeftThumb": (0.04, 0.0, 0.0),
    "RightThumb": (0.04, 0.0, 0.0),
}

JOINT_NAMES: list[str] = [b[0] for b in _BONES]
JOINT_INDEX: dict[str, int] = {n: i for i, n in enumerate(JOINT_NAMES)}
PARENTS: np.ndarray = np.array([-1 if p is None else JOINT_INDEX[p] for _, p, _ in _BONES])
OFFSETS: np.ndarray = np.array([o for _, _, o in _BONES], dtype=float)
END_SITES: dict[int, np.ndarray] = {JOINT_INDEX[k]: np.array(v) for k, v in _END_SITES.items()}

ANKLE_HEIGHT = 0.08  # ankle joint above the sole, m
THIGH = 0.43
SHANK = 0.42
HIP_DROP = 0.06  # hip joints below the Hips root joint
#: Root (Hips) height when standing with straight legs.
STANDING_ROOT_HEIGHT = ANKLE_HEIGHT + SHANK + THIGH + HIP_DROP

#: Joint limits in degrees per local axis ("x", "y", "z") for the left side and the midline; the right side
#: mirrors x and z (`limits` does that). Signs follow the module docstring (e.g. hip flexion is negative y).
_LEFT_LIMITS: dict[str, dict[str, tuple[float, float]]] = {
    "Spine": {"x": (-20, 20), "y": (-20, 45), "z": (-30, 30)},
    "Spine1": {"x": (-15, 15), "y": (-15, 30), "z": (-25, 25)},
    "Neck": {"x": (-30, 30), "y": (-40, 50), "z": (-50, 50)},
    "Head": {"x": (-20, 20), "y": (-30, 30), "z": (-30, 30)},
    "LeftShoulder": {"x": (-10, 30), "z": (-20, 20)},
    "LeftArm": {"x": (-30, 170), "y": (-170, 50), "z": (-80, 80)},
    "LeftForeArm": {"y": (-145, 0), "z": (-80, 80)},
    "LeftHand": {"x": (-25, 25), "y": (-70, 70)},
    "LeftUpLeg": {"x": (-30, 45), "y": (-120, 30), "z": (-40, 40)},
    "LeftLeg": {"y": (0, 140)},
    "LeftFoot": {"x": (-25, 25), "y": (-20, 50)},
    "LeftToeBase": {"y": (-60, 20)},
}


def limits() -> dict[str, dict[str, tuple[float, float]]]:
    """Joint limits (degrees) for every limited joint of the rig, both sides."""
    out = {k: dict(v) for k, v in _LEFT_LIMITS.items()}
    for name, lim in _LEFT_LIMITS.items():
        if name.startswith("Left"):
            right = {}
            for axis, (lo, hi) in lim.items():
                right[axis] = (-hi, -lo) if axis in ("x", "z") else (lo, hi)
            out["Right" + name[4:]] = right
    return out


LIMITS: dict[str, dict[str, tuple[float, float]]] = limits()
