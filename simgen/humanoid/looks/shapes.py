"""Mesh-building helpers for accessories (numpy only): grids, tubes, closed blobs, ribbons, double-siding, and
height maps that measure a body around a centre (spherical, for the head) or an axis (cylindrical, for the
neck and back under long hair, and the hips and legs under skirts)."""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.uvraster import vertex_normals


def grid_faces(rows: int, cols: int, wrap: bool = False) -> np.ndarray:
    """Triangles of a rows x cols vertex grid (row-major); wrap joins the last column to the first."""
    r, c = np.meshgrid(np.arange(rows - 1), np.arange(cols if wrap else cols - 1), indexing="ij")
    a = r * cols + c
    b = r * cols + (c + 1) % cols
    d = (r + 1) * cols + c
    e = (r + 1) * cols + (c + 1) % cols
    return np.concatenate([np.stack([a, d, b], -1).reshape(-1, 3), np.stack([b, d, e], -1).reshape(-1, 3)]).astype(
        np.int32)


def orient_outward(vertices: np.ndarray, faces: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Flip triangles whose normal points towards centre (so they are counter-clockwise seen from outside)."""
    v = vertices[faces]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    out = (n * (v.mean(1) - centre)).sum(1) >= 0
    return np.where(out[:, None], faces, faces[:, ::-1]).astype(np.int32)


def double_sided(vertices: np.ndarray, faces: np.ndarray, normals: np.ndarray | None = None,
                 thickness: float = 0.0015, uv: np.ndarray | None = None):
    """A shell seen from both sides: a copy of the vertices moved inwards by thickness with reversed triangles."""
    if normals is None:
        normals = vertex_normals(vertices, faces)
    v2 = np.concatenate([vertices, vertices - normals * thickness])
    f2 = np.concatenate([faces, faces[:, ::-1] + len(vertices)])
    return v2.astype(np.float32), f2.astype(np.int32), (None if uv is None else np.concatenate([uv, uv]))


def tube(path: np.ndarray, radii: np.ndarray, sides: int = 8, up: np.ndarray | None = None,
         caps: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A closed tube along path (P, 3) with radius per point; end caps close it."""
    P = len(path)
    t = np.gradient(path, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True).clip(1e-9)
    ref = np.array([0.0, 0.0, 1.0]) if up is None else up
    verts = []
    for i in range(P):
        a = np.cross(t[i], ref)
        if np.linalg.norm(a) < 1e-6:
            a = np.cross(t[i], [1.0, 0.0, 0.0])
        a /= np.linalg.norm(a)
        b = np.cross(t[i], a)
        ang = np.linspace(0, 2 * np.pi, sides, endpoint=False)
        verts.append(path[i] + radii[i] * (np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b))
    v = np.concatenate(verts)
    f = grid_faces(P, sides, wrap=True)
    if caps:
        v = np.concatenate([v, path[:1], path[-1:]])
        i0, i1 = len(v) - 2, len(v) - 1
        ring0 = np.arange(sides)
        ring1 = (P - 1) * sides + np.arange(sides)
        f0 = np.stack([np.full(sides, i0), (ring0 + 1) % sides, ring0], 1)
        f1 = np.stack([np.full(sides, i1), ring1, (P - 1) * sides + (np.arange(sides) + 1) % sides], 1)
        f = np.concatenate([f, f0, f1])
    return v.astype(np.float32), orient_outward_tube(v, f.astype(np.int32), path)


def orient_outward_tube(v: np.ndarray, f: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Orient a tube's triangles away from the nearest path point."""
    cen = v[f].mean(1)
    d = ((cen[:, None, :] - path[None, :, :]) ** 2).sum(-1)
    near = path[d.argmin(1)]
    vv = v[f]
    n = np.cross(vv[:, 1] - vv[:, 0], vv[:, 2] - vv[:, 0])
    out = (n * (cen - near)).sum(1) >= 0
    return np.where(out[:, None], f, f[:, ::-1]).astype(np.int32)


def blob(centre: np.ndarray, radii: np.ndarray, rows: int = 8, cols: int = 12, power: float = 1.0,
         frame: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A closed superellipsoid (power 1 = ellipsoid, < 1 boxier) with semi-axes radii in frame (3x3 columns)."""
    th = np.linspace(0, np.pi, rows + 2)[1:-1]
    ph = np.linspace(-np.pi, np.pi, cols, endpoint=False)
    T, P = np.meshgrid(th, ph, indexing="ij")

    def sp(x):
        return np.sign(x) * np.abs(x) ** power

    local = np.stack([sp(np.sin(T)) * sp(np.cos(P)), sp(np.sin(T)) * sp(np.sin(P)), sp(np.cos(T))], -1)
    local = local.reshape(-1, 3) * radii
    poles = np.array([[0, 0, radii[2]], [0, 0, -radii[2]]], float)
    local = np.concatenate([local, poles])
    R = np.eye(3) if frame is None else frame
    v = centre + local @ R.T
    f = [grid_faces(rows, cols, wrap=True)]
    top, bot = len(v) - 2, len(v) - 1
    j = np.arange(cols)
    f.append(np.stack([np.full(cols, top), j, (j + 1) % cols], 1))
    last = (rows - 1) * cols
    f.append(np.stack([np.full(cols, bot), last + (j + 1) % cols, last + j], 1))
    return v.astype(np.float32), orient_outward(v, np.concatenate(f).astype(np.int32), centre)


def ribbon(path: np.ndarray, normals: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """A flat strap of width along path, lying in the surface with the given normals (double-sided)."""
    t = np.gradient(path, axis=0)
    t /= np.linalg.norm(t, axis=1, keepdims=True).clip(1e-9)
    side = np.cross(t, normals)
    side /= np.linalg.norm(side, axis=1, keepdims=True).clip(1e-9)
    v = np.concatenate([path - side * width / 2, path + side * width / 2])
    P = len(path)
    v = np.stack([v[:P], v[P:]], 1).reshape(-1, 3)  # rows of 2
    f = grid_faces(P, 2)
    f = np.where(((np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]) * normals[f[:, 0] // 2]).sum(1)
                  >= 0)[:, None], f, f[:, ::-1])
    nrm = np.repeat(normals, 2, axis=0)
    vv, ff, _ = double_sided(v, f, nrm, 0.002)
    return vv, ff


class SphereMap:
    """The body's surface distance from a centre on a (polar, azimuth) grid; polar 0 = +z, azimuth 0 = +x."""

    def __init__(self, points: np.ndarray, centre: np.ndarray, rows: int = 36, cols: int = 72):
        self.c = np.asarray(centre, np.float64)
        d = points - self.c
        r = np.linalg.norm(d, axis=1)
        th = np.arccos(np.clip(d[:, 2] / r.clip(1e-9), -1, 1))
        ph = np.arctan2(d[:, 1], d[:, 0])
        self.rows, self.cols = rows, cols
        i = np.clip((th / np.pi * rows).astype(int), 0, rows - 1)
        j = ((ph + np.pi) / (2 * np.pi) * cols).astype(int) % cols
        m = np.zeros((rows, cols))
        np.maximum.at(m, (i, j), r)
        self.map = _fill_holes(m, wrap_cols=True)

    def radius(self, theta: np.ndarray, phi: np.ndarray) -> np.ndarray:
        x = np.clip(theta / np.pi * self.rows - 0.5, 0, self.rows - 1)
        y = ((phi + np.pi) / (2 * np.pi) * self.cols - 0.5) % self.cols
        return _bilinear(self.map, x, y)

    def point(self, theta: np.ndarray, phi: np.ndarray, extra: np.ndarray | float = 0.0) -> np.ndarray:
        r = self.radius(theta, phi) + extra
        d = np.stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)], -1)
        return self.c + r[..., None] * d


