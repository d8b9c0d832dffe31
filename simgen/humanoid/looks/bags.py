"""Bags fitted to one body: backpacks (pack on the upper back, straps over the shoulders and down the chest),
cross-body shoulder bags (bag at the hip, strap diagonally over the chest and back), totes (strap over one
shoulder) and handbags hanging from a hand. Straps are ribbons laid on the body surface (nearest torso vertex,
lifted along its normal)."""

from __future__ import annotations

import numpy as np

from simgen.humanoid.looks.accessory import Accessory
from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.humanoid.looks.look import Bag
from simgen.humanoid.looks.shapes import blob, nearest_surface, ribbon, tube
from simgen.humanoid.looks.uvraster import mesh_normals

TORSO_SKIN = ("chest", "upper_back", "belly", "lower_back")


def _smooth_path(ctrl: np.ndarray, n: int) -> np.ndarray:
    """Catmull-Rom through control points, n samples."""
    P = np.concatenate([ctrl[:1], ctrl, ctrl[-1:]])
    seg = len(ctrl) - 1
    out = []
    for t in np.linspace(0, seg, n):
        i = min(int(t), seg - 1)
        u = t - i
        p0, p1, p2, p3 = P[i], P[i + 1], P[i + 2], P[i + 3]
        out.append(0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u ** 2
                          + (-p0 + 3 * p1 - 3 * p2 + p3) * u ** 3))
    return np.array(out)


class _Torso:
    def __init__(self, mesh: BodyMesh):
        sel = mesh.region_mask("chest", "upper_back", "belly", "lower_back", "neck", "pelvis")
        n = mesh_normals(mesh)
        self.v = mesh.vertices[sel].astype(np.float64)
        self.n = n[sel].astype(np.float64)

    def strap(self, ctrl: np.ndarray, width: float, lift: float, n: int = 26) -> tuple[np.ndarray, np.ndarray]:
        path = _smooth_path(ctrl, n)
        near, nrm = nearest_surface(path, self.v, self.n)
        # lift from the surface, never sinking below it
        pos = near + nrm * lift
        pos = np.where(((path - near) * nrm).sum(1, keepdims=True) > lift, path, pos)
        nrm = nrm / np.linalg.norm(nrm, axis=1, keepdims=True).clip(1e-9)
        for _ in range(2):  # smooth the ribbon a little
            pos[1:-1] = 0.5 * pos[1:-1] + 0.25 * (pos[:-2] + pos[2:])
        return ribbon(pos, nrm, width)


