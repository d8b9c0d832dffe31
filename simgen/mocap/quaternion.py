"""Unit quaternions in scalar-first (w, x, y, z) order, vectorised over leading axes."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation


def to_scipy(q: np.ndarray) -> Rotation:
    """A scipy Rotation from (..., 4) wxyz quaternions (flattened over the leading axes)."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    return Rotation.from_quat(q[:, [1, 2, 3, 0]])


def from_scipy(r: Rotation) -> np.ndarray:
    """(N, 4) wxyz quaternions with w >= 0 from a scipy Rotation."""
    q = np.atleast_2d(r.as_quat())[:, [3, 0, 1, 2]]
    return canonical(q)


def canonical(q: np.ndarray) -> np.ndarray:
    """Flip quaternions to the hemisphere w >= 0 (q and -q are the same rotation)."""
    q = np.array(q, dtype=float)
    q[q[..., 0] < 0] *= -1.0
    return q


def normalize(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def to_matrix(q: np.ndarray) -> np.ndarray:
    """(..., 4) wxyz -> (..., 3, 3) rotation matrices."""
    q = normalize(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.empty(q.shape[:-1] + (3, 3))
    m[..., 0, 0] = 1 - 2 * (y * y + z * z)
    m[..., 0, 1] = 2 * (x * y - w * z)
    m[..., 0, 2] = 2 * (x * z + w * y)
    m[..., 1, 0] = 2 * (x * y + w * z)
    m[..., 1, 1] = 1 - 2 * (x * x + z * z)
    m[..., 1, 2] = 2 * (y * z - w * x)
    m[..., 2, 0] = 2 * (x * z - w * y)
    m[..., 2, 1] = 2 * (y * z + w * x)
    m[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return m


def from_matrix(m: np.ndarray) -> np.ndarray:
    """(..., 3, 3) rotation matrices -> (..., 4) wxyz with w >= 0."""
    m = np.asarray(m, dtype=float)
    lead = m.shape[:-2]
    q = from_scipy(Rotation.from_matrix(m.reshape(-1, 3, 3)))
    return q.reshape(lead + (4,))


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a * b (apply b first, then a)."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=float), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=float), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def slerp(q0: np.ndarray, q1: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation between (..., 4) quaternions; t broadcasts against the leading axes."""
    q0 = normalize(q0)
    q1 = normalize(q1)
    t = np.asarray(t, dtype=float)[..., None]
    dot = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(dot < 0, -q1, q1)  # shortest arc
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    sin_theta = np.sin(theta)
    near = sin_theta < 1e-9
    safe = np.where(near, 1.0, sin_theta)
    w0 = np.where(near, 1.0 - t, np.sin((1.0 - t) * theta) / safe)
    w1 = np.where(near, t, np.sin(t * theta) / safe)
    return normalize(w0 * q0 + w1 * q1)


def from_axis_angle(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Quaternions for rotations by ``angle`` (radians, shape (...)) about a fixed unit ``axis`` (3,)."""
    angle = np.asarray(angle, dtype=float)
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    half = 0.5 * angle
    out = np.empty(angle.shape + (4,))
    out[..., 0] = np.cos(half)
    out[..., 1:] = np.sin(half)[..., None] * axis
    return out


IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
