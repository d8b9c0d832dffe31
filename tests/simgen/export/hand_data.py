"""A dataset for the export and show tests: hand-placed persons with hidden and out-of-frame joints, an
off-centre principal point, a moving rotated camera, a PNG scene and a JPEG scene."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pedrec.dataset.imageio import encode_image
from pedrec.dataset.testing import make_record
from pedrec.dataset.writer import ShardWriter, write_manifest
from pedrec.geometry import intrinsics

WIDTH, HEIGHT = 200, 150
K = intrinsics(180.0, 170.0, 90.0, 80.0)
FPS = 12.5
ACTIONS = ["walk", "stand"]
#: scene 0: frame_index per frame (stride 2); track 1 is absent from the third frame
SCENE0_FRAME_INDEX = [0, 2, 4, 6]
SCENE1_ID = 3
BACKGROUND = 90


def cam_to_world(frame: int) -> np.ndarray:
    """Camera looking along world +x (z up), moving 100 mm along +x per frame; rotation determinant -1."""
    m = np.eye(4)
    m[:3, :3] = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])  # columns: cam x, y, z in world
    m[:3, 3] = [1000.0 + 100.0 * frame, 2000.0, 1600.0]
    return m


def person(track: int, frame: int) -> dict:
    """Track 0 faces image-right (phi 0) at the centre; track 1 faces the camera (phi 270) at the left edge."""
    if track == 0:
        r = make_record(90.0, np.array([100.0 * frame, -200.0, 4000.0]), K, WIDTH, HEIGHT, head_yaw_deg=30.0)
        r["joint_occluded"][0] = True  # nose hidden by an object
        r["joint_self_occluded"][1] = True  # left eye hidden by the head
    else:
        r = make_record(0.0, np.array([-1400.0, -300.0, 3000.0 + 50.0 * frame]), K, WIDTH, HEIGHT)
    return r


def build(root: Path) -> Path:
    img = np.full((HEIGHT, WIDTH, 3), BACKGROUND, np.uint8)
    with ShardWriter(root, 0) as w:
        for i, fi in enumerate(SCENE0_FRAME_INDEX):
            f = w.add_frame(
                image=encode_image(img),
                width=WIDTH,
                height=HEIGHT,
                K=K,
                cam_to_world=cam_to_world(i),
                scene_id=0,
                frame_index=fi,
            )
            for track in (0, 1):
                if track == 1 and i == 2:
                    continue
                w.add_person(
                    frame=f,
                    track_id=track,
                    action=track,
                    body_id=track,
                    appearance_id=track,
                    body_height=1750.0,
                    **person(track, i),
                )
    with ShardWriter(root, 1) as w:
        for i in range(2):
            f = w.add_frame(
                image=encode_image(img, "jpg"),
                width=WIDTH,
                height=HEIGHT,
                K=K,
                cam_to_world=cam_to_world(i),
                scene_id=SCENE1_ID,
                frame_index=i,
            )
            w.add_person(frame=f, track_id=0, action=0, body_id=0, appearance_id=0, body_height=1700.0, **person(0, i))
    write_manifest(
        root,
        generator="tests",
        generator_version="1",
        config={"fps": FPS},
        seeds={},
        render={"backend": "none", "gl_renderer": "none"},
        actions=ACTIONS,
    )
    return root
