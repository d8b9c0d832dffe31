"""Per-body coordinates of every texel, the input of painting: where on the body each texel lies.

``body_fields(mesh, size)`` (cached per mesh and size) gives, for each covered texel of the UV raster, its
rest-pose point and normal, its region, and body-relative coordinates that garments are cut by:
- arm_t: along the arm, 0 shoulder, 0.5 elbow, 1 wrist, > 1 into the hand (-1 off the arms);
- leg_t: along the leg by height, 0 hip joints, 0.5 knee, 1 ankle (negative above the hips);
- ang: azimuth around the body's vertical axis (0 front, +pi/2 the left side, +-pi the back);
- limb_ang: azimuth around the limb's own axis for arm and leg texels (0 front);
- pu, pv: a surface coordinate in metres for fabric patterns (around, along), continuous on each garment part;
- ao: a rest-pose concavity shading factor (armpits, crotch, between fingers darker).
Also the landmark-derived scalars painting needs (hip, knee, ankle, shoulder and neck-base heights, scales).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from simgen.humanoid.looks.body_mesh import REGION_INDEX, BodyMesh
from simgen.humanoid.looks.uvraster import TexelGeometry, mesh_normals, texel_geometry
from simgen.readonly import read_only_cache

_R = REGION_INDEX
ARM_REGIONS = {s: (_R[f"{s}_upper_arm"], _R[f"{s}_forearm"], _R[f"{s}_hand"]) for s in ("left", "right")}
LEG_REGIONS = {s: (_R[f"{s}_thigh"], _R[f"{s}_shin"], _R[f"{s}_foot"]) for s in ("left", "right")}
TORSO = (_R["chest"], _R["belly"], _R["upper_back"], _R["lower_back"], _R["pelvis"])
HEAD = (_R["head"], _R["face"])


@dataclass(frozen=True, eq=False)
class BodyFields:
    geo: TexelGeometry
    region: np.ndarray
    pos: np.ndarray
    normal: np.ndarray
    arm_t: np.ndarray
    leg_t: np.ndarray
    side: np.ndarray  # +1 left half (y >= 0), -1 right
    ang: np.ndarray
    limb_ang: np.ndarray
    pu: np.ndarray
    pv: np.ndarray
    ao: np.ndarray
    rows: np.ndarray  # texel row / col in the work raster (for image-space noise)
    cols: np.ndarray
    scalars: dict[str, float]
    landmarks: dict[str, np.ndarray]
    eyes: dict[str, tuple[np.ndarray, float]]  # eyeball centre and radius per side ("left", "right")

    def where(self, *regions: int) -> np.ndarray:
        return np.isin(self.region, regions)


def _segment_t(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    d = b - a
    return ((p - a) @ d) / max(float(d @ d), 1e-9)


def _limb_frame(axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to axis: 'front' (+x projected) and 'side'."""
    a = axis / np.linalg.norm(axis)
    f = np.array([1.0, 0.0, 0.0]) - a[0] * a
    if np.linalg.norm(f) < 1e-6:
        f = np.array([0.0, 0.0, 1.0]) - a[2] * a
    f /= np.linalg.norm(f)
    return f, np.cross(a, f)


@functools.lru_cache(maxsize=6)
def _fields_cached(mesh: BodyMesh, size: int) -> BodyFields:
    return _compute(mesh, size)


def body_fields(mesh: BodyMesh, size: int) -> BodyFields:
    """The texel coordinates of mesh at a texture size (cached for the last few meshes)."""
    return _fields_cached(mesh, int(size))


