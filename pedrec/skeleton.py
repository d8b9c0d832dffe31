"""The PedRec 26-joint skeleton: joint names, limbs, left/right pairs, dataset mappings, colours.

This is the single definition of the skeleton used by every part of the toolkit (simgen labels,
dataset readers, network heads, metrics, drawing). Torch- and mujoco-free.
"""

from __future__ import annotations

import numpy as np

JOINT_NAMES: tuple[str, ...] = (
    "nose",
    "left_eye",
    "right_eye",
    "left_ear",
    "right_ear",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
    "left_hip",
    "right_hip",
    "left_knee",
    "right_knee",
    "left_ankle",
    "right_ankle",
    "hip_center",
    "spine_center",
    "neck",
    "head_lower",
    "head_upper",
    "left_foot_end",
    "right_foot_end",
    "left_hand_end",
    "right_hand_end",
)
NUM_JOINTS: int = len(JOINT_NAMES)
JOINT_INDEX: dict[str, int] = {name: i for i, name in enumerate(JOINT_NAMES)}
ROOT_JOINT: int = JOINT_INDEX["hip_center"]


def joint_index(name: str) -> int:
    """Index of a PedRec joint by name; raises KeyError naming the unknown joint."""
    try:
        return JOINT_INDEX[name]
    except KeyError:
        raise KeyError(f"unknown PedRec joint name {name!r}; known: {', '.join(JOINT_NAMES)}") from None


def _pairs(names: list[tuple[str, str]]) -> tuple[tuple[int, int], ...]:
    return tuple((JOINT_INDEX[a], JOINT_INDEX[b]) for a, b in names)


LIMBS: tuple[tuple[int, int], ...] = _pairs(
    [
        ("right_shoulder", "right_elbow"),
        ("right_elbow", "right_wrist"),
        ("left_shoulder", "left_elbow"),
        ("left_elbow", "left_wrist"),
        ("right_hip", "right_knee"),
        ("right_knee", "right_ankle"),
        ("left_hip", "left_knee"),
        ("left_knee", "left_ankle"),
        ("nose", "right_eye"),
        ("right_eye", "right_ear"),
        ("nose", "left_eye"),
        ("left_eye", "left_ear"),
        ("hip_center", "left_hip"),
        ("hip_center", "right_hip"),
        ("hip_center", "spine_center"),
        ("spine_center", "neck"),
        ("neck", "head_lower"),
        ("head_lower", "head_upper"),
        ("neck", "left_shoulder"),
        ("neck", "right_shoulder"),
        ("head_lower", "nose"),
        ("left_ankle", "left_foot_end"),
        ("right_ankle", "right_foot_end"),
        ("left_wrist", "left_hand_end"),
        ("right_wrist", "right_hand_end"),
    ]
)

#: Left/right joint pairs swapped by a horizontal flip.
FLIP_PAIRS: tuple[tuple[int, int], ...] = (
    (1, 2),
    (3, 4),
    (5, 6),
    (7, 8),
    (9, 10),
    (11, 12),
    (13, 14),
    (15, 16),
    (22, 23),
    (24, 25),
)


def _flip_permutation() -> np.ndarray:
    perm = np.arange(NUM_JOINTS)
    for a, b in FLIP_PAIRS:
        perm[a], perm[b] = b, a
    return perm


#: ``joints[FLIP_PERMUTATION]`` swaps every left joint with its right twin.
FLIP_PERMUTATION: np.ndarray = _flip_permutation()
FLIP_PERMUTATION.setflags(write=False)

# --- dataset mappings -------------------------------------------------------------------------

COCO17_NAMES: tuple[str, ...] = JOINT_NAMES[:17]
#: PedRec index of each COCO-17 keypoint (COCO maps by identity).
COCO17_TO_PEDREC: tuple[int, ...] = tuple(range(17))

#: COCO OKS sigmas (per COCO-17 keypoint), as used by pycocotools.
COCO17_OKS_SIGMAS: np.ndarray = (
    np.array([0.26, 0.25, 0.25, 0.35, 0.35, 0.79, 0.79, 0.72, 0.72, 0.62, 0.62, 1.07, 1.07, 0.87, 0.87, 0.89, 0.89])
    / 10.0
)
COCO17_OKS_SIGMAS.setflags(write=False)

#: PedRec index of each H36M-17 evaluation joint, in H36M-17 order.
H36M17_TO_PEDREC: tuple[int, ...] = tuple(
    JOINT_INDEX[n]
    for n in (
        "hip_center",
        "right_hip",
        "right_knee",
        "right_ankle",
        "left_hip",
        "left_knee",
        "left_ankle",
        "spine_center",
        "neck",
        "head_lower",
        "head_upper",
        "left_shoulder",
        "left_elbow",
        "left_wrist",
        "right_shoulder",
        "right_elbow",
        "right_wrist",
    )
)
H36M17_PARENTS: tuple[int, ...] = (-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 9, 8, 11, 12, 8, 14, 15)

#: H36M-32 source index for each PedRec joint that H36M provides (face joints 0-4 are absent).
PEDREC_FROM_H36M32: dict[int, int] = {
    JOINT_INDEX[n]: i
    for n, i in (
        ("left_shoulder", 17),
        ("right_shoulder", 25),
        ("left_elbow", 18),
        ("right_elbow", 26),
        ("left_wrist", 19),
        ("right_wrist", 27),
        ("left_hip", 6),
        ("right_hip", 1),
        ("left_knee", 7),
        ("right_knee", 2),
        ("left_ankle", 8),
        ("right_ankle", 3),
        ("hip_center", 0),
        ("spine_center", 12),
        ("neck", 13),
        ("head_lower", 14),
        ("head_upper", 15),
        ("left_foot_end", 10),
        ("right_foot_end", 5),
        ("left_hand_end", 22),
        ("right_hand_end", 30),
    )
}


