"""Image motion of every pixel of a frame (px/s), for motion blur from the actual motion of the scene.

Bodies: every geom of every actor moves with the central difference of its world position between the episode's
neighbouring frames, projected through the frame's camera (so limbs that swing blur more than the torso). A camera
that moves smoothly (a car mount) adds the motion of the static world point seen at each pixel (from the depth map)
between the neighbouring cameras. Computed from the plan's own poses: nothing here changes a label.
"""

from __future__ import annotations

from collections.abc import Callable

import mujoco
import numpy as np

from pedrec.geometry import project
from simgen.scene.camera import CameraPose

FAR_M = 400.0  # depth of pixels with nothing drawn


class FlowField:
    def __init__(self, positions: np.ndarray, moving: np.ndarray, plan) -> None:
        self.positions = positions  # (T, ngeom, 3) world geom centres, m
        self.moving = moving  # (ngeom,) bool: geoms that belong to actors
        self.plan = plan

    @classmethod
    def for_plan(cls, model: mujoco.MjModel, data: mujoco.MjData, plan, pose: Callable) -> FlowField:
        """Pose every frame once and keep the geom positions (the render loop poses each frame again)."""
        T = plan.num_frames
        positions = np.empty((T, model.ngeom, 3))
        for t in range(T):
            pose(model, data, plan, t)
            positions[t] = data.geom_xpos
        moving = np.zeros(model.ngeom, bool)
        moving[np.any(np.abs(positions - positions[:1]) > 1e-9, axis=(0, 2))] = True
        return cls(positions, moving, plan)

    def _span(self, t: int) -> tuple[int, int, float]:
        plan = self.plan
        T = plan.num_frames
        t0, t1 = max(t - 1, 0), min(t + 1, T - 1)
        idx = plan.frame_indices or list(range(T))
        dt = (idx[t1] - idx[t0]) * plan.frame_dt
        return t0, t1, float(dt)

    def frame(self, t: int, geom_map: np.ndarray, depth: np.ndarray) -> np.ndarray:
        """(H, W, 2) image velocity in px/s of frame `t` given its geom-id map and depth map (m)."""
        t0, t1, dt = self._span(t)
        H, W = geom_map.shape
        flow = np.zeros((H, W, 2), np.float32)
        if dt <= 0:
            return flow
        cam = self.plan.cameras[t]
        g = np.flatnonzero(self.moving)
        if g.size:
            uv0 = _project(cam, self.positions[t0, g])
            uv1 = _project(cam, self.positions[t1, g])
            lut = np.zeros((geom_map.max(initial=-1) + 2, 2), np.float32)
            vel = np.nan_to_num((uv1 - uv0) / dt).astype(np.float32)
            keep = g < lut.shape[0] - 1
            lut[g[keep] + 1] = vel[keep]
            flow += lut[np.clip(geom_map, -1, lut.shape[0] - 2) + 1]
        if self.plan.camera_continuous:
            flow += _camera_flow(cam, self.plan.cameras[t0], self.plan.cameras[t1], depth, dt)
        return flow


def _project(cam: CameraPose, world_m: np.ndarray) -> np.ndarray:
    pc = cam.world_to_cam_mm(world_m)
    pc[:, 2] = np.maximum(pc[:, 2], 1.0)
    return project(pc, cam.K)


def _camera_flow(cam: CameraPose, cam0: CameraPose, cam1: CameraPose, depth: np.ndarray, dt: float) -> np.ndarray:
    """Image velocity of the static world seen at each pixel while the camera moves from cam0 to cam1."""
    H, W = depth.shape
    K = cam.K
    v, u = np.mgrid[0:H, 0:W].astype(np.float64)
    u += 0.5
    v += 0.5
    z = np.clip(np.where(depth > 0, depth, FAR_M), 0.05, FAR_M).astype(np.float64) * 1000.0  # mm
    pc = np.stack([(u - K[0, 2]) * z / K[0, 0], (K[1, 2] - v) * z / K[1, 1], z], axis=-1).reshape(-1, 3)
    T = cam.cam_to_world_mm()
    world_m = (pc @ T[:3, :3].T + T[:3, 3]) / 1000.0
    uv0 = _project(cam0, world_m)
    uv1 = _project(cam1, world_m)
    return np.nan_to_num((uv1 - uv0) / dt).reshape(H, W, 2).astype(np.float32)
