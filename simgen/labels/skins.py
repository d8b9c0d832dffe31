"""Skinned surfaces (MuJoCo ``<skin>``) for the labels: their world vertices per frame and exact ray hits.

MuJoCo skins the vertices itself when it draws (``mjv_updateScene``); ``FrameRenderer.skin_vertices`` hands
those over. ``skin_vertices`` computes the same linear blend skinning in numpy from the model and ``data``
(body poses), for labels without a renderer and as the independent check: for every bone b of a skin with bind
pose (p_b, q_b) and world pose (x_b, R_b), a vertex v moves to sum_b w_b (R_b R(q_b)^T (v - p_b) + x_b).
``mj_ray`` does not hit skins, so ``SkinFrame.ray`` intersects the skinned triangles (Moller-Trumbore).
"""

from __future__ import annotations

import mujoco
import numpy as np


class SkinPoser:
    """Numpy linear blend skinning of all skins of a model (MuJoCo's formula), vertices in ``skin_vertadr`` layout."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.nvert = int(model.nskinvert)
        vid, bone, weight = [], [], []
        for s in range(model.nskin):
            vadr = int(model.skin_vertadr[s])
            for b in range(int(model.skin_boneadr[s]), int(model.skin_boneadr[s] + model.skin_bonenum[s])):
                a, n = int(model.skin_bonevertadr[b]), int(model.skin_bonevertnum[b])
                vid.append(vadr + model.skin_bonevertid[a : a + n])
                bone.append(np.full(n, b))
                weight.append(model.skin_bonevertweight[a : a + n])
        self.vid = np.concatenate(vid) if vid else np.zeros(0, np.int64)
        self.bone = np.concatenate(bone) if bone else np.zeros(0, np.int64)
        w = np.concatenate(weight).astype(np.float64) if weight else np.zeros(0)
        total = np.bincount(self.vid, weights=w, minlength=self.nvert)
        self.weight = w / np.maximum(total[self.vid], 1e-12)
        bind_rot = np.zeros((model.nskinbone, 9))
        for b in range(model.nskinbone):
            mujoco.mju_quat2Mat(bind_rot[b], model.skin_bonebindquat[b])
        r = bind_rot.reshape(-1, 3, 3)[self.bone]
        vert = np.asarray(model.skin_vert, dtype=np.float64).reshape(-1, 3)
        # bind-frame coordinates of every (vertex, bone) entry: R(q_b)^T (v - p_b), fixed
        self.local = np.einsum("eji,ej->ei", r, vert[self.vid] - model.skin_bonebindpos[self.bone])
        self.body = np.asarray(model.skin_bonebodyid)[self.bone]

    def __call__(self, data: mujoco.MjData) -> np.ndarray:
        """(nskinvert, 3) world positions of every skin vertex for the body poses in ``data``."""
        R = data.xmat[self.body].reshape(-1, 3, 3)
        world = np.einsum("eij,ej->ei", R, self.local) + data.xpos[self.body]
        out = np.zeros((self.nvert, 3))
        for k in range(3):
            out[:, k] = np.bincount(self.vid, weights=self.weight * world[:, k], minlength=self.nvert)
        return out


_CACHE: dict[tuple[int, str], tuple[mujoco.MjModel, object]] = {}


def per_model(model: mujoco.MjModel, kind: str, make):
    """A value computed once per model object (a few recent models are kept)."""
    key = (id(model), kind)
    hit = _CACHE.get(key)
    if hit is not None and hit[0] is model:
        return hit[1]
    value = make(model)
    _CACHE[key] = (model, value)
    while len(_CACHE) > 16:
        _CACHE.pop(next(iter(_CACHE)))
    return value


def skin_vertices(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """World vertices of all skins (numpy linear blend skinning, as MuJoCo draws them)."""
    return per_model(model, "poser", SkinPoser)(data)


class SkinFrame:
    """The skinned triangles of one frame: ``vertices`` (nskinvert, 3) world positions in ``skin_vertadr`` layout."""

    def __init__(self, model: mujoco.MjModel, vertices: np.ndarray) -> None:
        self.model = model
        self.vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self._faces = per_model(model, "faces", _skin_faces)
        self._boxes: np.ndarray | None = None
        self._tri: dict[int, tuple[tuple[np.ndarray, ...], np.ndarray]] = {}

    def skin_points(self, skin: int) -> np.ndarray:
        a, n = int(self.model.skin_vertadr[skin]), int(self.model.skin_vertnum[skin])
        return self.vertices[a : a + n]

    def boxes(self) -> np.ndarray:
        """(nskin, 2, 3) world bounding box of each skin."""
        if self._boxes is None:
            adr = np.asarray(self.model.skin_vertadr, dtype=np.int64)
            self._boxes = np.stack(
                [np.minimum.reduceat(self.vertices, adr, axis=0), np.maximum.reduceat(self.vertices, adr, axis=0)],
                axis=1,
            )
        return self._boxes

    def ray(self, origin: np.ndarray, direction: np.ndarray, skins: np.ndarray | None = None) -> tuple[float, int]:
        """(distance along the unit ``direction``, skin id) of the nearest skin triangle hit, or (inf, -1).

        Skins are visited by the distance at which the ray enters their bounding box, and within a skin only the
        triangles of the chunks (CHUNK consecutive triangles) whose boxes the ray crosses are intersected."""
        if self.model.nskin == 0:
            return np.inf, -1
        o = np.asarray(origin, dtype=np.float64)
        d = np.asarray(direction, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
        ids = np.arange(self.model.nskin) if skins is None else np.asarray(skins)
        near, far = _slab(self.boxes()[ids], o, inv)
        entered = far >= np.maximum(near, 0.0)
        order = np.argsort(near[entered])
        best, best_skin = np.inf, -1
        for s, enter in zip(ids[entered][order], near[entered][order], strict=True):
            if enter > best:  # boxes are visited by entry distance: nothing farther can be nearer
                break
            tri, chunk_boxes = self._triangles(int(s))
            c_near, c_far = _slab(chunk_boxes, o, inv)
            chunks = np.flatnonzero((c_far >= np.maximum(c_near, 0.0)) & (c_near <= best))
            if chunks.size == 0:
                continue
            sel = (chunks[:, None] * CHUNK + np.arange(CHUNK)[None]).ravel()
            sel = sel[sel < len(tri[0])]
            t = _hit(tuple(c[sel] for c in tri), o, d)
            if t < best:
                best, best_skin = t, int(s)
        return best, best_skin

    def _triangles(self, skin: int) -> tuple[tuple[np.ndarray, ...], np.ndarray]:
        """Corner 0 and the two edge vectors of the skin's triangles, component by component (1-D arrays), and
        the (chunks, 2, 3) boxes of its chunks of CHUNK consecutive triangles."""
        hit = self._tri.get(skin)
        if hit is None:
            f = self._faces[skin]
            v0, v1, v2 = (self.vertices[f[:, k]] for k in range(3))
            lo = np.minimum(np.minimum(v0, v1), v2)
            hi = np.maximum(np.maximum(v0, v1), v2)
            starts = np.arange(0, len(f), CHUNK)
            boxes = np.stack([np.minimum.reduceat(lo, starts, axis=0), np.maximum.reduceat(hi, starts, axis=0)], 1)
            e1, e2 = v1 - v0, v2 - v0
            hit = self._tri[skin] = ((*v0.T, *e1.T, *e2.T), boxes)
        return hit


CHUNK = 128


def _slab(boxes: np.ndarray, o: np.ndarray, inv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit distances of the ray o + t / inv through axis-aligned boxes (N, 2, 3)."""
    with np.errstate(invalid="ignore"):
        t0 = (boxes[:, 0] - o) * inv
        t1 = (boxes[:, 1] - o) * inv
    return np.nanmax(np.minimum(t0, t1), axis=1), np.nanmin(np.maximum(t0, t1), axis=1)


