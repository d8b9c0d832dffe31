"""Hair as geometry fitted to one body's head: a scalp cap (short, crop, side part, curly, afro, fringe), a
curtain that falls from the crown over the neck and back (long, bob), ponytails, buns and braids.

The head is measured as a spherical height map around a centre between the ears (``shapes.SphereMap``); the cap
lies a hair volume above it inside the same hairline that paints the scalp (``skin.hair_cover``), tapering to the
skin at its edge. Curtains follow a cylindrical height map of the head, neck, shoulders and back, hanging straight
below the widest point and resting on the shoulders. Every part carries a strand texture (streaks along the hair).
"""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.looks.complexion import hair_cover
from simgen.humanoid.looks.look import Hair
from simgen.humanoid.looks.shapes import CylinderMap, SphereMap, blob, double_sided, grid_faces, orient_outward, tube

THETA_MAX = 2.15  # polar angle (rad from the top) the cap grid reaches: below the ears


class Head:
    """One body's head: centre, scale (eye distance / 6.2 cm) and its spherical height map."""

    def __init__(self, mesh: BodyMesh):
        lm = {k: np.asarray(v, np.float64) for k, v in mesh.landmarks.items()}
        self.lm = lm
        self.s = float(np.linalg.norm(lm["left_eye"] - lm["right_eye"])) / 0.062
        ears = 0.5 * (lm["left_ear"] + lm["right_ear"])
        eyes = 0.5 * (lm["left_eye"] + lm["right_eye"])
        self.centre = np.array([ears[0] + 0.25 * (eyes[0] - ears[0]), 0.0, 0.5 * (ears[2] + eyes[2]) + 0.01 * self.s])
        sel = mesh.region_mask("head", "face", "neck")
        self.points = mesh.vertices[sel].astype(np.float64)
        self.map = SphereMap(self.points, self.centre, rows=36, cols=72)
        self.ears, self.eyes = ears, eyes
        self.top_z = float(lm["head_top"][2])
        self.mesh = mesh


