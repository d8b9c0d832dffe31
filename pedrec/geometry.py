"""Coordinate frames and orientation conventions: the one definition of each, used everywhere.

Camera frame (PedRec): x right, y up, z forward (into the scene), millimetres.
Pixel coordinates: origin at the top-left *corner* of the image, x right, y down; the centre of
pixel (row i, column j) is at (j + 0.5, i + 0.5). Intrinsics K follow that convention, so a centred
principal point is (W/2, H/2).

Orientation of body and head: a forward direction vector d in the camera frame written as
spherical angles (ISO 80000-2) with camera-up as the polar axis:
    theta = acos(d_y)               polar angle, 0 = up, 90 = horizontal, 180 = down
    phi   = atan2(d_z, d_x) mod 360 azimuth, 0 = image-right, 90 = away from the camera,
                                    180 = image-left, 270 = towards the camera
All angles are in degrees. Torch- and mujoco-free.
"""

from __future__ import annotations

import numpy as np

from pedrec.skeleton import FLIP_PERMUTATION, JOINT_INDEX, ROOT_JOINT

#: MuJoCo cameras look along -z with +y up; the PedRec camera frame negates z.
MUJOCO_CAM_TO_PEDREC: np.ndarray = np.diag([1.0, 1.0, -1.0])
MUJOCO_CAM_TO_PEDREC.setflags(write=False)

# --- direction <-> angles ---------------------------------------------------------------------


def direction_to_angles(direction: np.ndarray) -> np.ndarray:
    """Forward direction(s) (..., 3) in the camera frame -> (..., 2) [theta, phi] in degrees.

    The input need not be unit length; a zero vector raises ValueError.
    """
    d = np.asarray(direction, dtype=np.float64)
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("direction_to_angles: zero-length direction vector")
    d = d / norm
    theta = np.degrees(np.arccos(np.clip(d[..., 1], -1.0, 1.0)))
    phi = np.degrees(np.arctan2(d[..., 2], d[..., 0])) % 360.0
    # A direction straight up/down has no azimuth; pin it to 0 so the label is deterministic.
    horizontal = np.hypot(d[..., 0], d[..., 2])
    phi = np.where(horizontal < 1e-12, 0.0, phi)
    return np.stack([theta, np.where(phi >= 360.0, 0.0, phi)], axis=-1)


def angles_to_direction(angles: np.ndarray) -> np.ndarray:
    """(..., 2) [theta, phi] in degrees -> unit direction(s) (..., 3) in the camera frame."""
    a = np.radians(np.asarray(angles, dtype=np.float64))
    theta, phi = a[..., 0], a[..., 1]
    s = np.sin(theta)
    return np.stack([s * np.cos(phi), np.cos(theta), s * np.sin(phi)], axis=-1)