def _compute(mesh: BodyMesh, size: int) -> BodyFields:
    g = texel_geometry(mesh, size)
    lm = {k: np.asarray(v, dtype=np.float32) for k, v in mesh.landmarks.items()}
    p, n, reg = g.pos, g.normal, g.region
    N = len(p)
    arm_t = np.full(N, -1.0, np.float32)
    leg_t = np.full(N, -1.0, np.float32)
    limb_ang = np.zeros(N, np.float32)
    pu = np.zeros(N, np.float32)
    pv = p[:, 2].copy()
    side = np.where(p[:, 1] >= 0, 1, -1).astype(np.int8)

    # Torso azimuth around the vertical axis through the neck and pelvis joints.
    cx = 0.5 * (lm["neck"][0] + lm["pelvis"][0])
    ang = np.arctan2(p[:, 1], p[:, 0] - cx).astype(np.float32)
    torso_r = 0.5 * float(np.linalg.norm(lm["left_shoulder"] - lm["right_shoulder"])) * 0.75
    pu[:] = ang * torso_r

    for s in ("left", "right"):
        sh, el, wr = lm[f"{s}_shoulder"], lm[f"{s}_elbow"], lm[f"{s}_wrist"]
        up_r, fo_r, ha_r = ARM_REGIONS[s]
        i_up, i_fo, i_ha = (np.flatnonzero(reg == r) for r in (up_r, fo_r, ha_r))
        arm_t[i_up] = 0.5 * np.clip(_segment_t(p[i_up], sh, el), 0, 1.2)
        arm_t[i_fo] = 0.5 + 0.5 * np.clip(_segment_t(p[i_fo], el, wr), -0.2, 1.2)
        arm_t[i_ha] = 1.0 + np.clip(_segment_t(p[i_ha], wr, wr + (wr - el) * 0.7), 0, 2)
        idx = np.concatenate([i_up, i_fo, i_ha])
        axis = wr - sh
        f, sd = _limb_frame(axis)
        q = p[idx] - sh
        a = np.arctan2(q @ sd, q @ f).astype(np.float32)
        limb_ang[idx] = a
        arm_len = float(np.linalg.norm(el - sh) + np.linalg.norm(wr - el))
        pu[idx] = a * 0.045
        pv[idx] = arm_t[idx] * arm_len

        hip, knee, ank = lm[f"{s}_hip"], lm[f"{s}_knee"], lm[f"{s}_ankle"]
        th_r, sn_r, ft_r = LEG_REGIONS[s]
        sel = np.flatnonzero(np.isin(reg, (th_r, sn_r, ft_r)) | (np.isin(reg, TORSO) & (side == (1 if s == "left"
                                                                                                  else -1))))
        z = p[sel, 2]
        upper = 0.5 * (hip[2] - z) / max(hip[2] - knee[2], 1e-3)
        lower = 0.5 + 0.5 * (knee[2] - z) / max(knee[2] - ank[2], 1e-3)
        leg_t[sel] = np.where(z >= knee[2], upper, lower)
        legs = sel[np.isin(reg[sel], (th_r, sn_r, ft_r))]
        f, sd = _limb_frame(ank - hip)
        q = p[legs] - hip
        a = np.arctan2(q @ sd, q @ f).astype(np.float32)
        limb_ang[legs] = a
        pu[legs] = a * 0.07 * (1 if s == "left" else -1)

    ao = _ao_texels(mesh, g)
    rows, cols = np.divmod(g.raster.texel, size)
    neck = mesh.region_mask("neck")
    nz = mesh.vertices[neck, 2] if neck.any() else np.array([lm["neck"][2] - 0.03])
    sh_mid = 0.5 * (lm["left_shoulder"] + lm["right_shoulder"])
    scalars = {
        "z_hip": float(0.5 * (lm["left_hip"][2] + lm["right_hip"][2])),
        "z_knee": float(0.5 * (lm["left_knee"][2] + lm["right_knee"][2])),
        "z_ankle": float(0.5 * (lm["left_ankle"][2] + lm["right_ankle"][2])),
        "z_shoulder": float(sh_mid[2]),
        "z_neck_base": float(np.percentile(nz, 8)),
        "x_axis": float(cx),
        "shoulder_half": float(0.5 * np.linalg.norm(lm["left_shoulder"] - lm["right_shoulder"])),
        "scale": float(mesh.height / 1.75),
        "ipd": float(np.linalg.norm(lm["left_eye"] - lm["right_eye"])),
        "height": float(mesh.height),
        "texel_m": _texel_metres(mesh, size),
    }
    return BodyFields(geo=g, region=reg, pos=p, normal=n, arm_t=arm_t, leg_t=leg_t, side=side, ang=ang,
                      limb_ang=limb_ang, pu=pu, pv=pv, ao=ao, rows=rows.astype(np.int32), cols=cols.astype(np.int32),
                      scalars=scalars, landmarks=lm, eyes=_eyes(mesh))