def from_coco17(keypoints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """COCO-17 keypoints (..., 17, C) -> PedRec (..., 26, C) plus a (..., 26) mask of mapped joints."""
    keypoints = np.asarray(keypoints)
    out = np.zeros(keypoints.shape[:-2] + (NUM_JOINTS, keypoints.shape[-1]), dtype=keypoints.dtype)
    mask = np.zeros(keypoints.shape[:-2] + (NUM_JOINTS,), dtype=bool)
    out[..., list(COCO17_TO_PEDREC), :] = keypoints
    mask[..., list(COCO17_TO_PEDREC)] = True
    return out, mask


def from_h36m32(joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """H36M-32 joints (..., 32, C) -> PedRec (..., 26, C) plus a (..., 26) mask of mapped joints."""
    joints = np.asarray(joints)
    if joints.shape[-2] != 32:
        raise ValueError(f"expected 32 H36M joints, got shape {joints.shape}")
    out = np.zeros(joints.shape[:-2] + (NUM_JOINTS, joints.shape[-1]), dtype=joints.dtype)
    mask = np.zeros(joints.shape[:-2] + (NUM_JOINTS,), dtype=bool)
    dst = list(PEDREC_FROM_H36M32.keys())
    src = list(PEDREC_FROM_H36M32.values())
    out[..., dst, :] = joints[..., src, :]
    mask[..., dst] = True
    return out, mask


#: BlazePose's 33 body landmarks (MediaPipe Pose order), by name.
BLAZEPOSE33: tuple[str, ...] = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye", "right_eye_outer",
    "left_ear", "right_ear", "mouth_left", "mouth_right", "left_shoulder", "right_shoulder", "left_elbow",
    "right_elbow", "left_wrist", "right_wrist", "left_pinky", "right_pinky", "left_index", "right_index",
    "left_thumb", "right_thumb", "left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle",
    "left_heel", "right_heel", "left_foot_index", "right_foot_index",
)

#: PedRec joint -> the BlazePose landmarks whose mean stands in for it. COCO-17 joints have a landmark of their own;
#: the hip centre, neck and spine centre are means of hips and shoulders; the foot and hand ends are the foot
#: index and index finger. The head joints have no counterpart: head_lower is the mouth's centre, head_upper the
#: eyes' centre mirrored about the mouth's (the crown, roughly): an approximation, good for drawing and as a prior.
PEDREC_FROM_BLAZEPOSE33: dict[str, tuple[tuple[str, float], ...]] = {
    **{name: ((name, 1.0),) for name in JOINT_NAMES[:17]},
    "hip_center": (("left_hip", 0.5), ("right_hip", 0.5)),
    "spine_center": (("left_hip", 0.25), ("right_hip", 0.25), ("left_shoulder", 0.25), ("right_shoulder", 0.25)),
    "neck": (("left_shoulder", 0.5), ("right_shoulder", 0.5)),
    "head_lower": (("mouth_left", 0.5), ("mouth_right", 0.5)),
    "head_upper": (("left_eye", 1.0), ("right_eye", 1.0), ("mouth_left", -0.5), ("mouth_right", -0.5)),
    "left_foot_end": (("left_foot_index", 1.0),),
    "right_foot_end": (("right_foot_index", 1.0),),
    "left_hand_end": (("left_index", 1.0),),
    "right_hand_end": (("right_index", 1.0),),
}


def blazepose33_matrix() -> np.ndarray:
    """(26, 33) weights: PedRec joints = matrix @ BlazePose landmarks (rows sum to 1)."""
    m = np.zeros((NUM_JOINTS, len(BLAZEPOSE33)))
    for name, terms in PEDREC_FROM_BLAZEPOSE33.items():
        for landmark, weight in terms:
            m[JOINT_INDEX[name], BLAZEPOSE33.index(landmark)] += weight
    return m


def from_blazepose33(landmarks: np.ndarray) -> np.ndarray:
    """BlazePose landmarks (..., 33, C) -> PedRec joints (..., 26, C) (:data:`PEDREC_FROM_BLAZEPOSE33`)."""
    return np.einsum("jl,...lc->...jc", blazepose33_matrix(), np.asarray(landmarks, dtype=np.float64))


def to_h36m17(joints: np.ndarray) -> np.ndarray:
    """PedRec joints (..., 26, C) -> the 17 H36M evaluation joints (..., 17, C)."""
    return np.asarray(joints)[..., list(H36M17_TO_PEDREC), :]


# --- drawing ----------------------------------------------------------------------------------


def _side(name: str) -> str:
    if name.startswith("left_"):
        return "left"
    if name.startswith("right_"):
        return "right"
    return "center"


SIDE_COLORS: dict[str, tuple[int, int, int]] = {
    "left": (0, 200, 255),  # RGB
    "right": (255, 80, 40),
    "center": (80, 255, 80),
}

#: RGB colour per joint (left cyan, right orange, centre green).
JOINT_COLORS: tuple[tuple[int, int, int], ...] = tuple(SIDE_COLORS[_side(n)] for n in JOINT_NAMES)


def _limb_color(a: int, b: int) -> tuple[int, int, int]:
    sides = {_side(JOINT_NAMES[a]), _side(JOINT_NAMES[b])} - {"center"}
    return SIDE_COLORS[sides.pop()] if sides else SIDE_COLORS["center"]


#: RGB colour per limb, same order as LIMBS.
LIMB_COLORS: tuple[tuple[int, int, int], ...] = tuple(_limb_color(a, b) for a, b in LIMBS)
