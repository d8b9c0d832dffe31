"""Anny's rest shapes from the compact basis shipped with simgen (``data/anny_basis.npz``), numpy only.

The basis (made by ``tools/make_anny_basis.py`` from the ``anny`` package; provenance in ``data/SOURCES.md``)
holds Anny's rest vertices and bone heads at the 288 nodes of its phenotype grid as a low-rank basis, plus the
topology: triangles, UVs, skinning weights over Anny's 104 bones and the UV body-part segmentation per vertex.
Anny's phenotype blend weights are products of piecewise-linear hat functions over each phenotype's anchors, so
the rest shape of any phenotype in [0, 1]^6 is the multilinear interpolation of the node shapes; that is what
``AnnyBasis.rest_shape`` evaluates, in Anny's own frame (metres, +x = the body's left, -y = forward, +z = up).
"""

from __future__ import annotations

import functools
import json
import math
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

BASIS_PATH = Path(__file__).resolve().parent / "data" / "anny_basis.npz"
PHENOTYPES: tuple[str, ...] = ("gender", "age", "muscle", "weight", "height", "proportions")


@dataclass(frozen=True)
class AnnyBasis:
    """The loaded basis: ``shape(phenotype)`` gives rest vertices and bone heads; the rest is topology."""

    meta: dict
    mean: np.ndarray  # (D,) float64 (stored as float32), D = 3 * (vertices + bones)
    coefficients: np.ndarray  # (nodes, rank) float64 (stored as float32)
    basis: np.ndarray  # (rank, D) float64 (stored quantised)
    grid: tuple[np.ndarray, ...]  # anchors per phenotype, in PHENOTYPES order
    faces: np.ndarray  # (F, 3) int32
    uv: np.ndarray  # (T, 2) float32, v up
    face_uv: np.ndarray  # (F, 3) int32
    bone_weights: np.ndarray  # (V, K) float32, rows sum to 1
    bone_indices: np.ndarray  # (V, K) int64 into bone_labels
    vertex_part: np.ndarray  # (V,) int indices into part_names (Anny's UV segmentation)

    @property
    def num_vertices(self) -> int:
        return int(self.meta["vertices"])

    @property
    def bone_labels(self) -> list[str]:
        return list(self.meta["bone_labels"])

    @property
    def bone_parents(self) -> list[int]:
        return list(self.meta["bone_parents"])

    @property
    def part_names(self) -> list[str]:
        return list(self.meta["part_names"])

    @property
    def version(self) -> str:
        """What a built body depends on: the anny version and the basis file's own identity."""
        m = self.meta
        return f"anny-{m['anny_version']}-d{m['anny_data_version']}-{m['topology']}-r{m['rank']}-{m['created']}"

    def node_weights(self, phenotype: dict[str, float]) -> np.ndarray:
        """(nodes,) multilinear interpolation weights of a phenotype over the grid nodes (product order)."""
        w = np.ones(1)
        for name, anchors in zip(PHENOTYPES, self.grid, strict=True):
            w = np.outer(w, _hat(float(phenotype[name]), anchors)).ravel()
        return w

    def vertex_heights(self, phenotype: dict[str, float]) -> np.ndarray:
        """(V,) z of the rest vertices only (a third of ``rest_shape``'s work): for heights and stature fits."""
        check_phenotype(phenotype)
        c = self.node_weights(phenotype) @ self.coefficients
        nv = self.num_vertices
        return self.mean[2 : 3 * nv : 3] + c @ self._basis_z()

    def _basis_z(self) -> np.ndarray:
        cached = getattr(self, "_z", None)
        if cached is None:
            cached = np.ascontiguousarray(self.basis[:, 2 : 3 * self.num_vertices : 3])
            object.__setattr__(self, "_z", cached)
        return cached

    def rest_shape(self, phenotype: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
        """Rest vertices (V, 3) and bone heads (B, 3), float64, Anny's frame, for phenotype values in [0, 1]."""
        check_phenotype(phenotype)
        c = self.node_weights(phenotype) @ self.coefficients
        x = self.mean + c @ self.basis
        nv = self.num_vertices
        return x[: 3 * nv].reshape(nv, 3), x[3 * nv :].reshape(-1, 3)


def check_phenotype(phenotype: dict[str, float]) -> None:
    """ValueError naming the first phenotype that is missing, not a finite number or outside [0, 1]."""
    for name in PHENOTYPES:
        if name not in phenotype:
            raise ValueError(f"Anny phenotype {name!r} is missing (need {', '.join(PHENOTYPES)})")
        value = phenotype[name]
        if not isinstance(value, (int, float)) or not math.isfinite(value) or not 0.0 <= value <= 1.0:
            raise ValueError(f"Anny phenotype {name}={value!r} is outside [0, 1]")
    unknown = sorted(set(phenotype) - set(PHENOTYPES))
    if unknown:
        raise ValueError(f"unknown Anny phenotype(s) {unknown}; known: {', '.join(PHENOTYPES)}")


def _hat(x: float, anchors: np.ndarray) -> np.ndarray:
    """Piecewise-linear interpolation weights of x over increasing anchors (clamped to their range)."""
    x = min(max(x, float(anchors[0])), float(anchors[-1]))
    i = int(np.clip(np.searchsorted(anchors, x, side="right") - 1, 0, len(anchors) - 2))
    t = (x - anchors[i]) / (anchors[i + 1] - anchors[i])
    w = np.zeros(len(anchors))
    w[i], w[i + 1] = 1.0 - t, t
    return w


@functools.lru_cache(maxsize=1)
def load_basis(path: str | None = None) -> AnnyBasis:
    """Read the basis file (once per process); ValueError naming the file if it is damaged or incomplete."""
    p = Path(path) if path else BASIS_PATH
    try:
        with np.load(p, allow_pickle=False) as z:
            a = {k: z[k] for k in z.files}
        meta = json.loads(bytes(a["meta"]).decode())
        basis = np.concatenate(
            [
                a["basis_int16"].astype(np.float32) * a["scale_int16"][:, None],
                a["basis_int8"].astype(np.float32) * a["scale_int8"][:, None],
            ]
        )
        weights = a["vertex_bone_weights"].astype(np.float32)
        weights /= weights.sum(axis=1, keepdims=True)
        out = AnnyBasis(
            meta=meta,
            mean=a["mean"].astype(np.float64),
            coefficients=a["coefficients"].astype(np.float64),
            basis=basis.astype(np.float64),
            grid=tuple(np.asarray(meta["grid"][k], dtype=np.float64) for k in PHENOTYPES),
            faces=a["faces"].astype(np.int32),
            uv=a["uv"].astype(np.float32),
            face_uv=a["face_uv"].astype(np.int32),
            bone_weights=weights,
            bone_indices=a["vertex_bone_indices"].astype(np.int64),
            vertex_part=a["vertex_part"].astype(np.int64),
        )
    except FileNotFoundError:
        raise FileNotFoundError(f"Anny basis not found: {p} (regenerate it with tools/make_anny_basis.py)") from None
    except (KeyError, ValueError, OSError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise ValueError(f"{p}: damaged Anny basis file ({exc}); regenerate it with tools/make_anny_basis.py") from None
    nodes = int(np.prod([len(g) for g in out.grid]))
    d = 3 * (out.num_vertices + len(out.bone_labels))
    if out.coefficients.shape != (nodes, out.basis.shape[0]) or out.basis.shape[1] != d or out.mean.shape != (d,):
        raise ValueError(f"{p}: inconsistent Anny basis shapes; regenerate it with tools/make_anny_basis.py")
    return out