def hair_texture(rgb, seed: int, curly: bool, size: int = 128) -> np.ndarray:
    """(size, size, 3) uint8 strand texture: streaks along v (rows), lighter tips, a few highlights."""
    rng = np.random.default_rng(seed)
    if curly:
        n = cv2.resize(rng.standard_normal((24, 24)).astype(np.float32), (size, size), interpolation=cv2.INTER_CUBIC)
        n += 0.6 * cv2.resize(rng.standard_normal((64, 64)).astype(np.float32), (size, size))
    else:
        n = cv2.resize(rng.standard_normal((6, size)).astype(np.float32), (size, size), interpolation=cv2.INTER_CUBIC)
        n += 0.5 * cv2.resize(rng.standard_normal((3, size // 2)).astype(np.float32), (size, size))
    c = np.asarray(rgb, np.float32)
    lum = float(c @ np.array([0.3, 0.59, 0.11]))
    amp = 0.16 if lum > 0.1 else 0.35  # dark hair shows its variation as sheen
    shade = 1.0 + amp * np.tanh(n * 0.8)
    img = c[None, None, :] * shade[..., None] + (0.03 if lum < 0.1 else 0.0) * np.clip(n, 0, None)[..., None]
    return (np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8)


def cap_surface(head: Head, offset_fn, cover, rows: int = 16, cols: int = 36, theta_max: float = THETA_MAX):
    """A shell over the scalp down to where cover (points -> 0..1) first drops below 0.5 along each meridian, so
    its lower edge follows the hairline or hat band smoothly. offset_fn(theta, phi, t) gives the height above the
    skin (t: 0 at the crown .. 1 at the edge). Returns (vertices, faces, uv)."""
    ph = np.linspace(-np.pi, np.pi, cols + 1)
    fine = np.linspace(0.05, theta_max, 72)
    Tf, Pf = np.meshgrid(fine, ph, indexing="ij")
    cov = cover(head.map.point(Tf, Pf))  # (72, cols + 1)
    below = cov < 0.5
    first = np.where(below.any(0), below.argmax(0), len(fine) - 1)
    edge = fine[np.maximum(first - 1, 1)]
    edge = np.convolve(np.r_[edge[-3:-1], edge, edge[1:3]], np.ones(5) / 5, mode="valid")  # smooth the edge
    t = np.linspace(0, 1, rows)
    T = 0.1 + (edge[None, :] - 0.1) * t[:, None]
    P = np.broadcast_to(ph, T.shape)
    off = offset_fn(T, P, np.broadcast_to(t[:, None], T.shape))
    v = head.map.point(T, P, off).reshape(-1, 3)
    pole = head.map.point(np.array([0.0]), np.array([0.0]), offset_fn(np.zeros(1), np.zeros(1), np.zeros(1)))
    v = np.concatenate([v, pole])
    uv = np.concatenate([np.stack([(P.ravel() + np.pi) / (2 * np.pi), 1.0 - np.repeat(t, cols + 1)], 1),
                         [[0.5, 1.0]]])
    f = grid_faces(rows, cols + 1)
    j = np.arange(cols)
    f = np.concatenate([f, np.stack([np.full(cols, len(v) - 1), j + 1, j], 1)])
    f = orient_outward(v, f, head.centre)
    return v.astype(np.float32), f, uv.astype(np.float32)


def edge_taper(t: np.ndarray, width: float = 0.22) -> np.ndarray:
    """1 over most of a cap, falling smoothly to 0 over the last width of the way to its edge."""
    x = np.clip((1.0 - t) / width, 0, 1)
    return x * x * (3 - 2 * x)


def _bumps(shape: tuple[int, int], seed: int, cells: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    b = rng.standard_normal((cells, cells * 2)).astype(np.float32)
    return cv2.resize(b, (shape[1], shape[0]), interpolation=cv2.INTER_CUBIC)


def hair_parts(head: Head, hair: Hair, under_hat: bool = False) -> list[Accessory]:
    """The hair accessories of one style on one head (none for bald and buzz: those are painted)."""
    style = hair.style
    if style in ("bald", "buzz"):
        return []
    s = head.s
    vol = max(hair.volume, 0.004) * s
    curly = style in ("curly", "afro")
    tex = hair_texture(hair.rgb, hair.seed, curly)
    out: list[Accessory] = []

    def cover(points):
        shp = points.shape[:-1]
        return hair_cover(points.reshape(-1, 3), head.lm, style, hair.fringe).reshape(shp)

    if not under_hat:
        bump = _bumps((16, 37), hair.seed, 6 if style == "curly" else 4) if curly else None

        def offset(T, P, t):
            fuller = 0.55 + 0.45 * np.cos(np.clip(T, 0, np.pi)) ** 2  # fuller on top
            o = vol * edge_taper(t, 0.3 if curly else 0.2) * (fuller if style != "afro" else 1.0)
            if style == "side_part":
                o = o * (1.0 + 0.35 * np.tanh(3 * np.sin(P)) * (T < 1.4))
            if bump is not None and T.shape == bump.shape:
                o = o * (1.0 + (0.35 if style == "curly" else 0.15) * bump)
            return o + 0.0015 * s

        v, f, uv = cap_surface(head, offset, cover)
        out.append(Accessory(name="hair", vertices=v, faces=f, rgb=tuple(hair.rgb), texture=tex, uv=uv,
                             skin=("head",)))
    if style in ("long", "bob", "braids") or style == "curly" and hair.length > 0.05:
        length = hair.length * s if style != "bob" else (head.ears[2] - head.lm["chin"][2] + hair.length) * 1.0
        out.append(_curtain(head, hair, length, vol, tex, phi0=np.radians(62 if style == "bob" else 72),
                            top=head.ears[2] + (0.02 if under_hat else 0.06) * s))
    if style in ("ponytail", "braids"):
        out.append(_ponytail(head, hair, vol, tex, braid=style == "braids"))
    if style == "bun" and not under_hat:
        c = head.map.point(np.array([0.75]), np.array([np.pi]), vol + 0.02 * s)[0]
        v, f = blob(c, np.array([0.035, 0.045, 0.035]) * s, rows=7, cols=12)
        out.append(Accessory(name="hair_bun", vertices=v, faces=f, rgb=tuple(hair.rgb), texture=tex,
                             uv=_spherical_uv(v, c), skin=("head",)))
    return out


def _spherical_uv(v: np.ndarray, c: np.ndarray) -> np.ndarray:
    d = v - c
    u = (np.arctan2(d[:, 1], d[:, 0]) + np.pi) / (2 * np.pi)
    w = np.arccos(np.clip(d[:, 2] / np.linalg.norm(d, axis=1).clip(1e-9), -1, 1)) / np.pi
    return np.stack([u, 1 - w], 1).astype(np.float32)


def _curtain(head: Head, hair: Hair, length: float, vol: float, tex: np.ndarray, phi0: float, top: float,
             rows: int = 14, cols: int = 24) -> Accessory:
    """Hair falling from top down to length below the ears over the back arc |azimuth| >= phi0."""
    m = head.mesh
    s = head.s
    sel = m.region_mask("head", "face", "neck", "chest", "upper_back", "belly", "lower_back")
    pts = m.vertices[sel].astype(np.float64)
    z_end = head.ears[2] - length
    cmap = CylinderMap(pts, head.centre[:2], z_end - 0.05, head.top_z + 0.02, dz=0.01, cols=72)
    rng = np.random.default_rng(hair.seed + 1)
    u = np.linspace(0, 1, cols)
    side = np.abs(np.cos(phi0 + u * (2 * np.pi - 2 * phi0)))  # 1 at the sides, 0 behind
    ends = z_end + (0.03 * side + rng.uniform(-0.008, 0.008, cols)) * s
    t = np.linspace(0, 1, rows)
    Z = top + (ends[None, :] - top) * t[:, None] ** 1.1
    # Below the chin the hair gathers behind the back instead of spreading over the whole shoulder width.
    depth = np.clip((head.lm["chin"][2] - Z.mean(1)) / (0.12 * s), 0, 1)
    lo = phi0 + (np.radians(128) - phi0) * depth * depth * (3 - 2 * depth)
    P = lo[:, None] + u[None, :] * (2 * np.pi - 2 * lo[:, None])
    P = np.where(P > np.pi, P - 2 * np.pi, P)
    gap = vol + 0.005 * s
    R = cmap.radius(Z, P) + gap
    for i in range(1, rows):  # hair falls: it never tucks in faster than it hangs
        R[i] = np.maximum(R[i], R[i - 1] - 0.12 * (Z[i - 1] - Z[i]))
    if hair.style == "curly" or hair.style == "long" and hair.seed % 4 == 0:
        R *= 1.0 + 0.04 * np.sin(np.linspace(0, 9 * np.pi, cols))[None, :] * t[:, None]
    v = np.stack([head.centre[0] + R * np.cos(P), head.centre[1] + R * np.sin(P), Z], -1).reshape(-1, 3)
    f = grid_faces(rows, cols)
    axis_pt = np.array([head.centre[0], 0.0, 0.5 * (top + z_end)])
    cen = v[f].mean(1)
    vv = v[f]
    n = np.cross(vv[:, 1] - vv[:, 0], vv[:, 2] - vv[:, 0])
    radial = cen - axis_pt
    radial[:, 2] = 0
    f = np.where(((n * radial).sum(1) >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)
    uv = np.stack([np.tile(np.linspace(0, 1, cols), rows), np.repeat(1 - t, cols)], 1).astype(np.float32)
    v2, f2, uv2 = double_sided(v.astype(np.float32), f, thickness=0.004 * s, uv=uv)
    return Accessory(name="hair_long", vertices=v2, faces=f2, rgb=tuple(hair.rgb), texture=tex, uv=uv2,
                     skin=("head", "neck", "upper_back", "chest"))


def _ponytail(head: Head, hair: Hair, vol: float, tex: np.ndarray, braid: bool) -> Accessory:
    s = head.s
    theta = 1.05 if hair.seed % 3 == 0 else 1.35
    p0 = head.map.point(np.array([theta]), np.array([np.pi]), vol + 0.004 * s)[0]
    L = max(hair.length, 0.1) * s
    n = 10 if not braid else 14
    t = np.linspace(0, 1, n)
    path = p0 + np.stack([-(0.035 * s) * np.sin(np.pi * t / 2) - 0.01 * s * t, 0 * t, -L * t], 1)
    if braid:
        r = 0.012 * s * (1 - 0.35 * t) * (0.85 + 0.25 * np.abs(np.sin(t * np.pi * 9)))
    else:
        r = 0.022 * s * (0.55 + 0.6 * np.sin(np.pi * np.clip(t * 0.9 + 0.08, 0, 1))) * (1 - 0.55 * t ** 2)
    r[0] *= 0.6
    v, f = tube(path, r, sides=8)
    d = v - path.mean(0)
    uv = np.clip(np.stack([(np.arctan2(d[:, 1], d[:, 0]) + np.pi) / (2 * np.pi),
                           1 - (p0[2] - v[:, 2]) / max(L * 1.1, 1e-3)], 1), 0, 1)
    return Accessory(name="hair_tail", vertices=v, faces=f, rgb=tuple(hair.rgb), texture=tex,
                     uv=uv.astype(np.float32), skin=("head", "neck"))
