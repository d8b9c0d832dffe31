"""Contact sheet of a retargeted trajectory: ~12 offscreen MuJoCo frames from a side-front tracking camera."""

from __future__ import annotations

import math

import numpy as np

from simgen.humanoid.bodies import Body, model_of
from simgen.retarget.trajectory import Trajectory

#: Camera azimuth relative to the mean facing direction: in front of the person, 50 degrees to their left.
CAMERA_SIDE_DEG = 50.0


def _heading_deg(qpos: np.ndarray) -> float:
    """Mean facing direction (degrees from +x towards +y) of the pelvis frames' x axes."""
    w, x, y, z = qpos[:, 3], qpos[:, 4], qpos[:, 5], qpos[:, 6]
    fx = 1 - 2 * (y * y + z * z)
    fy = 2 * (x * y + w * z)
    return math.degrees(math.atan2(float(fy.mean()), float(fx.mean())))


def render_sheet(
    traj: Trajectory,
    body: Body,
    n_frames: int = 12,
    tile: tuple[int, int] = (240, 320),
    cols: int = 4,
    appearance_seed: int = 0,
    camera: str = "track",
) -> np.ndarray:
    """The contact sheet as an (rows * H, cols * W, 3) uint8 RGB image; tile is (width, height) of one frame.

    camera "track" follows the pelvis (pose detail); "fixed" frames the whole path from one place, so the
    walking direction shows.

    MUJOCO_GL must already be set (simgen.render.backend.configure_backend) before this imports mujoco."""
    import cv2
    import mujoco

    from simgen.humanoid.joints import actor_qpos_slice
    from simgen.humanoid.mjcf import add_actor, scene_spec

    if len(traj) == 0:
        raise ValueError("empty trajectory: nothing to preview")
    if camera not in ("track", "fixed"):
        raise ValueError(f"camera must be 'track' or 'fixed', got {camera!r}")
    scene = scene_spec(floor=True)
    look = model_of(body).sample_appearance(appearance_seed, None)  # drawn from the seed alone
    add_actor(scene, body, look, prefix="p0/")
    model = scene.compile()
    data = mujoco.MjData(model)
    sl = actor_qpos_slice(model, "p0/")
    w, h = tile
    pick = np.unique(np.linspace(0, len(traj) - 1, min(n_frames, len(traj))).round().astype(int))
    rows = int(math.ceil(len(pick) / cols))
    sheet = np.full((rows * h, cols * w, 3), 255, np.uint8)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.azimuth = _heading_deg(traj.qpos) + CAMERA_SIDE_DEG + 180.0
    cam.elevation = -12.0
    cam.distance = 1.7 * body.height + 0.6
    xy = traj.qpos[:, :2]
    if camera == "fixed":
        centre = 0.5 * (xy.min(axis=0) + xy.max(axis=0))
        extent = float(np.linalg.norm(xy.max(axis=0) - xy.min(axis=0)))
        cam.distance = max(cam.distance, 1.6 * extent + 2.0)
        cam.lookat[:] = [centre[0], centre[1], 0.5 * body.height]
    renderer = mujoco.Renderer(model, h, w)
    try:
        for k, i in enumerate(pick):
            data.qpos[sl] = traj.qpos[i]
            mujoco.mj_kinematics(model, data)
            if camera == "track":
                cam.lookat[:] = [traj.qpos[i, 0], traj.qpos[i, 1], 0.5 * body.height]
            renderer.update_scene(data, camera=cam)
            img = renderer.render().copy()
            frame = int(traj.frames[i]) if traj.frames is not None else int(i)
            label = f"#{frame}  {traj.times[i]:.2f}s"
            cv2.putText(img, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 2, cv2.LINE_AA)
            cv2.putText(img, label, (6, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
            r, c = divmod(k, cols)
            sheet[r * h : (r + 1) * h, c * w : (c + 1) * w] = img
    finally:
        renderer.close()
    return sheet
