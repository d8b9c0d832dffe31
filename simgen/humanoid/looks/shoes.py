"""Shoes as closed shells around each foot (sandals excepted: they stay painted, toes showing).

A shoe is lofted from cross-sections across the foot, heel to toe: each section is the convex hull of the foot
(and, for boots, ankle) vertices in that slice below the shoe's top line, grown by the upper's thickness. That
gives a rounded toe box over Anny's separate toes, a heel counter and, for boots, a shaft. A small texture maps
along the foot (u) and up the shoe (v): sole band, upper, toe cap, side stripe, laces, heel tab.
"""

from __future__ import annotations

import cv2
import numpy as np

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.looks.look import Shoes
from simgen.humanoid.looks.shapes import grid_faces, hull_radii, orient_outward_tube

SECTIONS, AROUND = 14, 14


def _top_line(kind: str, a: np.ndarray, L: float, za: float, shaft: float, s: float) -> np.ndarray:
    """Height of the shoe's top edge along the foot (a: along, 0 ankle .. L toe)."""
    if kind == "boots":
        return np.full_like(a, za + shaft * s)
    if kind in ("sneakers", "runners"):
        return np.full_like(a, za + 0.012 * s)
    if kind == "dress":
        return np.where(a < 0.3 * L, za - 0.012 * s - 0.03 * s * np.clip(a / (0.3 * L), 0, 1), za - 0.01 * s)
    return np.where(a < 0.0, za - 0.03 * s, np.where(a < 0.6 * L, 0.035 * s, za - 0.02 * s))  # flats, heels


def shoe_texture(sh: Shoes, height: float, sole_h: float, seed: int, w: int = 128, h: int = 64) -> np.ndarray:
    """(h, w, 3) uint8: u along the foot (heel 0 .. toe 1), v up the shoe (row 0 = the top)."""
    rng = np.random.default_rng(seed)
    up = np.asarray(sh.rgb, np.float32)
    img = np.broadcast_to(up, (h, w, 3)).copy()
    img *= (1 + 0.03 * rng.standard_normal((h, w, 1))).astype(np.float32)
    u = (np.arange(w) + 0.5) / w
    v = 1.0 - (np.arange(h) + 0.5) / h
    U, V = np.meshgrid(u, v)
    z = V * height
    sole = z < sole_h
    acc = np.asarray(sh.accent_rgb, np.float32)
    if sh.kind in ("sneakers", "runners"):
        stripe = (np.abs(z - (sole_h + 0.012 + 0.03 * (U - 0.35))) < 0.005) & (U > 0.2) & (U < 0.75)
        img[stripe] = acc
        img[(U > 0.86) & (z < sole_h + 0.012)] = np.asarray(sh.sole_rgb, np.float32)  # toe bumper
        laces = (U > 0.5) & (U < 0.76) & (z > 0.62 * height) & (np.sin(U * 2 * np.pi * 11) > 0.4)
        img[laces] = np.array([0.92, 0.92, 0.9], np.float32) if up.mean() < 0.6 else up * 0.8
        img[(U < 0.12) & (z > sole_h)] *= 0.85  # heel counter
    elif sh.kind == "boots":
        img[(np.abs(U - 0.06) < 0.03) & (z > height - 0.03)] *= 0.7  # pull tab
        img *= (1 + 0.06 * cv2.resize(rng.standard_normal((4, 8)).astype(np.float32), (w, h)))[..., None]
    elif sh.kind == "dress":
        img[(U > 0.78)] *= 1.08
        img[np.abs(U - 0.45) < 0.01] *= 0.75
    img[sole] = np.asarray(sh.sole_rgb, np.float32)
    img[np.abs(z - sole_h) < 0.0015] *= 0.7
    return (np.clip(img, 0, 1) * 255 + 0.5).astype(np.uint8)


def shoe_parts(mesh: BodyMesh, sh: Shoes, seed: int) -> list[Accessory]:
    if sh.kind == "sandals":
        return []
    lm = mesh.landmarks
    s = mesh.height / 1.75
    thick = {"boots": 0.006, "sneakers": 0.006, "runners": 0.006}.get(sh.kind, 0.003) * s
    sole_h = {"sneakers": 0.024, "runners": 0.03, "boots": 0.028, "dress": 0.014, "flats": 0.01,
              "heels": 0.012}[sh.kind] * s
    out = []
    for side in ("left", "right"):
        ank, toe = np.asarray(lm[f"{side}_ankle"], float), np.asarray(lm[f"{side}_toe"], float)
        d = (toe - ank)[:2]
        L = float(np.linalg.norm(d))
        d /= max(L, 1e-6)
        n = np.array([-d[1], d[0]])
        sel = mesh.region_mask(f"{side}_foot", f"{side}_shin")
        p = mesh.vertices[sel].astype(np.float64)
        a = (p[:, :2] - ank[:2]) @ d
        b = (p[:, :2] - ank[:2]) @ n
        z = p[:, 2]
        top = _top_line(sh.kind, a, L, float(ank[2]), sh.shaft, s)
        keep = z <= top
        a, b, z = a[keep], b[keep], z[keep]
        if len(a) < 20:
            continue
        a0, a1 = a.min() - 0.004 * s, a.max() + 0.01 * s
        cuts = np.linspace(a0 + 0.012 * s, a1 - 0.006 * s, SECTIONS)
        half = 0.6 * (cuts[1] - cuts[0]) + 0.004 * s
        ang = np.linspace(-np.pi, np.pi, AROUND, endpoint=False)
        rings = []
        for c in cuts:
            m = np.abs(a - c) < half
            if m.sum() < 6:
                m = np.abs(a - c) < 2 * half
            pts = np.stack([b[m], z[m]], 1)
            cen = pts.mean(0)
            r = hull_radii(pts, cen, ang) + thick
            bz = np.stack([cen[0] + r * np.cos(ang), cen[1] + r * np.sin(ang)], 1)
            bz[:, 1] = np.maximum(bz[:, 1], 0.0005)
            xy = ank[:2] + c * d + bz[:, :1] * n
            rings.append(np.concatenate([xy, bz[:, 1:]], 1))
        v = np.concatenate(rings)
        end0 = rings[0].mean(0) - np.r_[d * 0.008 * s, 0]
        end1 = rings[-1].mean(0) + np.r_[d * 0.008 * s, 0]
        v = np.concatenate([v, [end0, end1]])
        f = grid_faces(SECTIONS, AROUND, wrap=True)
        j = np.arange(AROUND)
        last = (SECTIONS - 1) * AROUND
        f = np.concatenate([f, np.stack([np.full(AROUND, len(v) - 2), (j + 1) % AROUND, j], 1),
                            np.stack([np.full(AROUND, len(v) - 1), last + j, last + (j + 1) % AROUND], 1)])
        axis = np.stack([ank[:2] + c * d for c in cuts])
        zc = np.array([r[:, 2].mean() for r in rings])
        f = orient_outward_tube(v, f.astype(np.int32), np.concatenate([axis, zc[:, None]], 1))
        height = float(max(v[:, 2].max(), 1e-3))
        along = ((v[:, :2] - ank[:2]) @ d - a0) / max(a1 - a0, 1e-6)
        uv = np.stack([np.clip(along, 0, 1), np.clip(v[:, 2] / height, 0, 1)], 1).astype(np.float32)
        out.append(Accessory(name=f"shoe_{side}", vertices=v.astype(np.float32), faces=f,
                             rgb=tuple(sh.rgb), texture=shoe_texture(sh, height, sole_h, seed), uv=uv,
                             skin=(f"{side}_foot",)))
    return out
