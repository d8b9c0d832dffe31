"""Small, geometrically consistent PedRec datasets for tests, examples and smoke runs.

The records are not rendered people: each frame is a plain image with one coloured dot per joint,
but every label obeys the format's invariants (projection, hip-relative joints, orientation angles),
so readers, validators, statistics and training can be exercised without a renderer.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pedrec.dataset.imageio import encode_image
from pedrec.dataset.writer import ShardWriter, write_manifest
from pedrec.geometry import direction_to_angles, intrinsics_from_fovy, project, rotation_about_y
from pedrec.skeleton import JOINT_COLORS, JOINT_INDEX, NUM_JOINTS

# A standing person facing the camera (-z), hip-relative mm; their left side is at +x (image right).
_CANONICAL = {
    "nose": (0, 650, -110), "left_eye": (35, 685, -90), "right_eye": (-35, 685, -90),
    "left_ear": (75, 665, -10), "right_ear": (-75, 665, -10),
    "left_shoulder": (190, 480, 0), "right_shoulder": (-190, 480, 0),
    "left_elbow": (230, 200, 10), "right_elbow": (-230, 200, 10),
    "left_wrist": (250, -50, -20), "right_wrist": (-250, -50, -20),
    "left_hip": (100, 0, 0), "right_hip": (-100, 0, 0),
    "left_knee": (110, -450, -20), "right_knee": (-110, -450, -20),
    "left_ankle": (110, -880, 10), "right_ankle": (-110, -880, 10),
    "hip_center": (0, 0, 0), "spine_center": (0, 260, 0), "neck": (0, 520, 0),
    "head_lower": (0, 580, -10), "head_upper": (0, 780, -10),
    "left_foot_end": (115, -930, -150), "right_foot_end": (-115, -930, -150),
    "left_hand_end": (255, -220, -20), "right_hand_end": (-255, -220, -20),
}
CANONICAL_POSE_MM: np.ndarray = np.array([_CANONICAL[n] for n in sorted(_CANONICAL, key=JOINT_INDEX.get)], float)
CANONICAL_FORWARD: np.ndarray = np.array([0.0, 0.0, -1.0])  # facing the camera: phi 270


def make_record(yaw_deg: float, position_mm: np.ndarray, K: np.ndarray, width: int, height: int,
                head_yaw_deg: float = 0.0, head_pitch_deg: float = 0.0) -> dict:
    """Person fields for the canonical pose turned by `yaw_deg` (adds to phi) standing at `position_mm`."""
    R = rotation_about_y(yaw_deg)
    rel = CANONICAL_POSE_MM @ R.T
    cam = rel + np.asarray(position_mm, float)
    uv = project(cam, K)
    body_dir = R @ CANONICAL_FORWARD
    p = np.radians(head_pitch_deg)
    head_local = np.array([0.0, -np.sin(p), -np.cos(p)])  # pitch > 0 looks down
    head_dir = rotation_about_y(yaw_deg + head_yaw_deg) @ head_local
    in_frame = (uv[:, 0] >= 0) & (uv[:, 0] < width) & (uv[:, 1] >= 0) & (uv[:, 1] < height) & (cam[:, 2] > 0)
    lo, hi = uv.min(axis=0), uv.max(axis=0)
    box_full = np.array([lo[0], lo[1], hi[0] - lo[0], hi[1] - lo[1]])
    vlo, vhi = np.clip(lo, 0, [width, height]), np.clip(hi, 0, [width, height])
    box = np.array([vlo[0], vlo[1], vhi[0] - vlo[0], vhi[1] - vlo[1]])
    return {
        "bbox": box, "bbox_full": box_full, "joints_2d": uv, "joints_3d_cam": cam, "joints_3d": rel,
        "joint_in_frame": in_frame, "joint_occluded": np.zeros(NUM_JOINTS, bool),
        "joint_self_occluded": np.zeros(NUM_JOINTS, bool), "joint_supported": np.ones(NUM_JOINTS, bool),
        "body_dir": body_dir, "head_dir": head_dir,
        "body_orientation": direction_to_angles(body_dir), "head_orientation": direction_to_angles(head_dir),
        "env_position": cam[JOINT_INDEX["hip_center"]],
    }


def draw_joints(width: int, height: int, joints_2d: np.ndarray, background: int = 40) -> np.ndarray:
    """An RGB image with one filled dot per joint in the joint's colour; joints_2d is (..., 26, 2)."""
    import cv2

    img = np.full((height, width, 3), background, np.uint8)
    pts = np.asarray(joints_2d).reshape(-1, NUM_JOINTS, 2)
    colors = JOINT_COLORS * len(pts)
    for (u, v), color in zip(pts.reshape(-1, 2), colors, strict=True):
        if np.isfinite(u) and np.isfinite(v):
            cv2.circle(img, (int(u), int(v)), 2, tuple(int(c) for c in color), -1)
    return img


def make_dataset(
    root: str | os.PathLike,
    *,
    frames: int = 8,
    persons_per_frame: int = 2,
    shards: int = 2,
    width: int = 160,
    height: int = 120,
    seed: int = 0,
    yaws: np.ndarray | None = None,
    distances_mm: tuple[float, float] = (3000.0, 9000.0),
    actions: tuple[str, ...] = ("walk", "stand"),
) -> Path:
    """Write a small consistent dataset to `root` and return its path.

    `yaws` (optional) gives the body yaw of each record in order; otherwise yaws are random.
    """
    rng = np.random.default_rng(seed)
    root = Path(root)
    K = intrinsics_from_fovy(width, height, 60.0)
    cam_to_world = np.eye(4)
    cam_to_world[:3, :3] = _camera_rotation()
    cam_to_world[:3, 3] = [0, 0, 1500]
    record = 0
    per_shard = int(np.ceil(frames / shards))
    for s in range(shards):
        with ShardWriter(root, s) as w:
            for fi in range(s * per_shard, min(frames, (s + 1) * per_shard)):
                people = []
                for p in range(persons_per_frame):
                    yaw = float(yaws[record]) if yaws is not None else float(rng.uniform(0, 360))
                    dist = rng.uniform(*distances_mm)
                    x = rng.uniform(-0.25, 0.25) * dist
                    people.append((p, make_record(yaw, np.array([x, -500.0, dist]), K, width, height,
                                                  head_yaw_deg=float(rng.uniform(-45, 45)),
                                                  head_pitch_deg=float(rng.uniform(-20, 30)))))
                    record += 1
                img = draw_joints(width, height, np.stack([r["joints_2d"] for _, r in people]))
                frame = w.add_frame(image=encode_image(img), width=width, height=height, K=K,
                                    cam_to_world=cam_to_world, scene_id=s, frame_index=fi)
                for track, r in people:
                    w.add_person(frame=frame, track_id=track, action=track % len(actions), body_id=track,
                                 appearance_id=track, body_height=1750.0, **r)
    write_manifest(root, generator="pedrec.dataset.testing", generator_version="1", config={"seed": seed},
                   seeds={"seed": seed}, render={"backend": "none", "gl_renderer": "none"}, actions=list(actions))
    return root


def _camera_rotation() -> np.ndarray:
    """Camera looking horizontally along world +y, world z up: columns are camera x, y, z in world.

    The PedRec camera frame (x right, y up, z forward) is left-handed, so this has determinant -1.
    """
    return np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
