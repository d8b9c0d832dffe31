"""Anny's mesh on the skeleton, independent of the phenotype: which skeleton body each of Anny's bones is merged
into (``bone_body``), the merged skinning weights and the landmark vertex sets (``topology``).

Frames: Anny's own (+x = the body's left, -y = forward, +z = up) and the skeleton's (``ANNY_TO_SKELETON``).
"""

from __future__ import annotations

import numpy as np

from simgen.humanoid.bodies.anny.basis import PHENOTYPES, AnnyBasis, load_basis
from simgen.humanoid.skeleton import BODY_NAMES
from simgen.readonly import read_only_cache

#: Anny's frame -> the skeleton's: x forward = Anny's -y, y left = Anny's +x, z up.
ANNY_TO_SKELETON = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
_SIDE_SUFFIX = {".L": "left", ".R": "right"}


def bone_body(label: str) -> str:
    """The skeleton body an Anny bone is merged into (``upperarm02.L`` -> ``left_upper_arm``)."""
    base, side = label, ""
    for suffix, s in _SIDE_SUFFIX.items():
        if label.endswith(suffix):
            base, side = label[: -len(suffix)], s
    central = {
        "root": "pelvis",
        "spine05": "pelvis",
        "spine04": "lumbar",
        "spine03": "lumbar",
        "spine02": "chest",
        "spine01": "chest",
        "neck01": "neck",
        "neck02": "neck",
        "neck03": "neck",
        "head": "head",
    }
    if not side:
        if base in central:
            return central[base]
        raise ValueError(f"Anny bone {label!r} has no skeleton body")
    sided = (
        ("pelvis", "pelvis"),
        ("clavicle", "chest"),
        ("shoulder", "chest"),
        ("upperarm", "upper_arm"),
        ("lowerarm", "forearm"),
        ("wrist", "hand"),
        ("finger", "hand"),
        ("metacarpal", "hand"),
        ("upperleg", "thigh"),
        ("lowerleg", "shin"),
        ("foot", "foot"),
        ("toe", "toes"),
        ("eye", "head"),
    )
    for prefix, body in sided:
        if base.startswith(prefix):
            return body if body in ("pelvis", "chest", "head") else f"{side}_{body}"
    raise ValueError(f"Anny bone {label!r} has no skeleton body")


@read_only_cache(maxsize=1)
def topology() -> dict[str, np.ndarray]:
    """Phenotype-independent facts: bone -> body map, merged weights, landmark vertex sets."""
    basis = load_basis()
    labels = basis.bone_labels
    body_index = np.array([BODY_NAMES.index(bone_body(lab)) for lab in labels])
    nv = basis.num_vertices
    dense = np.zeros((nv, len(BODY_NAMES)))
    np.add.at(
        dense,
        (np.repeat(np.arange(nv), basis.bone_indices.shape[1]), body_index[basis.bone_indices].ravel()),
        basis.bone_weights.ravel(),
    )
    k = int((dense > 0).sum(axis=1).max())
    order = np.argsort(-dense, axis=1)[:, :k]
    w = np.take_along_axis(dense, order, axis=1)
    w /= w.sum(axis=1, keepdims=True)
    dominant = order[:, 0]
    mean_v, mean_b = to_skeleton_frame(*basis.rest_shape({p: 0.5 for p in PHENOTYPES}))
    return {
        "body_index": body_index,
        "weights": w,
        "weight_body": order,
        "dominant": dominant,
        **landmark_vertices(basis, mean_v, mean_b),
    }


def to_skeleton_frame(v: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and bone heads from Anny's frame to the skeleton's."""
    return v @ ANNY_TO_SKELETON.T, b @ ANNY_TO_SKELETON.T


def landmark_vertices(basis: AnnyBasis, v: np.ndarray, b: np.ndarray) -> dict[str, np.ndarray]:
    """Vertex index sets of the face landmarks, chosen once on the mean body (they move with every phenotype)."""
    part = basis.vertex_part
    names = basis.part_names
    labels = basis.bone_labels
    head = np.flatnonzero(part == names.index("head"))
    hv = v[head]
    eye_z = 0.5 * (b[labels.index("eye.L"), 2] + b[labels.index("eye.R"), 2])
    mid = head[np.abs(hv[:, 1]) < 0.004]
    nose = mid[np.argmax(v[mid, 0])]
    below_nose = mid[v[mid, 2] < v[nose, 2] - 0.01]
    front = below_nose[v[below_nose, 0] > v[nose, 0] - 0.08]
    chin = front[np.argmin(v[front, 2])]
    lips = front[np.abs(v[front, 2] - 0.5 * (v[nose, 2] + v[chin, 2])) < 0.012]
    mouth = lips[np.argmax(v[lips, 0])]
    top = head[np.argmax(hv[:, 2])]
    out = {"nose": np.array([nose]), "chin": np.array([chin]), "mouth": np.array([mouth]), "head_top": np.array([top])}
    # the ears: head vertices beyond the skull's half-width (measured above the ears), around eye height
    above = hv[(hv[:, 2] > eye_z + 0.02) & (hv[:, 2] < eye_z + 0.06)]
    skull = np.abs(above[:, 1]).max()
    for side, sign, eye_part in (("left", 1.0, "eye_front.L"), ("right", -1.0, "eye_front.R")):
        band = (hv[:, 2] > eye_z - 0.07) & (hv[:, 2] < eye_z + 0.015) & (sign * hv[:, 1] > skull + 0.002)
        out[f"{side}_ear"] = head[band]
        cornea = np.flatnonzero(part == names.index(eye_part))
        out[f"{side}_eye"] = cornea[np.argsort(-v[cornea, 0])[:3]]
    back = np.flatnonzero((part == names.index("body")) & (np.abs(v[:, 1]) < 0.004))
    neck_z = b[labels.index("neck01"), 2]
    near = back[np.abs(v[back, 2] - neck_z) < 0.015]
    out["spine_top"] = np.array([near[np.argmin(v[near, 0])]])
    return out

