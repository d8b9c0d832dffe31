"""Derive simgen's compact Anny body basis (simgen/humanoid/bodies/anny/data/anny_basis.npz) from the `anny` package.

Why: building ``anny.Anny()`` the first time parses ~1,100 MakeHuman shape targets and takes 2-4 minutes on two
cores (then ~800 MB in ~/.cache/anny). simgen only needs the rest shape of a body for a phenotype, and that is a
multilinear function of the six default phenotypes (gender, age, muscle, weight, height, proportions): Anny's
phenotype blend weights are products of piecewise-linear hat functions, so a rest shape is the multilinear
interpolation of the rest shapes at the 2 x 4 x 3 x 3 x 2 x 2 = 288 grid nodes of the phenotype anchors (age from
the "baby" anchor 0 up; the "newborn" anchor -1/3 lies outside [0, 1]). This script evaluates Anny at those nodes,
stores them as a low-rank basis (the node shapes span rank 128; int16 for the 16 leading components, int8 with
per-component scales for the rest), and adds the topology (triangles, UVs, skinning weights, bones) and the UV body
part segmentation per vertex. The result is ~4 MB and reproduces Anny's rest vertices to a fraction of a millimetre
(the errors are measured here and written into the file's metadata).

Data licence: Anny's MakeHuman-derived data is CC0 (https://github.com/naver/anny, data/mpfb2/LICENSE.md); the
derived basis is CC0 as well. Provenance and licence: simgen/humanoid/bodies/anny/data/SOURCES.md.

Usage (needs the `anny` package; slow the first time, while anny builds its own cache):
    python tools/make_anny_basis.py [--out simgen/humanoid/bodies/anny/data/anny_basis.npz]
Also writes tests/simgen/humanoid/data/anny_reference.npz: Anny's own rest vertices (a fixed vertex subset) and
bone heads at random phenotypes, which the tests compare the basis against.
"""

from __future__ import annotations

import argparse
import datetime
import io
import itertools
import json
import os
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "simgen" / "humanoid" / "bodies" / "anny" / "data" / "anny_basis.npz"
REFERENCE = ROOT / "tests" / "simgen" / "humanoid" / "data" / "anny_reference.npz"
LABELS = ("gender", "age", "muscle", "weight", "height", "proportions")
INT16_COMPONENTS = 16
REFERENCE_PHENOTYPES = 6
REFERENCE_VERTICES = 1500


def _quantize(basis: np.ndarray, n16: int) -> dict[str, np.ndarray]:
    amax = np.maximum(np.abs(basis).max(axis=1), 1e-30)
    s16, s8 = amax[:n16] / 32767.0, amax[n16:] / 127.0
    return {
        "basis_int16": np.round(basis[:n16] / s16[:, None]).astype(np.int16),
        "scale_int16": s16.astype(np.float64),
        "basis_int8": np.round(basis[n16:] / s8[:, None]).astype(np.int8),
        "scale_int8": s8.astype(np.float64),
    }


def _dequantize(q: dict[str, np.ndarray]) -> np.ndarray:
    return np.concatenate(
        [q["basis_int16"] * q["scale_int16"][:, None], q["basis_int8"] * q["scale_int8"][:, None]], axis=0
    )