def _eyes(mesh: BodyMesh) -> dict[str, tuple[np.ndarray, float]]:
    out = {}
    eyes = mesh.region_mask("eyes")
    for sign, name in ((1, "left"), (-1, "right")):
        q = mesh.vertices[eyes & (np.sign(mesh.vertices[:, 1]) == sign)]
        if len(q) < 4:  # no eyeball geometry: a nominal eyeball behind the eye landmark
            out[name] = (mesh.landmarks[f"{name}_eye"].astype(np.float32) - np.float32([0.011, 0, 0]), 0.012)
            continue
        r = 0.5 * float(q[:, 1].max() - q[:, 1].min())
        c = 0.5 * (q.min(0) + q.max(0))
        c[0] = q[:, 0].max() - r  # the cornea bulges: centre from the front and the width
        out[name] = (c.astype(np.float32), r)
    return out


def _texel_metres(mesh: BodyMesh, size: int) -> float:
    """Median edge of a texel on the body surface (m)."""
    v, f = mesh.vertices.astype(np.float64), mesh.faces[::7]  # a sample of the triangles is plenty
    a3 = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1)
    t = mesh.uv.astype(np.float64)[mesh.face_uv[::7]] * size
    d1, d2 = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    a2 = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    ok = a2 > 1e-9
    return float(np.median(np.sqrt(a3[ok] / a2[ok])))


def _ao_texels(mesh: BodyMesh, g: TexelGeometry) -> np.ndarray:
    c = _concavity(mesh)
    r = g.raster
    corners = mesh.faces[r.tri]
    val = c[corners[:, 0]] * r.bary[:, 0] + c[corners[:, 1]] * r.bary[:, 1] + c[corners[:, 2]] * r.bary[:, 2]
    return (1.0 - np.clip(val, 0.0, 1.0) * 0.45).astype(np.float32)


@read_only_cache(maxsize=6)
def _concavity(mesh: BodyMesh) -> np.ndarray:
    """(V,) 0 (flat or convex) .. 1 (deep crease): the umbrella Laplacian along the normal, smoothed, scaled."""
    v = mesh.vertices.astype(np.float64)
    f = mesh.faces
    nv = len(v)
    e = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    e = np.concatenate([e, e[:, ::-1]])
    deg = np.bincount(e[:, 0], minlength=nv).astype(np.float64).clip(1)

    def smooth(x: np.ndarray) -> np.ndarray:
        out = np.zeros_like(x)
        if x.ndim == 1:
            out = np.bincount(e[:, 0], weights=x[e[:, 1]], minlength=nv)
            return out / deg
        return np.stack([np.bincount(e[:, 0], weights=x[e[:, 1], k], minlength=nv) for k in range(x.shape[1])],
                        1) / deg[:, None]

    n = mesh_normals(mesh).astype(np.float64)
    lap = smooth(v) - v
    elen = np.sqrt(np.bincount(e[:, 0], weights=((v[e[:, 0]] - v[e[:, 1]]) ** 2).sum(1), minlength=nv) / deg)
    c = (lap * n).sum(1) / elen.clip(1e-5)
    for _ in range(4):
        c = 0.5 * c + 0.5 * smooth(c)
    return np.clip(c * 1.8, 0.0, 1.0).astype(np.float32)


@dataclass(frozen=True, eq=False)
class EyeFields:
    """The eyeball texels alone at one texture size (what ``skin.paint_eyes`` reads)."""

    geo: TexelGeometry
    pos: np.ndarray
    region: np.ndarray
    side: np.ndarray
    rows: np.ndarray
    cols: np.ndarray
    eyes: dict[str, tuple[np.ndarray, float]]


@functools.lru_cache(maxsize=6)
def eye_fields(mesh: BodyMesh, size: int) -> EyeFields | None:
    """Eyeball texels of mesh at size (None when the mesh has no eyes), rasterised from the eye triangles only."""
    eye_faces = np.flatnonzero((mesh.region[mesh.faces] == REGION_INDEX["eyes"]).all(1))
    if len(eye_faces) == 0:
        return None
    sub = BodyMesh(vertices=mesh.vertices, faces=mesh.faces[eye_faces], uv=mesh.uv, face_uv=mesh.face_uv[eye_faces],
                   region=mesh.region, landmarks=mesh.landmarks, height=mesh.height)
    g = texel_geometry(sub, size)
    rows, cols = np.divmod(g.raster.texel, size)
    return EyeFields(geo=g, pos=g.pos, region=g.region, side=np.where(g.pos[:, 1] >= 0, 1, -1).astype(np.int8),
                     rows=rows.astype(np.int32), cols=cols.astype(np.int32), eyes=_eyes(mesh))
