"""The skeleton of a built Anny mesh: joint sites (the labels) and collision geoms fitted to its vertices.

Joint centres are Anny's bone heads; the face sites (nose, eyes, ears) and the head top come from mesh vertices, a
few millimetres inside the surface; the foot and hand ends from the toe and finger bones. Collision geoms (for
inverse kinematics, ground contact and falls) are fitted to each body's vertices; the mass is the mesh volume at
the density of the human body, spread with the de Leva segment shares.
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid.bodies.anny.basis import load_basis
from simgen.humanoid.skeleton import BODY_NAMES, MASS_SHARES, Collider, Skeleton, body_part

#: Density of the human body (kg/m^3) for the mass from the mesh volume.
BODY_DENSITY = 985.0


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` scaled to length 1 (a zero vector stays ~0)."""
    return v / max(float(np.linalg.norm(v)), 1e-12)



def _in_body(rot: dict[str, np.ndarray], pos: dict[str, np.ndarray], body: str, p: np.ndarray) -> tuple[float, ...]:
    q = rot[body].T @ (np.asarray(p, dtype=np.float64) - pos[body])
    return (float(q[0]), float(q[1]), float(q[2]))


def _toward(p: np.ndarray, target: np.ndarray, distance: float) -> np.ndarray:
    return p + unit(target - p) * distance


def fit_skeleton(
    joint_limits: dict[str, tuple[float, float]],
    v: np.ndarray,
    bone: dict[str, np.ndarray],
    pos: dict[str, np.ndarray],
    rot: dict[str, np.ndarray],
    offsets: dict[str, tuple[float, float, float]],
    topo: dict[str, np.ndarray],
    height: float,
) -> Skeleton:
    """The skeleton of mesh ``v`` (bind configuration) with bone heads ``bone``, bind poses ``pos``/``rot`` and body
    offsets ``offsets``: sites inside the surface, fitted colliders, the mass from the mesh volume."""
    head_size = float(v[topo["head_top"][0], 2] - pos["head"][2]) / 0.15  # 1.0 for an adult head
    sites: dict[str, tuple[str, tuple[float, ...]]] = {
        "hip_center": ("pelvis", (0.0, 0.0, 0.0)),
        "neck": ("neck", (0.0, 0.0, 0.0)),
    }
    # the head joint (Anny's head bone head) lies near the back of the neck, for some bodies just outside it; its
    # label is the nearest point on the sagittal line through it that is inside the mesh with 5 mm to spare (the
    # winding number of the surface within 20 cm of it)
    faces = load_basis().faces
    near = faces[np.linalg.norm(v[faces].mean(axis=1) - pos["head"], axis=1) < 0.2 * max(head_size, 0.5)]
    for dx in (0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03, -0.005, -0.01):
        probes = pos["head"] + np.array([[dx + e, 0.0, 0.0] for e in (0.0, -0.005, 0.005)])
        if np.all(winding_number(probes, v, near) > 0.5):
            break
    else:
        dx = 0.0
    sites["head_lower"] = ("head", (float(dx), 0.0, 0.0))
    centre = 0.5 * (pos["pelvis"] + pos["neck"])
    spine_body = "chest" if centre[2] >= pos["chest"][2] else "lumbar"  # the trunk body it lies in
    sites["spine_center"] = (spine_body, _in_body(rot, pos, spine_body, centre))
    inner = pos["head"] + np.array([0.0, 0.0, 0.05 * head_size])  # a point well inside the skull
    top = v[topo["head_top"][0]]
    sites["head_upper"] = ("head", _in_body(rot, pos, "head", _toward(top, inner, 0.007 * head_size)))
    nose = v[topo["nose"][0]]
    sites["nose"] = ("head", _in_body(rot, pos, "head", _toward(nose, inner, 0.005 * head_size)))
    for side, s in (("left", ".L"), ("right", ".R")):
        cornea = v[topo[f"{side}_eye"]].mean(axis=0)
        sites[f"{side}_eye"] = ("head", _in_body(rot, pos, "head", _toward(cornea, bone["eye" + s], 0.003 * head_size)))
        ear = v[topo[f"{side}_ear"]].mean(axis=0)
        sites[f"{side}_ear"] = ("head", _in_body(rot, pos, "head", _toward(ear, inner, 0.008 * head_size)))
        for joint, b in (
            ("shoulder", "upper_arm"),
            ("elbow", "forearm"),
            ("wrist", "hand"),
            ("hip", "thigh"),
            ("knee", "shin"),
            ("ankle", "foot"),
        ):
            sites[f"{side}_{joint}"] = (f"{side}_{b}", (0.0, 0.0, 0.0))
        sites[f"{side}_hand_end"] = (f"{side}_hand", _in_body(rot, pos, f"{side}_hand", bone["finger3-3" + s]))
        sites[f"{side}_foot_end"] = (f"{side}_toes", _in_body(rot, pos, f"{side}_toes", bone["toe2-3" + s]))
    mass = BODY_DENSITY * _volume(v, load_basis().faces)
    colliders = _colliders(v, pos, rot, offsets, topo, mass)
    return Skeleton(offsets, sites, colliders, dict(joint_limits), mass, height)  # type: ignore[arg-type]


