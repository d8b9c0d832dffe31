"""Smooth, closed body-part meshes built by lofting superelliptic cross-sections (numpy only).

A loft is a tube through rings ``(t, half_a, half_b, center_a, center_b)`` along an axis, closed by a
pole vertex at each end. Texture coordinates run u = around (0..1), v = along the axis (0..1), so a
material's ``texrepeat`` turns a checker texture into checks or stripes on any part.
Vertex counts stay small (a limb is ~150 vertices) because rendering cost grows with them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Mesh:
    """A closed triangle mesh: vertices (N,3) metres, faces (M,3) counter-clockwise seen from outside,
    texcoords (N,2)."""

    vertices: np.ndarray
    faces: np.ndarray
    texcoords: np.ndarray


def loft(
    rings: np.ndarray,
    axis: str = "z",
    n_around: int = 14,
    exponent: float = 2.0,
) -> Mesh:
    """A closed surface through rings ``(t, half_a, half_b, c_a, c_b)`` placed along ``axis``.

    For axis z the ring lies in the (x, y) plane with x = c_a + half_a cos(phi), y = c_b + half_b sin(phi);
    for axis x it lies in (y, z) (a = y, b = z); for axis -z it is the z loft turned 180 degrees
    about x (t runs downwards, b is negated; for limbs hanging from their joint).
    ``exponent`` > 2 makes the sections boxier (shoes).
    Rings must be ordered by t; each end is closed by a flat fan around the end ring's centre, so make
    the end rings small for a rounded look.
    """
    r = np.asarray(rings, dtype=np.float64)
    if r.ndim != 2 or r.shape[1] != 5 or len(r) < 2:
        raise ValueError(f"loft: rings must be (K>=2, 5), got shape {r.shape}")
    if np.any(np.diff(r[:, 0]) <= 0):
        raise ValueError("loft: ring positions t must be strictly increasing")
    phi = np.linspace(0.0, 2.0 * np.pi, n_around + 1)  # the seam vertex is duplicated for texture wrap
    c, s = np.cos(phi), np.sin(phi)
    p = 2.0 / exponent
    ce = np.sign(c) * np.abs(c) ** p
    se = np.sign(s) * np.abs(s) ** p
    k = len(r)
    a_coord = r[:, 3:4] + r[:, 1:2] * ce[None, :]
    b_coord = r[:, 4:5] + r[:, 2:3] * se[None, :]
    t = np.repeat(r[:, 0:1], n_around + 1, axis=1)
    span = r[-1, 0] - r[0, 0]
    v_tex = (t - r[0, 0]) / span
    u_tex = np.repeat((phi / (2.0 * np.pi))[None, :], k, axis=0)
    ring_pts = np.stack([a_coord, b_coord, t], axis=-1).reshape(-1, 3)
    tex = np.stack([u_tex, v_tex], axis=-1).reshape(-1, 2)
    poles = np.array([[r[0, 3], r[0, 4], r[0, 0]], [r[-1, 3], r[-1, 4], r[-1, 0]]])
    verts = np.concatenate([ring_pts, poles])
    tex = np.concatenate([tex, [[0.5, 0.0], [0.5, 1.0]]])
    m = n_around + 1
    faces = []
    for i in range(k - 1):
        for j in range(n_around):
            a0, a1 = i * m + j, i * m + j + 1
            b0, b1 = a0 + m, a1 + m
            faces.append((a0, a1, b1))
            faces.append((a0, b1, b0))
    bottom, top = k * m, k * m + 1
    for j in range(n_around):
        faces.append((bottom, j + 1, j))
        last = (k - 1) * m
        faces.append((top, last + j, last + j + 1))
    f = np.asarray(faces, dtype=np.int64)
    if axis == "z":
        v = verts
    elif axis == "-z":
        # a proper rotation (180 deg about x) keeps the faces counter-clockwise from outside
        v = np.stack([verts[:, 0], -verts[:, 1], -verts[:, 2]], axis=-1)
    elif axis == "x":
        v = np.stack([verts[:, 2], verts[:, 0], verts[:, 1]], axis=-1)
    else:
        raise ValueError(f"loft: axis must be 'z', '-z' or 'x', got {axis!r}")
    return Mesh(v, f, tex)


def limb(
    length: float,
    r_top: float,
    r_bottom: float,
    belly: float = 0.0,
    flat: float = 1.0,
    n_len: int = 9,
    n_around: int = 14,
) -> Mesh:
    """A tapered limb hanging from its joint along -z: rounded ends centred on both joints.

    belly adds a muscle bulge (share of the radius) in the upper half; flat scales the y half-width.
    """
    if length <= 0 or r_top <= 0 or r_bottom <= 0:
        raise ValueError(f"limb: length and radii must be positive, got {length}, {r_top}, {r_bottom}")
    rings = []
    cap = [0.42, 0.75, 0.93]  # ring radius as share of the cap radius
    for q in cap:
        rings.append((-r_top * np.sqrt(1 - q**2), r_top * q, r_top * q * flat, 0.0, 0.0))
    for i in range(n_len):
        s = i / (n_len - 1)
        r = r_top + (r_bottom - r_top) * s
        r *= 1.0 + belly * np.sin(np.pi * min(1.0, s * 1.6)) * (s < 0.625)
        rings.append((s * length, r, r * flat, 0.0, 0.0))
    for q in reversed(cap):
        rings.append((length + r_bottom * np.sqrt(1 - q**2), r_bottom * q, r_bottom * q * flat, 0.0, 0.0))
    return loft(np.array(rings), axis="-z", n_around=n_around)


def mesh_volume(mesh: Mesh) -> float:
    """Signed volume (positive for outward-facing counter-clockwise faces)."""
    v = mesh.vertices[mesh.faces]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)
