"""Skinned surfaces (MuJoCo ``<skin>``) for the labels: their world vertices per frame and exact ray hits.

MuJoCo skins the vertices itself when it draws (``mjv_updateScene``); ``FrameRenderer.skin_vertices`` hands
those over. ``skin_vertices`` computes the same linear blend skinning in numpy from the model and ``data``
(body poses), for labels without a renderer and as the independent check: for every bone b of a skin with bind
pose (p_b, q_b) and world pose (x_b, R_b), a vertex v moves to sum_b w_b (R_b R(q_b)^T (v - p_b) + x_b).
``mj_ray`` does not hit skins, so ``SkinFrame.ray`` intersects the skinned triangles (Moller-Trumbore).
"""

from __future__ import annotations

import weakref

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


_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def per_model(model: mujoco.MjModel, kind: str, make):
    """A value computed once per model object, dropped with the model (no episode's model is kept alive)."""
    values = _CACHE.setdefault(model, {})
    if kind not in values:
        values[kind] = make(model)
    return values[kind]


def skin_vertices(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """World vertices of all skins (numpy linear blend skinning, as MuJoCo draws them)."""
    return per_model(model, "poser", SkinPoser)(data)


class SkinFrame:
    """The skinned triangles of one frame: ``vertices`` (nskinvert, 3) world positions in ``skin_vertadr`` layout."""

    def __init__(self, model: mujoco.MjModel, vertices: np.ndarray) -> None:
        self.model = model
        self.vertices = np.asarray(vertices, dtype=np.float64).reshape(-1, 3)
        self._chunks: list[_SkinChunks] = per_model(model, "chunks", lambda m: [_SkinChunks(f) for f in _skin_faces(m)])
        self._boxes: np.ndarray | None = None
        self._tri: dict[int, np.ndarray] = {}  # chunk boxes per skin, this frame
        self._all: _Chunks = per_model(model, "all_chunks", _Chunks)
        self._all_boxes: np.ndarray | None = None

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

    def ray(
        self, origin: np.ndarray, direction: np.ndarray, skins: np.ndarray | None = None, max_t: float = np.inf
    ) -> tuple[float, int]:
        """(distance along the unit ``direction``, skin id) of the nearest skin triangle hit closer than ``max_t``,
        or (inf, -1).

        Skins are visited by the distance at which the ray enters their bounding box, and within a skin only the
        triangles of the chunks (CHUNK consecutive triangles) whose boxes the ray crosses before the nearest hit so
        far are intersected, the nearest chunks first."""
        if self.model.nskin == 0:
            return np.inf, -1
        o = np.asarray(origin, dtype=np.float64)
        d = np.asarray(direction, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
        ids = np.arange(self.model.nskin) if skins is None else np.asarray(skins)
        near, far = _slab(self.boxes()[ids], o, inv)
        entered = (far >= np.maximum(near, 0.0)) & (near <= max_t)
        order = np.argsort(near[entered])
        best, best_skin = float(max_t), -1
        for s, enter in zip(ids[entered][order], near[entered][order], strict=True):
            if enter > best:  # boxes are visited by entry distance: nothing farther can be nearer
                break
            sk = self._skin_chunks(int(s))
            c_near, c_far = _slab(self._chunk_boxes(int(s), sk), o, inv)
            chunks = np.flatnonzero((c_far >= np.maximum(c_near, 0.0)) & (c_near <= best))
            if chunks.size == 0:
                continue
            chunks = chunks[np.argsort(c_near[chunks])]
            a, n = 0, 2
            while a < len(chunks):  # nearest chunks first, in growing groups: a hit ends the search early
                group = chunks[a : a + n]
                group = group[c_near[group] <= best]
                if group.size == 0:
                    break
                t = _hit(self.vertices, sk.faces_of(group), o, d)
                if t < best:
                    best, best_skin = t, int(s)
                a, n = a + n, 2 * n
        return (best, best_skin) if best_skin >= 0 else (np.inf, -1)

    def rays(self, origin: np.ndarray, directions: np.ndarray, max_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Nearest skin hit of several rays from one origin, each only closer than its ``max_t``: (distances (R,),
        skin ids (R,)), inf / -1 where a ray hits nothing.

        Vectorised over rays: the skins whose boxes a ray crosses, then their triangle chunks (boxes recomputed
        this frame for those skins only), then the triangles of the four chunks each ray enters first, then those
        of the chunks that start before the nearest hit found."""
        dirs = np.atleast_2d(np.asarray(directions, dtype=np.float64))
        max_t = np.asarray(max_t, dtype=np.float64)
        R = len(dirs)
        best = np.full(R, np.inf)
        skin = np.full(R, -1, dtype=np.int64)
        c = self._all
        if R == 0 or len(c.skin) == 0:
            return best, skin
        o = np.asarray(origin, dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / dirs
        s_near, s_far = _slab_many(self.boxes(), o, inv)
        crossed = (s_far >= np.maximum(s_near, 0.0)) & (s_near <= max_t[:, None])
        skins = np.flatnonzero(crossed.any(axis=0))
        if skins.size == 0:
            return best, skin
        chunks = np.concatenate([np.arange(c.skin_chunk[k], c.skin_chunk[k + 1]) for k in skins])
        near, far = _slab_many(self._boxes_of(chunks), o, inv)
        cand = (far >= np.maximum(near, 0.0)) & (near <= max_t[:, None]) & crossed[:, c.skin[chunks]]
        r_idx, k_idx = np.nonzero(cand)
        if r_idx.size == 0:
            return best, skin
        enter = near[r_idx, k_idx]
        order = np.lexsort((enter, r_idx))
        r_idx, k_idx, enter = r_idx[order], k_idx[order], enter[order]
        rank = np.arange(len(r_idx)) - np.searchsorted(r_idx, r_idx)  # position of each chunk within its ray
        limit = max_t.copy()
        for sel in (rank < 4, rank >= 4):
            sel = sel & (enter <= limit[r_idx])
            if not sel.any():
                continue
            rr, cc = r_idx[sel], chunks[k_idx[sel]]
            counts = c.face_start[cc + 1] - c.face_start[cc]
            first = np.cumsum(counts) - counts
            faces_idx = np.repeat(c.face_start[cc] - first, counts) + np.arange(int(counts.sum()))
            ray_of = np.repeat(rr, counts)
            t = _hits(self.vertices, c.faces[faces_idx], o, dirs[ray_of])
            t[t > limit[ray_of]] = np.inf
            if not np.isfinite(t).any():
                continue
            o2 = np.lexsort((t, ray_of))
            firsts = o2[np.r_[True, ray_of[o2][1:] != ray_of[o2][:-1]]]
            firsts = firsts[np.isfinite(t[firsts]) & (t[firsts] < best[ray_of[firsts]])]
            best[ray_of[firsts]] = t[firsts]
            skin[ray_of[firsts]] = c.face_skin[faces_idx[firsts]]
            limit = np.minimum(limit, best)
        return best, skin

    def _boxes_of(self, chunks: np.ndarray) -> np.ndarray:
        """(len(chunks), 2, 3) world boxes of the given chunks (``_Chunks`` indices), cached per frame."""
        c = self._all
        if self._all_boxes is None:
            self._all_boxes = np.full((len(c.skin), 2, 3), np.nan)
        boxes = self._all_boxes
        todo = chunks[np.isnan(boxes[chunks, 0, 0])]
        if todo.size:
            starts = c.vertex_start[todo]
            counts = c.vertex_start[todo + 1] - starts
            first = np.cumsum(counts) - counts
            ids = c.vertex_ids[np.repeat(starts - first, counts) + np.arange(int(counts.sum()))]
            pts = self.vertices[ids]
            boxes[todo, 0] = np.minimum.reduceat(pts, first, axis=0)
            boxes[todo, 1] = np.maximum.reduceat(pts, first, axis=0)
        return boxes[chunks]

    def _skin_chunks(self, skin: int) -> _SkinChunks:
        return self._chunks[skin]

    def _chunk_boxes(self, skin: int, sk: _SkinChunks) -> np.ndarray:
        boxes = self._tri.get(skin)
        if boxes is None:
            pts = self.vertices[sk.vertex_ids]
            boxes = self._tri[skin] = np.stack(
                [np.minimum.reduceat(pts, sk.vertex_start, axis=0), np.maximum.reduceat(pts, sk.vertex_start, axis=0)],
                axis=1,
            )
        return boxes


class _SkinChunks:
    """One skin's triangles (global vertex indices) in chunks of CHUNK consecutive triangles, with the vertices each
    chunk uses (static; its box is recomputed from them per frame)."""

    def __init__(self, faces: np.ndarray) -> None:
        self.faces = faces
        starts = np.arange(0, len(faces), CHUNK)
        ids = [np.unique(faces[a : a + CHUNK]) for a in starts]
        self.vertex_ids = np.concatenate(ids)
        self.vertex_start = np.cumsum([0] + [len(i) for i in ids[:-1]])

    def faces_of(self, chunks: np.ndarray) -> np.ndarray:
        if len(chunks) == 1:
            a = int(chunks[0]) * CHUNK
            return self.faces[a : a + CHUNK]
        return np.concatenate([self.faces[int(c) * CHUNK : (int(c) + 1) * CHUNK] for c in chunks])


class _Chunks:
    """All skins' triangles (global vertex indices) in chunks of CHUNK consecutive triangles of one skin, with the
    vertices each chunk uses (static; the chunk boxes are recomputed from them per frame)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        faces, skin, face_start, vertex_ids, vertex_start = [], [], [0], [], []
        n_faces = n_verts = 0
        for s, f in enumerate(_skin_faces(model)):
            for a in range(0, len(f), CHUNK):
                part = f[a : a + CHUNK]
                faces.append(part)
                skin.append(s)
                n_faces += len(part)
                face_start.append(n_faces)
                ids = np.unique(part)
                vertex_ids.append(ids)
                vertex_start.append(n_verts)
                n_verts += len(ids)
        self.faces = np.concatenate(faces).astype(np.int64) if faces else np.zeros((0, 3), np.int64)
        self.skin = np.asarray(skin, dtype=np.int64)
        self.face_start = np.asarray(face_start, dtype=np.int64)
        self.face_skin = np.repeat(self.skin, np.diff(self.face_start))
        self.vertex_ids = np.concatenate(vertex_ids) if vertex_ids else np.zeros(0, np.int64)
        self.vertex_start = np.asarray([*vertex_start, n_verts], dtype=np.int64)
        self.skin_chunk = np.searchsorted(self.skin, np.arange(model.nskin + 1))  # first chunk of each skin


CHUNK = 32


def _slab_many(boxes: np.ndarray, o: np.ndarray, inv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit distances (R, N) of rays o + t / inv[r] through boxes (N, 2, 3) (NaN-free where the ray is
    parallel to a face: fmax/fmin skip the 0 * inf terms)."""
    near = far = None
    with np.errstate(invalid="ignore"):
        for k in range(3):
            t0 = (boxes[None, :, 0, k] - o[k]) * inv[:, k, None]
            t1 = (boxes[None, :, 1, k] - o[k]) * inv[:, k, None]
            lo, hi = np.fmin(t0, t1), np.fmax(t0, t1)
            near = lo if near is None else np.fmax(near, lo)
            far = hi if far is None else np.fmin(far, hi)
    return near, far


def _slab(boxes: np.ndarray, o: np.ndarray, inv: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Entry and exit distances of the ray o + t / inv through axis-aligned boxes (N, 2, 3)."""
    near, far = _slab_many(boxes, o, inv[None])
    return near[0], far[0]


def _skin_faces(model: mujoco.MjModel) -> list[np.ndarray]:
    faces = np.asarray(model.skin_face).reshape(-1, 3)
    return [
        faces[int(model.skin_faceadr[s]) : int(model.skin_faceadr[s] + model.skin_facenum[s])] + model.skin_vertadr[s]
        for s in range(model.nskin)
    ]


def _hits(vertices: np.ndarray, faces: np.ndarray, o: np.ndarray, d: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Distance along each row's ray o + t d[i] at which it crosses triangle faces[i], inf where it does not
    (Moller-Trumbore, both faces)."""
    v0 = vertices[faces[:, 0]]
    e1 = vertices[faces[:, 1]] - v0
    e2 = vertices[faces[:, 2]] - v0
    p = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, p)
    s = o - v0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        u = np.einsum("ij,ij->i", s, p) * inv
        q = np.cross(s, e1)
        v = np.einsum("ij,ij->i", d, q) * inv
        t = np.einsum("ij,ij->i", e2, q) * inv
    hit = (np.abs(det) > eps) & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > 1e-9)
    return np.where(hit, t, np.inf)


def _hit(vertices: np.ndarray, faces: np.ndarray, o: np.ndarray, d: np.ndarray, eps: float = 1e-12) -> float:
    """Nearest positive distance at which the ray o + t d crosses one of the triangles, or inf (Moller-Trumbore,
    both faces)."""
    v0 = vertices[faces[:, 0]]
    e1 = vertices[faces[:, 1]] - v0
    e2 = vertices[faces[:, 2]] - v0
    px, py, pz = d[1] * e2[:, 2] - d[2] * e2[:, 1], d[2] * e2[:, 0] - d[0] * e2[:, 2], d[0] * e2[:, 1] - d[1] * e2[:, 0]
    det = e1[:, 0] * px + e1[:, 1] * py + e1[:, 2] * pz
    s = o - v0
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / det
        u = (s[:, 0] * px + s[:, 1] * py + s[:, 2] * pz) * inv
        qx = s[:, 1] * e1[:, 2] - s[:, 2] * e1[:, 1]
        qy = s[:, 2] * e1[:, 0] - s[:, 0] * e1[:, 2]
        qz = s[:, 0] * e1[:, 1] - s[:, 1] * e1[:, 0]
        v = (d[0] * qx + d[1] * qy + d[2] * qz) * inv
        t = (e2[:, 0] * qx + e2[:, 1] * qy + e2[:, 2] * qz) * inv
    hit = (np.abs(det) > eps) & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0) & (t > 1e-9)
    return float(t[hit].min()) if hit.any() else np.inf