def winding_number(points: np.ndarray, vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Generalised winding number of points against a triangle mesh: ~1 inside (2 inside nested shells), ~0 out."""
    p = np.atleast_2d(points)[:, None, :]
    a, b, c = (vertices[faces[:, k]][None] - p for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
    det = np.einsum("pfi,pfi->pf", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("pfi,pfi->pf", a, b) * lc + np.einsum("pfi,pfi->pf", b, c) * la
    den = den + np.einsum("pfi,pfi->pf", c, a) * lb
    return np.abs(np.arctan2(det, den).sum(axis=1) / (2 * np.pi))


def _volume(v: np.ndarray, faces: np.ndarray) -> float:
    t = v[faces]
    return abs(float(np.einsum("ij,ij->i", t[:, 0], np.cross(t[:, 1], t[:, 2])).sum() / 6.0))


def _colliders(
    v: np.ndarray,
    pos: dict[str, np.ndarray],
    rot: dict[str, np.ndarray],
    offsets: dict[str, tuple[float, float, float]],
    topo: dict[str, np.ndarray],
    mass: float,
) -> tuple[Collider, ...]:
    """Collision geoms fitted to the vertices each body dominates (in its bind frame)."""
    out = []
    dominant = topo["dominant"]
    for i, name in enumerate(BODY_NAMES):
        part = body_part(name)
        m = MASS_SHARES[part] * mass
        local = (v[dominant == i] - pos[name]) @ rot[name]
        lo, hi = np.percentile(local, 5, axis=0), np.percentile(local, 95, axis=0)
        if part in ("pelvis", "lumbar", "chest"):
            depth = 0.45 * (hi[0] - lo[0])
            half = max(0.2 * depth, 0.5 * (hi[1] - lo[1]) - depth)
            cx, cz = 0.5 * (hi[0] + lo[0]), float(np.median(local[:, 2]))
            out.append(Collider(name, name, "capsule", m, (depth, 0, 0), fromto=(cx, -half, cz, cx, half, cz)))
        elif part == "head":
            c = 0.5 * (hi + lo)
            out.append(Collider(name, name, "ellipsoid", m, tuple(0.5 * (hi - lo)), pos=tuple(c)))
        elif part in ("upper_arm", "forearm", "thigh", "shin", "neck", "hand"):
            # a capsule along the segment (upwards for the neck, down the -z axis for the limbs)
            radial = np.hypot(local[:, 0], local[:, 1])
            r = 0.8 * float(np.median(radial))
            if part == "neck":
                z0, z1 = 0.0, float(offsets["head"][2])
            elif part == "hand":
                length = 0.8 * float(-lo[2])
                z0, z1, r = -0.15 * length, -length, 0.35 * float(hi[0] - lo[0])
            else:
                child = {"upper_arm": "forearm", "forearm": "hand", "thigh": "shin", "shin": "foot"}[part]
                z0, z1 = 0.0, float(offsets[name.replace(part, child)][2])
            out.append(Collider(name, name, "capsule", m, (r, 0, 0), fromto=(0, 0, z0, 0, 0, z1)))
        else:  # feet and toes: boxes standing on the sole plane (both frames only yaw, so z is the world's)
            if part == "foot":
                x0, x1 = float(local[:, 0].min()), float(offsets[name.replace("foot", "toes")][0])
            else:
                x0, x1 = 0.0, float(np.percentile(local[:, 0], 98))
            side = name.split("_")[0]
            feet = np.isin(dominant, [BODY_NAMES.index(f"{side}_foot"), BODY_NAMES.index(f"{side}_toes")])
            bottom = float(v[feet, 2].min() - pos[name][2])
            hz = 0.5 * min(0.25 * (x1 - x0) + 0.01, 0.03)
            box = (0.5 * (x1 - x0), 0.5 * (hi[1] - lo[1]), hz)
            centre = (0.5 * (x0 + x1), 0.5 * (hi[1] + lo[1]), bottom + hz)
            out.append(Collider(name, name, "box", m, box, pos=centre))
    return tuple(out)

