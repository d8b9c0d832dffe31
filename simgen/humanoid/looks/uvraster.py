"""UV-space rasterisation: which triangle and barycentric weights each texel of a texture maps to.

The UV layout is shared by every body of one topology (Anny: the MakeHuman layout), so the raster is built once
per (layout, size) and cached; a body only interpolates its own vertex positions, normals and regions with it
(``TexelGeometry``). Texels no triangle covers take the colour of the nearest covered texel (``UVRaster.pad``),
so mip-mapping does not bleed background into seams.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import cv2
import numpy as np

from simgen.humanoid.looks.body_mesh import BodyMesh
from simgen.readonly import read_only_cache

_SHIFT = 4  # sub-pixel bits for cv2.fillConvexPoly


@dataclass(frozen=True, eq=False)
class UVRaster:
    """Covered texels of a size x size texture (row 0 = v = 1): flat index, triangle and barycentrics."""

    size: int
    texel: np.ndarray  # (N,) int64 flat indices (row * size + col)
    tri: np.ndarray  # (N,) int32 triangle per texel
    bary: np.ndarray  # (N, 3) float32 weights of the triangle's corners
    nearest: np.ndarray  # (size * size,) int32: index into texel of the nearest covered texel

    def pad(self, colors: np.ndarray) -> np.ndarray:
        """(N, 3) uint8 texel colours -> (size, size, 3) image with the uncovered texels padded."""
        return colors[self.nearest].reshape(self.size, self.size, colors.shape[1])


def _layout_key(uv: np.ndarray, face_uv: np.ndarray) -> str:
    h = hashlib.blake2b(digest_size=16)
    h.update(np.ascontiguousarray(uv, dtype=np.float32).tobytes())
    h.update(np.ascontiguousarray(face_uv, dtype=np.int32).tobytes())
    return h.hexdigest()


_RASTERS: dict[tuple[str, int], UVRaster] = {}


def uv_raster(uv: np.ndarray, face_uv: np.ndarray, size: int) -> UVRaster:
    """The (cached) raster of a UV layout at one texture size."""
    key = (_layout_key(uv, face_uv), int(size))
    if key not in _RASTERS:
        if len(_RASTERS) > 8:
            _RASTERS.clear()
        _RASTERS[key] = _build_raster(uv, face_uv, int(size))
    return _RASTERS[key]


def _build_raster(uv: np.ndarray, face_uv: np.ndarray, size: int) -> UVRaster:
    px = np.stack([uv[:, 0] * size, (1.0 - uv[:, 1]) * size], axis=1).astype(np.float64)  # pixel coords
    corners = px[face_uv]  # (F, 3, 2)
    ids = np.full((size, size), -1, dtype=np.int32)
    fixed = np.round((corners - 0.5) * (1 << _SHIFT)).astype(np.int32)  # texel centres at +0.5
    # Small triangles last so they are not painted over by big neighbours sharing their edge texels.
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area = np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    for f in np.argsort(-area, kind="stable"):
        cv2.fillConvexPoly(ids, fixed[f], int(f), lineType=cv2.LINE_8, shift=_SHIFT)
    flat = ids.ravel()
    texel = np.flatnonzero(flat >= 0)
    tri = flat[texel]
    rows, cols = np.divmod(texel, size)
    p = np.stack([cols + 0.5, rows + 0.5], axis=1)
    a, b, c = corners[tri, 0], corners[tri, 1], corners[tri, 2]
    v0, v1, v2 = b - a, c - a, p - a
    den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
    den = np.where(np.abs(den) < 1e-12, 1e-12, den)
    w1 = (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / den
    w2 = (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / den
    bary = np.clip(np.stack([1.0 - w1 - w2, w1, w2], axis=1), 0.0, 1.0)
    bary /= bary.sum(1, keepdims=True).clip(1e-9)
    # Nearest covered texel for every texel (covered ones map to themselves).
    empty = (ids < 0).astype(np.uint8)
    _, labels = cv2.distanceTransformWithLabels(empty, cv2.DIST_L2, 5, labelType=cv2.DIST_LABEL_PIXEL)
    # labels number the zero (covered) pixels in row-major scan order, starting at 1.
    label_of_texel = np.zeros(int(labels.max()) + 1, dtype=np.int64)
    label_of_texel[labels.ravel()[texel]] = np.arange(len(texel))
    nearest = label_of_texel[labels.ravel()].astype(np.int32)
    return UVRaster(size=size, texel=texel.astype(np.int64), tri=tri.astype(np.int32), bary=bary.astype(np.float32),
                    nearest=nearest)


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """(V, 3) unit area-weighted vertex normals."""
    v = vertices.astype(np.float64)
    fn = np.cross(v[faces[:, 1]] - v[faces[:, 0]], v[faces[:, 2]] - v[faces[:, 0]])
    idx = faces.ravel()
    n = np.stack([np.bincount(idx, weights=np.repeat(fn[:, k], 3), minlength=len(v)) for k in range(3)], 1)
    return (n / np.linalg.norm(n, axis=1, keepdims=True).clip(1e-12)).astype(np.float32)


@dataclass(frozen=True, eq=False)
class TexelGeometry:
    """What each covered texel of one body's texture shows: its rest-pose point, normal and region."""

    raster: UVRaster
    pos: np.ndarray  # (N, 3) float32
    normal: np.ndarray  # (N, 3) float32 (unit)
    region: np.ndarray  # (N,) int16
    vertex: np.ndarray  # (N,) int32 nearest triangle corner (vertex index)


def texel_geometry(mesh: BodyMesh, size: int) -> TexelGeometry:
    """Interpolate the mesh's positions and normals to every covered texel of the UV raster."""
    r = uv_raster(mesh.uv, mesh.face_uv, size)
    corners = mesh.faces[r.tri]  # (N, 3)
    w = [r.bary[:, k : k + 1] for k in range(3)]
    v = mesh.vertices
    pos = v[corners[:, 0]] * w[0] + v[corners[:, 1]] * w[1] + v[corners[:, 2]] * w[2]
    nv = mesh_normals(mesh)
    n = nv[corners[:, 0]] * w[0] + nv[corners[:, 1]] * w[1] + nv[corners[:, 2]] * w[2]
    n /= np.sqrt((n * n).sum(1, keepdims=True)).clip(1e-6)
    vert = np.take_along_axis(corners, r.bary.argmax(1)[:, None], 1)[:, 0]
    return TexelGeometry(raster=r, pos=pos.astype(np.float32), normal=n.astype(np.float32),
                         region=mesh.region[vert], vertex=vert.astype(np.int32))


@read_only_cache(maxsize=8)
def mesh_normals(mesh: BodyMesh) -> np.ndarray:  # BodyMesh hashes by identity
    return vertex_normals(mesh.vertices, mesh.faces)