def wrap_degrees(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angle(s) in degrees into [0, 360)."""
    a = np.asarray(angle, dtype=np.float64) % 360.0
    return np.where(a >= 360.0, 0.0, a)


def angular_error(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    """Absolute azimuth error with wrap-around: min(|a - b|, 360 - |a - b|), degrees in [0, 180]."""
    d = np.abs(wrap_degrees(np.asarray(a, dtype=np.float64) - np.asarray(b, dtype=np.float64)))
    return np.minimum(d, 360.0 - d)


# --- horizontal flip --------------------------------------------------------------------------


def flip_phi(phi: np.ndarray | float) -> np.ndarray:
    """Azimuth after a horizontal image flip: phi -> (180 - phi) mod 360 (theta is unchanged)."""
    return wrap_degrees(180.0 - np.asarray(phi, dtype=np.float64))


def flip_orientation(angles: np.ndarray) -> np.ndarray:
    """(..., 2) [theta, phi] -> the same after a horizontal flip."""
    a = np.array(angles, dtype=np.float64, copy=True)
    a[..., 1] = flip_phi(a[..., 1])
    return a


def flip_joints_2d(joints: np.ndarray, width: float) -> np.ndarray:
    """Flip (..., 26, C>=2) pixel joints in an image of `width` px and swap left/right joints.

    With the corner-origin pixel convention the mirror of x is ``width - x`` (the reference code's
    ``width - x - 1`` is the same mirror for a centre-origin convention).
    Extra channels (visibility, confidence) travel with their joint.
    """
    j = np.array(joints, copy=True)
    j[..., 0] = width - j[..., 0]
    return j[..., FLIP_PERMUTATION, :]


def flip_joints_3d(joints: np.ndarray) -> np.ndarray:
    """Flip (..., 26, C>=3) camera-frame joints (x -> -x) and swap left/right joints."""
    j = np.array(joints, copy=True)
    j[..., 0] = -j[..., 0]
    return j[..., FLIP_PERMUTATION, :]


def flip_joint_flags(flags: np.ndarray) -> np.ndarray:
    """Per-joint flags (..., 26) follow their joint through a flip."""
    return np.asarray(flags)[..., FLIP_PERMUTATION]


def flip_direction(direction: np.ndarray) -> np.ndarray:
    """A camera-frame direction (..., 3) after a horizontal flip (x -> -x)."""
    d = np.array(direction, dtype=np.float64, copy=True)
    d[..., 0] = -d[..., 0]
    return d


# --- projection -------------------------------------------------------------------------------


def intrinsics(fx: float, fy: float, cx: float, cy: float) -> np.ndarray:
    """The 3x3 pixel intrinsics matrix for the corner-origin pixel convention."""
    return np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])


def intrinsics_from_fovy(width: int, height: int, fovy_deg: float) -> np.ndarray:
    """Intrinsics of a centred pinhole with vertical field of view `fovy_deg` (square pixels)."""
    f = 0.5 * height / np.tan(np.radians(fovy_deg) / 2.0)
    return intrinsics(f, f, width / 2.0, height / 2.0)


def project(points_cam: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Project camera-frame points (..., 3) (y up, z forward) through K to pixels (..., 2).

    u = cx + fx * x / z,  v = cy - fy * y / z   (image v grows downwards while camera y points up).
    Points with z <= 0 (behind the camera) give non-finite or meaningless pixels; callers mask them.
    """
    p = np.asarray(points_cam, dtype=np.float64)
    K = np.asarray(K, dtype=np.float64)
    z = p[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        u = K[0, 0] * p[..., 0] / z + K[0, 1] * (-p[..., 1]) / z + K[0, 2]
        v = K[1, 1] * (-p[..., 1]) / z + K[1, 2]
    return np.stack([u, v], axis=-1)


def unproject(pixels: np.ndarray, depth: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Pixels (..., 2) at camera-frame depth z (...) -> camera-frame points (..., 3).

    K is one (3, 3) matrix or one per pixel (..., 3, 3).
    """
    uv = np.asarray(pixels, dtype=np.float64)
    z = np.asarray(depth, dtype=np.float64)
    K = np.asarray(K, dtype=np.float64)
    y = -(uv[..., 1] - K[..., 1, 2]) * z / K[..., 1, 1]
    x = (uv[..., 0] - K[..., 0, 2] + K[..., 0, 1] * y / z) * z / K[..., 0, 0]
    return np.stack([x, y, z], axis=-1)


def root_relative(joints_cam: np.ndarray) -> np.ndarray:
    """Camera-frame joints (..., 26, 3) -> hip-relative (hip_center at the origin), same axes."""
    j = np.asarray(joints_cam, dtype=np.float64)
    return j - j[..., ROOT_JOINT : ROOT_JOINT + 1, :]


_LEFT_RIGHT = ((JOINT_INDEX["left_hip"], JOINT_INDEX["right_hip"]),
               (JOINT_INDEX["left_shoulder"], JOINT_INDEX["right_shoulder"]))


def body_phi_from_joints(joints: np.ndarray) -> np.ndarray:
    """Body phi (deg) read off camera-frame 3D joints (..., 26, 3): the horizontal direction perpendicular to the
    body's left-right axis (left minus right hip, plus left minus right shoulder), on the side the person faces.

    Not the labels' definition (the simulator labels the body root's forward vector): a geometric
    read-out for skeletons without orientation labels or for a model's predicted 3D pose, a few degrees off the
    labels on an upright body and undefined (NaN) when the axis is vertical.
    """
    j = np.asarray(joints, dtype=np.float64)
    axis = sum(j[..., a, :] - j[..., b, :] for a, b in _LEFT_RIGHT)
    # forward = up x axis: with y up and z into the scene, a person whose left points to image-right faces the
    # camera (phi 270).
    fx, fz = axis[..., 2], -axis[..., 0]
    phi = wrap_degrees(np.degrees(np.arctan2(fz, fx)))
    return np.where(np.hypot(fx, fz) > 1e-9, phi, np.nan)


def body_direction_from_joints(joints: np.ndarray) -> np.ndarray:
    """Body forward direction(s) (..., 3) read off camera-frame 3D joints (..., 26, 3): the body's up (hip centre to
    neck) crossed with its left-right axis (as in :func:`body_phi_from_joints`, whose phi it has for an upright
    body). Not unit length; zero where the joints are degenerate."""
    j = np.asarray(joints, dtype=np.float64)
    axis = sum(j[..., a, :] - j[..., b, :] for a, b in _LEFT_RIGHT)
    up = j[..., JOINT_INDEX["neck"], :] - j[..., JOINT_INDEX["hip_center"], :]
    return np.cross(up, axis)


def head_direction_from_joints(joints: np.ndarray) -> np.ndarray:
    """Head forward direction(s) (..., 3) read off camera-frame 3D joints: from the ears' midpoint to the nose."""
    j = np.asarray(joints, dtype=np.float64)
    ears = 0.5 * (j[..., JOINT_INDEX["left_ear"], :] + j[..., JOINT_INDEX["right_ear"], :])
    return j[..., JOINT_INDEX["nose"], :] - ears


# --- allocentric (ray-relative) orientation ---------------------------------------------------


def ray_azimuth(position_cam: np.ndarray) -> np.ndarray:
    """Azimuth (deg) of the viewing ray through a camera-frame point (..., 3); 90 at image centre."""
    p = np.asarray(position_cam, dtype=np.float64)
    return wrap_degrees(np.degrees(np.arctan2(p[..., 2], p[..., 0])))


def camera_to_allocentric_phi(phi: np.ndarray | float, position_cam: np.ndarray) -> np.ndarray:
    """Camera-frame azimuth -> azimuth relative to the viewing ray through `position_cam`.

    A person at the image centre keeps their angle; an off-centre person gets the angle a centred
    person would need to look the same in a crop (like KITTI's alpha beside rotation_y).
    """
    return wrap_degrees(np.asarray(phi, dtype=np.float64) - (ray_azimuth(position_cam) - 90.0))


def allocentric_to_camera_phi(phi_allo: np.ndarray | float, position_cam: np.ndarray) -> np.ndarray:
    """Inverse of :func:`camera_to_allocentric_phi`."""
    return wrap_degrees(np.asarray(phi_allo, dtype=np.float64) + (ray_azimuth(position_cam) - 90.0))


#: The frames a model's phi can be trained in: "camera" (PedRec's labels) or "allocentric" (ray-relative).
ORIENTATION_FRAMES: tuple[str, ...] = ("camera", "allocentric")


def check_orientation_frame(frame: str, where: str = "orientation_frame") -> str:
    """`frame` if it is one of :data:`ORIENTATION_FRAMES`, else ValueError naming `where`."""
    if frame not in ORIENTATION_FRAMES:
        raise ValueError(f"{where} must be one of {', '.join(ORIENTATION_FRAMES)}, got {frame!r}")
    return frame


def change_phi_frame(phi: np.ndarray | float, position_cam: np.ndarray, source: str, target: str) -> np.ndarray:
    """Azimuth(s) in orientation frame `source` -> frame `target` (:data:`ORIENTATION_FRAMES`).

    `position_cam` (..., 3) is any camera-frame point on each person's viewing ray: the hip, or
    :func:`pixel_ray` of the hip pixel. The one conversion between the frames: training targets go from the
    camera frame into a model's frame, its predictions back to the camera frame.
    """
    check_orientation_frame(source, "source frame")
    check_orientation_frame(target, "target frame")
    if source == target:
        return np.asarray(phi, dtype=np.float64)
    if target == "allocentric":
        return camera_to_allocentric_phi(phi, position_cam)
    return allocentric_to_camera_phi(phi, position_cam)


def pixel_ray(pixels: np.ndarray, K: np.ndarray) -> np.ndarray:
    """A camera-frame point (depth 1) on the viewing ray through each pixel (..., 2); K (3, 3) or (..., 3, 3).

    The ray through a person's hip pixel is the ray through the hip itself, so at inference time (no 3D
    position) ``allocentric_to_camera_phi(phi, pixel_ray(hip_px, K))`` recovers camera-frame phi.
    """
    uv = np.asarray(pixels, dtype=np.float64)
    return unproject(uv, np.ones(uv.shape[:-1]), K)


# --- real-dataset label conventions -----------------------------------------------------------


def mebow_to_phi(degrees: np.ndarray | float) -> np.ndarray:
    """MEBOW body-orientation label (deg) -> PedRec body phi: (deg + 90) mod 360.

    MEBOW's 0 deg is a person facing away from the camera (PedRec phi 90).
    """
    return wrap_degrees(np.asarray(degrees, dtype=np.float64) + 90.0)


def phi_to_mebow(phi: np.ndarray | float) -> np.ndarray:
    """Inverse of :func:`mebow_to_phi`."""
    return wrap_degrees(np.asarray(phi, dtype=np.float64) - 90.0)


def tud_to_phi(degrees: np.ndarray | float) -> np.ndarray:
    """TUD continuous orientation label (deg) -> PedRec body phi (used as they are, wrapped)."""
    return wrap_degrees(degrees)


# --- rotations --------------------------------------------------------------------------------


def rotation_about_y(angle_deg: float) -> np.ndarray:
    """Rotation matrix about the camera-frame up axis that *adds* `angle_deg` to phi."""
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)
    # phi = atan2(z, x): rotating (x, z) by +a in the x->z sense adds a to phi.
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])
