"""Datasets with known statistics for the `simgen stats` tests, written with the PedRec shard writer."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pedrec.dataset.imageio import encode_image
from pedrec.dataset.testing import draw_joints, make_record
from pedrec.dataset.writer import ShardWriter, write_manifest
from pedrec.geometry import direction_to_angles, intrinsics_from_fovy
from pedrec.skeleton import NUM_JOINTS

WIDTH, HEIGHT = 320, 240

# Four records of the constructed dataset, with hand-computable statistics.
BOX_WH = [(30, 40), (60, 80), (90, 120), (120, 160)]  # diagonals 50, 100, 150, 200 px
JOINT_BOX_EXTENT = [(600, 800, 0), (0, 0, 2000), (300, 400, 1200), (1200, 0, 500)]  # diagonals 1000, 2000, 1300, 1300
ENV_POSITION = [(0, 0, 3000), (3000, 0, 4000), (0, 6000, 8000), (0, 0, 2000)]  # distances 3000, 5000, 10000, 2000
BODY_PHI = [5.0, 95.0, 185.0, 275.0]  # four different 10-degree bins
HEAD_PHI = [41.0, 42.0, 43.0, 44.0]  # one bin
BODY_HEIGHT = [1600.0, 1700.0, 1800.0, 1900.0]


def _frame(w: ShardWriter, joints_2d: np.ndarray, K: np.ndarray, index: int) -> int:
    img = draw_joints(WIDTH, HEIGHT, joints_2d)
    return w.add_frame(
        image=encode_image(img),
        width=WIDTH,
        height=HEIGHT,
        K=K,
        cam_to_world=np.eye(4),
        scene_id=0,
        frame_index=index,
    )


def write_constructed(root: Path) -> Path:
    """One frame with four persons whose boxes, 3D joints, positions and flags are set by hand."""
    K = intrinsics_from_fovy(WIDTH, HEIGHT, 60.0)
    with ShardWriter(root, 0) as w:
        base = [make_record(0.0, np.array([0.0, 0.0, 4000.0]), K, WIDTH, HEIGHT) for _ in range(4)]
        frame = _frame(w, np.stack([b["joints_2d"] for b in base]), K, 0)
        for i, rec in enumerate(base):
            joints = np.zeros((NUM_JOINTS, 3))
            joints[1] = JOINT_BOX_EXTENT[i]  # the box spans the origin and this joint
            supported = np.ones(NUM_JOINTS, bool)
            if i == 3:
                joints[5] = (5000.0, 0.0, 0.0)  # would widen the box, but is not supported
                supported[5] = False
            occluded = np.zeros(NUM_JOINTS, bool)
            self_occ = np.zeros(NUM_JOINTS, bool)
            in_frame = np.ones(NUM_JOINTS, bool)
            if i == 0:
                occluded[0] = True
            elif i == 1:
                self_occ[0] = True
            elif i == 2:
                in_frame[0] = False
            rec.update(
                bbox=np.array([10.0, 10.0, *BOX_WH[i]]),
                joints_3d=joints,
                env_position=np.array(ENV_POSITION[i], float),
                body_orientation=np.array([90.0, BODY_PHI[i]]),
                head_orientation=np.array([80.0 + 10 * i, HEAD_PHI[i]]),
                joint_supported=supported,
                joint_occluded=occluded,
                joint_self_occluded=self_occ,
                joint_in_frame=in_frame,
            )
            w.add_person(
                frame=frame, track_id=i, action=i // 2, body_id=i, appearance_id=i, body_height=BODY_HEIGHT[i], **rec
            )
    write_manifest(
        root, generator="tests.constructed", generator_version="1", config={}, seeds={}, actions=["walk", "stand"]
    )
    return root


# Circle walkers: (centre x, centre z, radius) mm in the camera frame, direction (+1 ccw, -1 cw), start angle.
WALKERS = [(-2500.0, 11000.0, 2000.0, 1, 0.0), (2500.0, 12000.0, 1500.0, -1, 100.0), (0.0, 16000.0, 2500.0, 1, 230.0)]
HIP_HEIGHT = -500.0  # hip y in the camera frame (camera above the hips)


def write_circle(root: Path, frames: int = 120) -> Path:
    """Actors walking one lap each on circles at uniform speed, seen from a fixed camera.

    Body orientation is the walking direction: the tangent of the circle at the actor's position.
    """
    K = intrinsics_from_fovy(WIDTH, HEIGHT, 60.0)
    t = np.arange(frames) / frames  # one lap over the clip, uniform speed
    with ShardWriter(root, 0) as w:
        for f in range(frames):
            records = []
            for cx, cz, r, direction, start in WALKERS:
                a = np.radians(start) + direction * 2 * np.pi * t[f]
                pos = np.array([cx + r * np.cos(a), HIP_HEIGHT, cz + r * np.sin(a)])
                tangent = direction * np.array([-np.sin(a), 0.0, np.cos(a)])
                phi = direction_to_angles(tangent)[1]
                # the canonical test pose faces phi 270; its yaw adds to phi
                rec = make_record(phi - 270.0, pos, K, WIDTH, HEIGHT, head_yaw_deg=20.0 * np.sin(a))
                records.append(rec)
            frame = _frame(w, np.stack([r["joints_2d"] for r in records]), K, f)
            for i, rec in enumerate(records):
                w.add_person(frame=frame, track_id=i, action=0, body_id=i, appearance_id=i, body_height=1750.0, **rec)
    write_manifest(
        root, generator="tests.circle", generator_version="1", config={"frames": frames}, seeds={}, actions=["walk"]
    )
    return root


@pytest.fixture(scope="session")
def constructed_dataset(tmp_path_factory) -> Path:
    """The four-record dataset with hand-set statistics (see the constants above)."""
    return write_constructed(tmp_path_factory.mktemp("constructed") / "known")


@pytest.fixture(scope="session")
def circle_dataset(tmp_path_factory) -> Path:
    """Three actors walking one lap each on circles (120 frames, 360 records)."""
    return write_circle(tmp_path_factory.mktemp("circle") / "circle")