class CylinderMap:
    """The body's largest distance from a vertical axis at (x0, y0) per (height, azimuth) bin (azimuth 0 = +x)."""

    def __init__(self, points: np.ndarray, axis_xy: np.ndarray, z0: float, z1: float, dz: float = 0.01,
                 cols: int = 72):
        self.a = np.asarray(axis_xy, np.float64)
        self.z0, self.dz, self.cols = z0, dz, cols
        self.rows = max(int(np.ceil((z1 - z0) / dz)), 2)
        d = points[:, :2] - self.a
        r = np.hypot(d[:, 0], d[:, 1])
        ph = np.arctan2(d[:, 1], d[:, 0])
        i = np.floor((points[:, 2] - z0) / dz).astype(int)
        ok = (i >= 0) & (i < self.rows)
        j = ((ph + np.pi) / (2 * np.pi) * cols).astype(int) % cols
        m = np.zeros((self.rows, cols))
        np.maximum.at(m, (i[ok], j[ok]), r[ok])
        self.map = _fill_holes(m, wrap_cols=True)

    def radius(self, z: np.ndarray, phi: np.ndarray) -> np.ndarray:
        x = np.clip((z - self.z0) / self.dz - 0.5, 0, self.rows - 1)
        y = ((phi + np.pi) / (2 * np.pi) * self.cols - 0.5) % self.cols
        return _bilinear(self.map, x, y)