def _segmentation(uv: np.ndarray, face_uv: np.ndarray, faces: np.ndarray, nverts: int) -> tuple[np.ndarray, list]:
    """Anny's UV body-part segmentation per vertex (majority over the corners that use each vertex)."""
    import cv2
    import yaml
    from anny.paths import get_anny_root_dir

    seg_dir = Path(get_anny_root_dir()) / "data" / "segmentation"
    image = cv2.imread(str(seg_dir / "body_parts_segmentation.png"), cv2.IMREAD_COLOR)[:, :, ::-1]
    colours = yaml.safe_load((seg_dir / "body_parts_segmentation.yaml").read_text())["colors"]
    names = list(colours)
    table = np.array([colours[n] for n in names], dtype=np.int64)
    h, w = image.shape[:2]
    rows = np.clip(((1.0 - uv[:, 1]) * h).astype(np.int64), 0, h - 1)  # v up, image row 0 at the top
    cols = np.clip((uv[:, 0] * w).astype(np.int64), 0, w - 1)
    pixel = image[rows, cols].astype(np.int64)
    uv_label = np.argmin(((pixel[:, None, :] - table[None]) ** 2).sum(-1), axis=1)
    votes = np.zeros((nverts, len(names)), np.int64)
    np.add.at(votes, (faces.ravel(), uv_label[face_uv.ravel()]), 1)
    return votes.argmax(axis=1).astype(np.uint8), names


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--reference", type=Path, default=REFERENCE)
    args = ap.parse_args(argv)

    import anny
    import torch
    from anny.models.model_data import CURRENT_DATA_VERSION

    torch.set_grad_enabled(False)
    model = anny.Anny(rig="anny", topology="anny")
    labels = list(model.phenotype_labels)
    if tuple(labels) != LABELS:
        raise SystemExit(f"unexpected Anny phenotype labels {labels}; expected {LABELS}")
    anchors = {k: model.anchors[k].cpu().numpy().astype(np.float64) for k in labels}
    grid = {k: (a[a >= 0.0] if k == "age" else a) for k, a in anchors.items()}  # [0, 1] needs no newborn node
    nodes = np.array(list(itertools.product(*[grid[k] for k in labels])), dtype=np.float64)

    def rest(phenotypes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = torch.as_tensor(phenotypes, dtype=model.dtype)
        none = torch.zeros(len(p), 0, dtype=model.dtype)
        coeffs = model._get_phenotype_blendshape_coefficients(p, none, none)
        out = model.get_rest_model(coeffs)
        return out["rest_vertices"].numpy(), out["rest_bone_heads"].numpy()

    node_v, node_b = rest(nodes)
    n, nv, nb = len(nodes), node_v.shape[1], node_b.shape[1]
    X = np.concatenate([node_v.reshape(n, -1), node_b.reshape(n, -1)], axis=1)
    mean = X.mean(axis=0)
    U, S, Wt = np.linalg.svd(X - mean, full_matrices=False)
    rank = int(np.sum(S > S[0] * 1e-9))
    coeffs = U[:, :rank] * S[:rank]
    q = _quantize(Wt[:rank], INT16_COMPONENTS)
    recon = mean.astype(np.float32).astype(np.float64) + coeffs.astype(np.float32).astype(np.float64) @ _dequantize(q)
    node_err = np.linalg.norm((recon - X).reshape(n, -1, 3), axis=-1) * 1000.0

    # Anny at random phenotypes (not nodes): what the tests compare the basis's interpolation against
    rng = np.random.default_rng(20260101)
    ref_p = rng.random((REFERENCE_PHENOTYPES, len(labels)))
    ref_v, ref_b = rest(ref_p)
    ref_idx = np.sort(rng.choice(nv, REFERENCE_VERTICES, replace=False))

    faces = model.faces.cpu().numpy().astype(np.int32)
    if faces.shape[1] != 3:
        raise SystemExit("expected a triangulated Anny topology")
    uv = model.texture_coordinates.cpu().numpy().astype(np.float32)
    face_uv = model.face_texture_coordinate_indices.cpu().numpy().astype(np.int32)
    part, part_names = _segmentation(uv, face_uv, faces, nv)
    meta = {
        "what": "low-rank basis of Anny rest shapes over the six default phenotypes (multilinear node grid)",
        "anny_version": anny.__version__,
        "anny_data_version": int(CURRENT_DATA_VERSION),
        "rig": "anny",
        "topology": "anny",
        "frame": "Anny's: metres, +x = the body's left, -y = forward, +z = up",
        "phenotype_labels": labels,
        "grid": {k: grid[k].tolist() for k in labels},
        "node_order": "itertools.product over phenotype_labels in order, last label fastest",
        "rank": rank,
        "int16_components": INT16_COMPONENTS,
        "vertices": int(nv),
        "bones": int(nb),
        "node_error_mm": {"max": float(node_err.max()), "mean": float(node_err.mean())},
        "bone_labels": list(model.bone_labels),
        "bone_parents": [int(p) for p in model.bone_parents],
        "part_names": part_names,
        "licence": "CC0-1.0 (derived from Anny's MakeHuman-derived data, CC0); generator code MIT",
        "generator": "python tools/make_anny_basis.py",
        "created": datetime.date.today().isoformat(),
    }
    arrays = {
        "mean": mean.astype(np.float32),
        "coefficients": coeffs.astype(np.float32),
        **{k: (v.astype(np.float32) if v.dtype == np.float64 else v) for k, v in q.items()},
        "faces": faces,
        "uv": uv,
        "face_uv": face_uv,
        "vertex_bone_weights": model.vertex_bone_weights.cpu().numpy().astype(np.float32),
        "vertex_bone_indices": model.vertex_bone_indices.cpu().numpy().astype(np.uint8),
        "vertex_part": part,
        "meta": np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
    }
    _save(args.out, arrays)
    _save(
        args.reference,
        {
            "phenotypes": ref_p,
            "vertex_index": ref_idx.astype(np.int32),
            "vertices": ref_v[:, ref_idx].astype(np.float32),
            "bone_heads": ref_b.astype(np.float32),
            "meta": np.frombuffer(json.dumps({"anny_version": anny.__version__, "labels": labels}).encode(), np.uint8),
        },
    )
    print(
        json.dumps(
            {
                "out": str(args.out),
                "bytes": args.out.stat().st_size,
                "rank": rank,
                "node_error_mm": meta["node_error_mm"],
            }
        )
    )
    return 0


def _save(path: Path, arrays: dict[str, np.ndarray]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_bytes(buf.getvalue())
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main())
