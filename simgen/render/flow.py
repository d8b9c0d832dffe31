"""Image motion of every pixel of a frame (px/s), for motion blur from the actual motion of the scene.

Bodies: every geom and every skin of every actor moves with the central difference of its world position between
the episode's neighbouring frames, projected through the frame's camera (so limbs that swing blur more than the
torso); a skin's position is the mean of its bones' bodies weighted by how much of the skin each bone moves. A camera
that moves smoothly (a car mount) adds the motion of the static world point seen at each pixel (from the depth map)
between the neighbouring cameras. Computed from the plan's own poses: nothing here changes a label.
"""

from __future__ import annotations

from collections.abc import Callable

import cv2
import mujoco
import numpy as np

from pedrec.geometry import project
from simgen.scene.camera import CameraPose

FAR_M = 400.0  # depth of pixels with nothing drawn


class FlowField:
    def __init__(self, positions: np.ndarray, moving: np.ndarray, plan) -> None:
        self.positions = positions  # (T, ngeom + nskin, 3) world centres of the geoms, then of the skins, m
        self.moving = moving  # (ngeom + nskin,) bool: parts that move (the actors')
        self.plan = plan

    @classmethod
    def for_plan(cls, model: mujoco.MjModel, data: mujoco.MjData, plan, pose: Callable) -> FlowField:
        """Pose every frame once and keep the part positions (the render loop poses each frame again)."""
        T = plan.num_frames
        bodies, weights = _skin_bones(model)
        positions = np.empty((T, model.ngeom + model.nskin, 3))
        for t in range(T):
            pose(model, data, plan, t)
            positions[t, : model.ngeom] = data.geom_xpos
            if model.nskin:
                positions[t, model.ngeom :] = weights @ data.xpos[bodies]
        moving = np.zeros(model.ngeom + model.nskin, bool)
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
        """(H, W, 2) image velocity in px/s of frame `t` given its part map (geom id, or ngeom + skin id; -1: none;
        :func:`simgen.labels.labeler.owner_maps`) and depth map (m)."""
        t0, t1, dt = self._span(t)
        if dt <= 0:
            return np.zeros(geom_map.shape + (2,), np.float32)
        cam = self.plan.cameras[t]
        flow = None
        if self.plan.camera_continuous:
            flow = _camera_flow(cam, self.plan.cameras[t0], self.plan.cameras[t1], depth, dt)
        g = np.flatnonzero(self.moving)
        if g.size:
            uv0 = _project(cam, self.positions[t0, g])
            uv1 = _project(cam, self.positions[t1, g])
            lut = np.zeros((self.positions.shape[1] + 1, 2), np.float32)  # indexed by part id + 1
            lut[g + 1] = np.nan_to_num((uv1 - uv0) / dt)
            bodies = np.take(lut, geom_map + 1, axis=0)  # (much faster than fancy indexing)
            flow = bodies if flow is None else cv2.add(flow, bodies)
        return flow if flow is not None else np.zeros(geom_map.shape + (2,), np.float32)


def _skin_bones(model: mujoco.MjModel) -> tuple[np.ndarray, np.ndarray]:
    """(bone body ids (nbone,), (nskin, nbone) weights): each skin's bones weighted by their share of its vertex
    weights, rows summing to 1."""
    bodies = np.asarray(model.skin_bonebodyid, dtype=np.int64)
    weights = np.zeros((model.nskin, len(bodies)))
    for s in range(model.nskin):
        a, n = int(model.skin_boneadr[s]), int(model.skin_bonenum[s])
        for b in range(a, a + n):
            va, vn = int(model.skin_bonevertadr[b]), int(model.skin_bonevertnum[b])
            weights[s, b] = float(np.sum(model.skin_bonevertweight[va : va + vn]))
        total = weights[s].sum()
        weights[s] = weights[s] / total if total > 0 else 0.0
    return bodies, weights


def _project(cam: CameraPose, world_m: np.ndarray) -> np.ndarray:
    pc = cam.world_to_cam_mm(world_m)
    pc[:, 2] = np.maximum(pc[:, 2], 1.0)
    return project(pc, cam.K)


_RAYS: dict[tuple, np.ndarray] = {}


def _rays(H: int, W: int, K: np.ndarray) -> np.ndarray:
    """(H, W, 3) float32 camera-frame direction of each pixel centre with z = 1 (cached per size and K)."""
    key = (H, W, *np.round(K.ravel(), 9))
    r = _RAYS.get(key)
    if r is None:
        v, u = np.mgrid[0:H, 0:W].astype(np.float64) + 0.5
        y = (K[1, 2] - v) / K[1, 1]
        x = (u - K[0, 2] + K[0, 1] * y) / K[0, 0]
        r = _RAYS[key] = np.ascontiguousarray(np.stack([x, y, np.ones_like(x)], axis=-1).astype(np.float32))
    return r


def _camera_flow(cam: CameraPose, cam0: CameraPose, cam1: CameraPose, depth: np.ndarray, dt: float) -> np.ndarray:
    """Image velocity of the static world seen at each pixel while the camera moves from cam0 to cam1.

    A pixel's camera-frame point p = z * ray is p_k = A_k p + b_k in camera k (A_k = R_k^T R,
    b_k = R_k^T (t - t_k)); with P_k the projection of pedrec.geometry.project as a matrix on homogeneous
    points, (u z_k, v z_k, z_k) = P_k (A_k p + b_k): one 3x4 transform per camera, float32."""
    H, W = depth.shape
    z = np.clip(np.where(depth > 0, depth, FAR_M), 0.05, FAR_M).astype(np.float32) * np.float32(1000.0)  # mm
    p = _rays(H, W, cam.K) * z[..., None]
    T = cam.cam_to_world_mm()
    uv = []
    for ck in (cam0, cam1):
        Tk = ck.cam_to_world_mm()
        A = Tk[:3, :3].T @ T[:3, :3]
        b = Tk[:3, :3].T @ (T[:3, 3] - Tk[:3, 3])
        K = ck.K
        P = np.array([[K[0, 0], -K[0, 1], K[0, 2]], [0.0, -K[1, 1], K[1, 2]], [0.0, 0.0, 1.0]])
        q = cv2.transform(p, np.hstack([P @ A, (P @ b)[:, None]]).astype(np.float32))
        uv.append(q[..., :2] / np.maximum(q[..., 2:], np.float32(1.0)))
    return np.nan_to_num((uv[1] - uv[0]) * np.float32(1.0 / dt))