def _fill_holes(m: np.ndarray, wrap_cols: bool) -> np.ndarray:
    m = m.copy()
    empty = m <= 0
    if empty.all():
        return m
    for _ in range(max(m.shape)):
        if not empty.any():
            break
        acc = np.zeros_like(m)
        cnt = np.zeros_like(m)
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            sh = np.roll(m, (dr, dc), axis=(0, 1))
            ok = np.roll(~empty, (dr, dc), axis=(0, 1))
            if dr == 1:
                ok[0] = False
            if dr == -1:
                ok[-1] = False
            acc += np.where(ok, sh, 0)
            cnt += ok
        fill = empty & (cnt > 0)
        m[fill] = acc[fill] / cnt[fill]
        empty &= ~fill
    return m


def _bilinear(m: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    x0 = np.floor(x).astype(int)
    y0 = np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    x1 = np.minimum(x0 + 1, m.shape[0] - 1)
    y0 %= m.shape[1]
    y1 = (y0 + 1) % m.shape[1]
    return (m[x0, y0] * (1 - fx) * (1 - fy) + m[x1, y0] * fx * (1 - fy) + m[x0, y1] * (1 - fx) * fy
            + m[x1, y1] * fx * fy)


def nearest_surface(points: np.ndarray, verts: np.ndarray, normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For each point, the nearest of verts and its normal (brute force; points and verts are few)."""
    d = ((points[:, None, :] - verts[None, :, :]) ** 2).sum(-1)
    k = d.argmin(1)
    return verts[k], normals[k]


def hull_radii(pts: np.ndarray, centre: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Distance from centre to the convex hull of 2D pts along each angle."""
    hull = cv2.convexHull(pts.astype(np.float32)).reshape(-1, 2).astype(np.float64)
    a = hull - centre
    b = np.roll(a, -1, axis=0)
    d = np.stack([np.cos(angles), np.sin(angles)], 1)
    out = np.zeros(len(angles))
    for k, dk in enumerate(d):
        # ray (t * dk) against each edge a + u (b - a)
        e = b - a
        den = dk[0] * e[:, 1] - dk[1] * e[:, 0]
        ok = np.abs(den) > 1e-12
        t = np.where(ok, (a[:, 0] * e[:, 1] - a[:, 1] * e[:, 0]) / np.where(ok, den, 1), -1)
        u = np.where(ok, (a[:, 0] * dk[1] - a[:, 1] * dk[0]) / np.where(ok, den, 1), -1)
        hit = ok & (t > 0) & (u >= -1e-9) & (u <= 1 + 1e-9)
        out[k] = t[hit].max() if hit.any() else 0.0
    return out
