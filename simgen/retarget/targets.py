"""Source clip -> IK targets for one humanoid: scaled joint positions and pelvis/torso/head frames.

Bone-length scaling: the whole source skeleton is first scaled by humanoid leg length / source leg length (root
translation included), then every mapped bone is re-lengthened to the humanoid's: a limb or spine point sits at its
parent's target plus the source bone *direction* times the humanoid bone *length*; the hips hang from the pelvis
frame and the shoulders from the torso frame at the humanoid's own offsets. The result is the source pose on the
humanoid's proportions, so joint errors against it measure pose, not size.

Source frames: a frame joint's rotation change from the rig's rest pose (``G(t) G_rest^T``) applied to the rest body
frame B0 = (forward, left, up), with up = the world's up axis, left = the horizontal rest axis from the right to the
left hip joint and forward = left x up. So a frame faces where the rest pose's body faced, carried along by the
pelvis, torso or head joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedrec.skeleton import JOINT_NAMES
from simgen.mocap.clip import Clip
from simgen.retarget.mapping import OPTIONAL_JOINTS, REQUIRED_JOINTS, ResolvedRig

#: PedRec joint -> parent joint whose target it hangs from along the source bone direction.
CHAIN_PARENT: dict[str, str] = {
    "left_knee": "left_hip",
    "right_knee": "right_hip",
    "left_ankle": "left_knee",
    "right_ankle": "right_knee",
    "left_foot_end": "left_ankle",
    "right_foot_end": "right_ankle",
    "neck": "hip_center",
    "head_lower": "neck",
    "left_elbow": "left_shoulder",
    "right_elbow": "right_shoulder",
    "left_wrist": "left_elbow",
    "right_wrist": "right_elbow",
    "left_hand_end": "left_wrist",
    "right_hand_end": "right_wrist",
}
#: PedRec joint -> (parent joint, frame) for points fixed in a body frame at the humanoid's rest offset.
RIGID_PARENT: dict[str, tuple[str, str]] = {
    "left_hip": ("hip_center", "pelvis"),
    "right_hip": ("hip_center", "pelvis"),
    "left_shoulder": ("neck", "torso"),
    "right_shoulder": ("neck", "torso"),
}
#: Evaluation order: the rig maps' joints, which list every parent before its children.
TARGET_ORDER: tuple[str, ...] = REQUIRED_JOINTS + OPTIONAL_JOINTS


@dataclass(frozen=True)
class HumanoidRest:
    """Rest-pose facts of one humanoid: PedRec site positions (26, 3) with the pelvis at the origin, unrotated."""

    sites: np.ndarray

    def point(self, joint: str) -> np.ndarray:
        return self.sites[JOINT_NAMES.index(joint)]

    def length(self, a: str, b: str) -> float:
        return float(np.linalg.norm(self.point(b) - self.point(a)))

    @property
    def leg_length(self) -> float:
        return 0.5 * sum(
            self.length(f"{s}_hip", f"{s}_knee") + self.length(f"{s}_knee", f"{s}_ankle") for s in ("left", "right")
        )


@dataclass
class SourceTargets:
    """Targets for T frames: ``positions`` PedRec joint -> (T, 3) metres (bone-length scaled), ``frames`` name ->
    (T, 3, 3) rotation (columns forward, left, up), ``uniform`` the mapped joints after the uniform scale only,
    ``scale`` that uniform factor."""

    positions: dict[str, np.ndarray]
    frames: dict[str, np.ndarray]
    uniform: dict[str, np.ndarray]
    scale: float


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.maximum(n, 1e-9)


def rest_body_frame(clip: Clip, rig: ResolvedRig) -> np.ndarray:
    """B0: the rig's rest-pose body frame (columns forward, left, up) in the Z-up clip's world."""
    rest = rig.positions(_rest_fk(clip), clip)
    left = rest["left_hip"][0] - rest["right_hip"][0]
    left[2] = 0.0
    if np.linalg.norm(left) < 1e-6:
        raise ValueError(f"clip {clip.name!r}: the rest pose's hip joints coincide; cannot define the body frame")
    left = left / np.linalg.norm(left)
    up = np.array([0.0, 0.0, 1.0])
    return np.stack([np.cross(left, up), left, up], axis=1)


def _rest_fk(clip: Clip):
    rest = clip[0:1]
    rest.rotations[:] = np.array([1.0, 0.0, 0.0, 0.0])
    rest.root_translation[:] = 0.0
    if rest.joint_translations is not None:
        rest.joint_translations = None
    return rest.forward_kinematics()


def source_targets(clip: Clip, rig: ResolvedRig, human: HumanoidRest, frames: np.ndarray) -> SourceTargets:
    """Targets for the clip frames ``frames`` (indices); ``clip`` must be Z-up (``Clip.to_z_up``)."""
    if clip.up_axis != "z":
        raise ValueError("source_targets needs a Z-up clip (call clip.to_z_up())")
    rest_fk = _rest_fk(clip)
    rest = rig.positions(rest_fk, clip)
    src_leg = 0.5 * sum(
        np.linalg.norm(rest[f"{s}_hip"][0] - rest[f"{s}_knee"][0])
        + np.linalg.norm(rest[f"{s}_knee"][0] - rest[f"{s}_ankle"][0])
        for s in ("left", "right")
    )
    if src_leg < 1e-6:
        raise ValueError(f"clip {clip.name!r}: zero leg length in the rest pose; check the rig map")
    scale = human.leg_length / src_leg
    sub = _select(clip, frames)
    fk = sub.forward_kinematics()
    src = {j: scale * p for j, p in rig.positions(fk, sub).items()}
    b0 = rest_body_frame(clip, rig)
    frames_out = {}
    for name, k in rig.frames.items():
        delta = fk.rotations[:, k] @ rest_fk.rotations[0, k].T
        frames_out[name] = delta @ b0
    pos: dict[str, np.ndarray] = {}
    for joint in TARGET_ORDER:
        if joint not in src:
            continue
        if joint == "hip_center":
            pos[joint] = src[joint].copy()
        elif joint in RIGID_PARENT:
            parent, frame = RIGID_PARENT[joint]
            off = human.point(joint) - human.point(parent)
            pos[joint] = pos[parent] + frames_out[frame] @ off
        else:
            parent = CHAIN_PARENT[joint]
            d = _unit(src[joint] - src[parent])
            pos[joint] = pos[parent] + d * human.length(parent, joint)
    return SourceTargets(positions=pos, frames=frames_out, uniform=src, scale=float(scale))


def _select(clip: Clip, frames: np.ndarray) -> Clip:
    from dataclasses import replace

    jt = None if clip.joint_translations is None else clip.joint_translations[frames]
    return replace(
        clip,
        rotations=clip.rotations[frames],
        root_translation=clip.root_translation[frames],
        joint_translations=jt,
    )