def _skin_faces(model: mujoco.MjModel) -> list[np.ndarray]:
    faces = np.asarray(model.skin_face).reshape(-1, 3)
    return [
        faces[int(model.skin_faceadr[s]) : int(model.skin_faceadr[s] + model.skin_facenum[s])] + model.skin_vertadr[s]
        for s in range(model.nskin)
    ]


def _hit(tri: tuple[np.ndarray, ...], o: np.ndarray, d: np.ndarray, eps: float = 1e-12) -> float:
    """Nearest positive distance at which the ray o + t d crosses one of the triangles (corner 0 and edge vectors,
    component arrays from ``SkinFrame._triangles``), or inf (Moller-Trumbore, both faces)."""
    ax, ay, az, bx, by, bz, cx, cy, cz = tri  # a = v0, b = e1, c = e2
    px, py, pz = d[1] * cz - d[2] * cy, d[2] * cx - d[0] * cz, d[0] * cy - d[1] * cx  # p = d x e2
    det = bx * px + by * py + bz * pz
    sx, sy, sz = o[0] - ax, o[1] - ay, o[2] - az
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        u = (sx * px + sy * py + sz * pz) * inv
    cand = np.flatnonzero((np.abs(det) > eps) & (u >= 0.0) & (u <= 1.0))
    if cand.size == 0:
        return np.inf
    sx, sy, sz, bx, by, bz = sx[cand], sy[cand], sz[cand], bx[cand], by[cand], bz[cand]
    qx, qy, qz = sy * bz - sz * by, sz * bx - sx * bz, sx * by - sy * bx  # q = s x e1
    inv, u = inv[cand], u[cand]
    v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv
    t = (cx[cand] * qx + cy[cand] * qy + cz[cand] * qz) * inv
    hit = (v >= 0.0) & (u + v <= 1.0) & (t > 1e-9)
    return float(t[hit].min()) if hit.any() else np.inf
