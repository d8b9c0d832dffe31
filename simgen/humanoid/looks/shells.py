"""Loose garment parts as geometry: flared skirts, dress skirts and coat tails (shells around the hips and legs),
shirt and polo collars standing around the neck, and a hoodie's hood lying on the upper back.

Skirts are lofted from horizontal sections: the convex hull of the hip and leg vertices at each height, eased
and flared, never narrowing downwards. Collars and hoods follow a cylindrical height map of the neck, shoulders
and back around the neck axis.
"""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.looks.fabric import fabric_image
from simgen.humanoid.looks.look import Fabric, Top
from simgen.humanoid.looks.shapes import CylinderMap, double_sided, grid_faces, hull_radii

LEG_SKIN = ("pelvis", "left_thigh", "right_thigh")


def skirt_shell(mesh: BodyMesh, fab: Fabric, z_top: float, z_bot: float, flare: float, name: str,
                ease: float = 0.008, rows: int = 9, cols: int = 28) -> Accessory | None:
    """A skirt-like shell from z_top down to z_bot around the hips and legs."""
    if z_top - z_bot < 0.05:
        return None
    s = mesh.height / 1.75
    sel = mesh.region_mask("pelvis", "belly", "lower_back", "left_thigh", "right_thigh", "left_shin", "right_shin")
    p = mesh.vertices[sel].astype(np.float64)
    lm = mesh.landmarks
    axis = 0.5 * (np.asarray(lm["left_hip"])[:2] + np.asarray(lm["right_hip"])[:2])
    zs = np.linspace(z_top, z_bot, rows)
    ang = np.linspace(-np.pi, np.pi, cols + 1)
    R = np.zeros((rows, cols + 1))
    dz = 0.6 * (z_top - z_bot) / (rows - 1) + 0.01
    for i, z in enumerate(zs):
        m = np.abs(p[:, 2] - z) < dz
        if m.sum() < 8:
            R[i] = R[i - 1] if i else 0.15 * s
            continue
        R[i] = hull_radii(p[m, :2], axis, ang) + ease * s + flare * (z_top - z)
        if i:
            R[i] = np.maximum(R[i], R[i - 1])
    R = cv2.GaussianBlur(R.astype(np.float32), (0, 0), 0.8).astype(np.float64)
    Z = np.broadcast_to(zs[:, None], R.shape)
    v = np.stack([axis[0] + R * np.cos(ang), axis[1] + R * np.sin(ang), Z], -1).reshape(-1, 3)
    f = grid_faces(rows, cols + 1)
    cen = v[f].mean(1)
    radial = cen[:, :2] - axis
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    f = np.where(((n[:, :2] * radial).sum(1) >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)
    circ = float(2 * np.pi * R.mean())
    uv = np.stack([np.tile(np.linspace(0, 1, cols + 1), rows), np.repeat(np.linspace(1, 0, rows), cols + 1)], 1)
    tex = fabric_image(fab, circ, z_top, z_top - z_bot)
    v2, f2, uv2 = double_sided(v.astype(np.float32), f, thickness=0.003 * s, uv=uv.astype(np.float32))
    return Accessory(name=name, vertices=v2, faces=f2, rgb=tuple(fab.rgb), texture=tex, uv=uv2, skin=LEG_SKIN)


def _neck(mesh: BodyMesh) -> tuple[np.ndarray, float, float, float]:
    """(neck axis xy, neck radius, neck base height, scale)."""
    s = mesh.height / 1.75
    lm = mesh.landmarks
    nk = mesh.region_mask("neck")
    axis = np.array([float(lm["neck"][0]), 0.0])
    if nk.sum() >= 8:
        q = mesh.vertices[nk].astype(np.float64)
        base = float(np.percentile(q[:, 2], 8))
        near = np.abs(q[:, 2] - (base + 0.02 * s)) < 0.015 * s
        r = float(np.median(np.hypot(q[near, 0] - axis[0], q[near, 1]))) if near.sum() > 4 else 0.055 * s
    else:
        base, r = float(lm["neck"][2]) - 0.03 * s, 0.055 * s
    return axis, r, base, s


def collar_shell(mesh: BodyMesh, top: Top, big: bool = False) -> Accessory:
    """A turned-down collar around the neck base, open at the front with pointed ends."""
    axis, rn, zb, s = _neck(mesh)
    k = 1.6 if big else 1.0
    gap = np.radians(14 if not big else 22)
    cols = 22
    phi = np.linspace(gap, 2 * np.pi - gap, cols)
    front = np.clip(np.cos(phi), 0, 1) ** 3  # 1 at the front ends
    top_r, top_z = rn + 0.004 * s, zb + (0.03 + 0.008 * (1 - front)) * s * (1.0 if not big else 1.15)
    out_r = rn + 0.026 * s * k + 0.012 * s * front * k
    out_z = zb - 0.006 * s - 0.035 * s * front * k
    mid_r, mid_z = 0.5 * (top_r + out_r) + 0.006 * s, 0.5 * (top_z + out_z) + 0.006 * s
    prof = [(np.full(cols, top_r), np.full(cols, top_z)), (mid_r, mid_z), (out_r, out_z)]
    rows = []
    for r, z in prof:
        rows.append(np.stack([axis[0] + r * np.cos(phi), axis[1] + r * np.sin(phi), z * np.ones(cols)], 1))
    v = np.concatenate(rows)
    f = grid_faces(3, cols)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    cen = v[f].mean(1)
    radial = np.concatenate([cen[:, :2] - axis, np.full((len(f), 1), 0.3)], 1)
    f = np.where(((n * radial).sum(1) >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)
    v2, f2, _ = double_sided(v.astype(np.float32), f, thickness=0.002 * s)
    rgb = top.trim_rgb if top.kind in ("polo",) else top.fabric.rgb
    return Accessory(name="collar", vertices=v2, faces=f2, rgb=tuple(rgb), texture=None, uv=None,
                     skin=("neck", "chest", "upper_back"))


def hood_shell(mesh: BodyMesh, top: Top) -> Accessory:
    """A hood lying folded on the upper back and shoulders behind the neck."""
    axis, rn, zb, s = _neck(mesh)
    sel = mesh.region_mask("neck", "chest", "upper_back", "head")
    cmap = CylinderMap(mesh.vertices[sel].astype(np.float64), axis, zb - 0.3 * s, zb + 0.15 * s, dz=0.01)
    cols, rows = 20, 6
    phi = np.linspace(np.radians(55), np.radians(305), cols)
    back = np.clip(-np.cos(phi), 0, 1)  # 1 at the back centre
    t = np.linspace(0, 1, rows)[:, None]
    drop = (0.04 + 0.16 * back ** 1.5) * s  # the hood hangs lowest behind
    Z = zb + 0.035 * s - t * (drop + 0.035 * s)
    P = np.broadcast_to(phi, Z.shape)
    bulge = np.sin(np.pi * t) * (0.03 + 0.02 * back) * s
    R = np.maximum(cmap.radius(Z, P) + 0.008 * s, rn + 0.012 * s) + bulge
    v = np.stack([axis[0] + R * np.cos(P), axis[1] + R * np.sin(P), Z], -1).reshape(-1, 3)
    f = grid_faces(rows, cols)
    n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
    cen = v[f].mean(1)
    radial = np.concatenate([cen[:, :2] - axis, np.zeros((len(f), 1))], 1)
    f = np.where(((n * radial).sum(1) >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)
    v2, f2, _ = double_sided(v.astype(np.float32), f, thickness=0.004 * s)
    rgb = np.asarray(top.fabric.rgb) * 0.92
    return Accessory(name="hood", vertices=v2, faces=f2, rgb=tuple(float(c) for c in rgb), texture=None, uv=None,
                     skin=("neck", "upper_back", "chest"))


TROUSER_FIT = {"trousers": (0.016, True), "chinos": (0.013, True), "jeans": (0.007, False),
               "joggers": (0.014, False), "shorts": (0.02, False)}  # (ease at full width in m, straight leg)


def trouser_legs(mesh: BodyMesh, bottom, rows: int = 12, cols: int = 16) -> list[Accessory]:
    """Loose trouser or shorts legs: per leg a tube from the crotch to the hem around the leg's hull sections,
    flush at the top, eased below it, hanging straight from the knee for straight-leg fits, cuffed for joggers."""
    fit = TROUSER_FIT.get(bottom.kind)
    if fit is None:
        return []
    ease, straight = fit
    lm = mesh.landmarks
    s = mesh.height / 1.75
    zh = 0.5 * float(lm["left_hip"][2] + lm["right_hip"][2])
    za = 0.5 * float(lm["left_ankle"][2] + lm["right_ankle"][2])
    zk = 0.5 * float(lm["left_knee"][2] + lm["right_knee"][2])
    z_top = zh - 0.08 * s
    z_bot = max(zh - bottom.length * (zh - za), za + 0.004 * s)
    if z_top - z_bot < 0.08 * s:
        return []
    fab = bottom.fabric
    out = []
    for side in ("left", "right"):
        p = mesh.vertices[mesh.region_mask(f"{side}_thigh", f"{side}_shin")].astype(np.float64)
        zs = np.linspace(z_top, z_bot, rows)
        ang = np.linspace(-np.pi, np.pi, cols + 1)
        R = np.zeros((rows, cols + 1))
        C = np.zeros((rows, 2))
        dz = 0.5 * (z_top - z_bot) / (rows - 1) + 0.008
        for i, z in enumerate(zs):
            m = np.abs(p[:, 2] - z) < dz
            if m.sum() < 6:
                R[i], C[i] = R[i - 1], C[i - 1]
                continue
            C[i] = p[m, :2].mean(0)
            t = (z_top - z) / (z_top - z_bot)
            R[i] = hull_radii(p[m, :2], C[i], ang) + 0.002 * s + ease * s * min(t / 0.25, 1.0)
            if bottom.kind == "shorts":
                R[i] += 0.012 * s * t
        ref = max(int(0.3 * rows), 1)  # the top is no wider than the thigh below it (the hips poke through flush)
        R[:ref] = np.minimum(R[:ref], R[ref][None, :])
        if straight:  # below the knee the leg hangs straight from its widest point there
            below = zs < zk
            if below.any():
                k0 = int(np.argmax(below))
                r_knee = R[k0].mean()
                R[below] = np.maximum(R[below], 0.92 * r_knee)
        if bottom.kind == "joggers":  # gathered cuff
            R[-2:] = np.minimum(R[-2:], R[-3] * 0.8)
        R = cv2.GaussianBlur(R.astype(np.float32), (0, 0), 0.7).astype(np.float64)
        X = C[:, :1] + R * np.cos(ang)
        Y = C[:, 1:] + R * np.sin(ang)
        Z = np.broadcast_to(zs[:, None], R.shape)
        v = np.stack([X, Y, Z], -1).reshape(-1, 3)
        f = grid_faces(rows, cols + 1)
        cen = v[f].mean(1)
        row_c = C[(f[:, 0] // (cols + 1)).clip(0, rows - 1)]
        n = np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]])
        f = np.where(((n[:, :2] * (cen[:, :2] - row_c)).sum(1) >= 0)[:, None], f, f[:, ::-1]).astype(np.int32)
        circ = float(2 * np.pi * R.mean())
        tex = fabric_image(fab, circ, z_top, z_top - z_bot, size=96)
        stitch = np.array([200, 150, 70], np.uint8) if fab.weave == "denim" else None
        for u in (0.25, 0.75):  # inseam and outseam
            c = int(u * tex.shape[1])
            tex[:, c - 1:c + 1] = (tex[:, c - 1:c + 1] * 0.8).astype(np.uint8)
            if stitch is not None:
                tex[:, c + 1] = stitch
        tex[-3:] = (tex[-3:] * 0.85).astype(np.uint8)
        uv = np.stack([np.tile(np.linspace(0, 1, cols + 1), rows), np.repeat(np.linspace(1, 0, rows), cols + 1)],
                      1).astype(np.float32)
        out.append(Accessory(name=f"trouser_{side}", vertices=v.astype(np.float32), faces=f, rgb=tuple(fab.rgb),
                             texture=tex, uv=uv, skin=(f"{side}_thigh", f"{side}_shin")))
    return out
