"""Camera poses and intrinsics: MuJoCo's camera frame <-> the PedRec camera frame (pedrec.geometry).

MuJoCo cameras look along their -z axis with +y up; the PedRec camera frame is x right, y up, z forward,
i.e. MuJoCo's with z negated (pedrec.geometry.MUJOCO_CAM_TO_PEDREC). World units are metres in MuJoCo and
millimetres in datasets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedrec.geometry import MUJOCO_CAM_TO_PEDREC, intrinsics_from_fovy

M_TO_MM = 1000.0


@dataclass(frozen=True)
class CameraPose:
    """A camera in the world: position (m) and MuJoCo camera rotation (columns: x right, y up, z back)."""

    position: np.ndarray  # (3,) metres
    xmat: np.ndarray  # (3, 3)
    fovy: float  # vertical field of view, degrees
    width: int
    height: int

    @property
    def K(self) -> np.ndarray:
        return intrinsics_from_fovy(self.width, self.height, self.fovy)

    def world_to_cam_mm(self, points_world_m: np.ndarray) -> np.ndarray:
        """World points (..., 3) in metres -> PedRec camera-frame points in millimetres."""
        p = np.asarray(points_world_m, dtype=np.float64) - self.position
        return p @ (self.xmat @ MUJOCO_CAM_TO_PEDREC * M_TO_MM)  # one product: full boxes project ~15k vertices

    def direction_to_cam(self, dirs_world: np.ndarray) -> np.ndarray:
        """World direction vectors (..., 3) -> PedRec camera-frame directions."""
        return (np.asarray(dirs_world, dtype=np.float64) @ self.xmat) @ MUJOCO_CAM_TO_PEDREC

    def cam_to_world_mm(self) -> np.ndarray:
        """4x4 transform from the PedRec camera frame (mm) to the world (mm); rotation det -1."""
        T = np.eye(4)
        T[:3, :3] = self.xmat @ MUJOCO_CAM_TO_PEDREC
        T[:3, 3] = self.position * M_TO_MM
        return T


def look_at(position: np.ndarray, target: np.ndarray, up: np.ndarray = (0.0, 0.0, 1.0)) -> np.ndarray:
    """MuJoCo camera rotation (3x3, columns x right, y up, z back) looking from `position` at `target`."""
    forward = np.asarray(target, float) - np.asarray(position, float)
    n = np.linalg.norm(forward)
    if n < 1e-9:
        raise ValueError("look_at: camera position equals target")
    forward /= n
    right = np.cross(forward, np.asarray(up, float))
    if np.linalg.norm(right) < 1e-9:
        raise ValueError("look_at: viewing direction is parallel to the up vector")
    right /= np.linalg.norm(right)
    cam_up = np.cross(right, forward)
    return np.stack([right, cam_up, -forward], axis=1)


def xmat_to_quat(xmat: np.ndarray) -> np.ndarray:
    """Rotation matrix -> MuJoCo quaternion (w, x, y, z)."""
    from scipy.spatial.transform import Rotation

    x, y, z, w = Rotation.from_matrix(np.asarray(xmat, float)).as_quat()
    return np.array([w, x, y, z])