def bag_parts(mesh: BodyMesh, bag: Bag) -> list[Accessory]:
    if bag.kind == "none":
        return []
    lm = {k: np.asarray(v, np.float64) for k, v in mesh.landmarks.items()}
    s = mesh.height / 1.75
    T = _Torso(mesh)
    zs = 0.5 * (lm["left_shoulder"][2] + lm["right_shoulder"][2])
    zh = 0.5 * (lm["left_hip"][2] + lm["right_hip"][2])
    sh_half = 0.5 * float(np.linalg.norm(lm["left_shoulder"] - lm["right_shoulder"]))
    rgb, rgb2 = tuple(bag.rgb), tuple(bag.rgb2)
    out: list[Accessory] = []
    if bag.kind == "backpack":
        W, H, D = 0.29 * s, 0.38 * s, 0.13 * s
        zc = zs - 0.06 * s - H / 2
        band = (np.abs(T.v[:, 2] - zc) < 0.08 * s) & (np.abs(T.v[:, 1]) < 0.1 * s)
        x_back = float(T.v[band, 0].min()) if band.any() else float(lm["pelvis"][0]) - 0.12 * s
        c = np.array([x_back - D / 2 + 0.01 * s, 0.0, zc])
        v, f = blob(c, np.array([D / 2, W / 2, H / 2]), rows=9, cols=16, power=0.45)
        out.append(Accessory(name="backpack", vertices=v, faces=f, rgb=rgb, texture=None, uv=None,
                             skin=("upper_back", "lower_back")))
        pc = c + np.array([-D / 2 - 0.012 * s, 0.0, -H * 0.18])
        v, f = blob(pc, np.array([0.03 * s, W * 0.38, H * 0.24]), rows=6, cols=12, power=0.5)
        out.append(Accessory(name="backpack_pocket", vertices=v, faces=f, rgb=rgb2, texture=None, uv=None,
                             skin=("upper_back", "lower_back")))
        for sgn in (1.0, -1.0):
            y0 = sgn * 0.075 * s
            ctrl = np.array([
                [x_back - 0.005, y0, zc + H / 2 - 0.03 * s],
                [lm["neck"][0] - 0.03 * s, sgn * 0.085 * s, zs + 0.07 * s],
                [lm["neck"][0] + 0.09 * s, sgn * 0.1 * s, zs - 0.05 * s],
                [lm["neck"][0] + 0.08 * s, sgn * 0.13 * s, zs - 0.17 * s],
                [lm["neck"][0] + 0.02 * s, sgn * 0.16 * s, zs - 0.26 * s],
                [x_back + 0.02 * s, sgn * 0.12 * s, zc - H / 2 + 0.05 * s],
            ])
            v, f = T.strap(ctrl, 0.045 * s, 0.009 * s)
            out.append(Accessory(name="backpack_strap", vertices=v.astype(np.float32), faces=f, rgb=rgb2,
                                 texture=None, uv=None, skin=TORSO_SKIN + (("left_upper_arm",) if sgn > 0 else
                                                                           ("right_upper_arm",))))
        return out
    sgn = 1.0 if bag.side == "left" else -1.0
    if bag.kind in ("shoulder_bag", "tote"):
        big = bag.kind == "tote"
        W, H, D = (0.34 if big else 0.25) * s, (0.32 if big else 0.2) * s, (0.1 if big else 0.07) * s
        zc = zh + (0.04 if big else 0.0) * s
        hip = mesh.region_mask("pelvis", "left_thigh" if sgn > 0 else "right_thigh", "belly", "lower_back")
        q = mesh.vertices[hip].astype(np.float64)
        near = np.abs(q[:, 2] - zc) < 0.06 * s
        y_side = float(np.abs(q[near, 1]).max()) if near.any() else 0.17 * s
        c = np.array([float(lm["pelvis"][0]) + 0.01 * s, sgn * (y_side + D / 2 + 0.01 * s), zc])
        v, f = blob(c, np.array([W / 2, D / 2, H / 2]), rows=7, cols=14, power=0.4)
        out.append(Accessory(name=bag.kind, vertices=v, faces=f, rgb=rgb, texture=None, uv=None,
                             skin=("pelvis", "left_thigh" if sgn > 0 else "right_thigh")))
        top = c + np.array([0.0, 0.0, H / 2 - 0.01 * s])
        if big:  # over the same shoulder, front and back
            sh_pt = lm["left_shoulder" if sgn > 0 else "right_shoulder"]
            ctrl = np.array([top + np.array([W * 0.3, 0, 0]),
                             [sh_pt[0] + 0.07 * s, sgn * (sh_half - 0.02 * s), zs - 0.05 * s],
                             [sh_pt[0], sgn * (sh_half - 0.04 * s), zs + 0.07 * s],
                             [sh_pt[0] - 0.08 * s, sgn * (sh_half - 0.02 * s), zs - 0.05 * s],
                             top - np.array([W * 0.3, 0, 0])])
            width = 0.03 * s
        else:  # across the body to the other shoulder
            other = -sgn
            ctrl = np.array([top + np.array([0.02 * s, 0, 0]),
                             [lm["pelvis"][0] + 0.11 * s, sgn * 0.05 * s, zh + 0.2 * s],
                             [lm["neck"][0] + 0.1 * s, other * 0.06 * s, zs - 0.07 * s],
                             [lm["neck"][0] - 0.01 * s, other * 0.1 * s, zs + 0.07 * s],
                             [lm["neck"][0] - 0.11 * s, other * 0.05 * s, zs - 0.1 * s],
                             [lm["pelvis"][0] - 0.12 * s, sgn * 0.07 * s, zh + 0.2 * s],
                             top - np.array([0.02 * s, 0, 0])])
            width = 0.035 * s
        v, f = T.strap(ctrl, width, 0.008 * s, n=34)
        out.append(Accessory(name=bag.kind + "_strap", vertices=v.astype(np.float32), faces=f, rgb=rgb2, texture=None,
                             uv=None, skin=TORSO_SKIN))
        return out
    # handbag from one hand
    hand = mesh.region_mask("left_hand" if sgn > 0 else "right_hand")
    hc = mesh.vertices[hand].astype(np.float64).mean(0)
    W, H, D = 0.26 * s, 0.18 * s, 0.09 * s
    c = hc + np.array([0.0, 0.0, -0.05 * s - H / 2])
    v, f = blob(c, np.array([W / 2, D / 2, H / 2]), rows=7, cols=14, power=0.35)
    skin = ("left_hand" if sgn > 0 else "right_hand",)
    out.append(Accessory(name="handbag", vertices=v, faces=f, rgb=rgb, texture=None, uv=None, skin=skin))
    arc = np.array([c + np.array([-W * 0.3, 0, H / 2]), hc + np.array([-0.02 * s, 0, 0.01 * s]),
                    hc + np.array([0.02 * s, 0, 0.01 * s]), c + np.array([W * 0.3, 0, H / 2])])
    path = _smooth_path(arc, 12)
    v, f = tube(path, np.full(len(path), 0.006 * s), sides=5)
    out.append(Accessory(name="handbag_handle", vertices=v, faces=f, rgb=rgb2, texture=None, uv=None, skin=skin))
    return out
