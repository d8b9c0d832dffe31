"""The rest-pose surface of an Anny body that its looks paint: a looks ``BodyMesh`` with a region per vertex and the
landmarks the looks interface lists."""

from __future__ import annotations

import numpy as np

from simgen.humanoid.bodies.anny.basis import AnnyBasis
from simgen.humanoid.joints import SIDES
from simgen.humanoid.looks.body_mesh import REGION_INDEX, BodyMesh, split_face, split_torso
from simgen.humanoid.skeleton import BODY_NAMES, Skeleton


def body_surface(
    basis: AnnyBasis, topo: dict[str, np.ndarray], rest_v: np.ndarray, skeleton: Skeleton, height: float
) -> BodyMesh:
    """The looks BodyMesh of the rest pose: regions per vertex and the landmarks the interface lists."""
    rest = skeleton.rest_positions()
    world = {j: np.asarray(rest[b]) + np.asarray(p) for j, (b, p) in skeleton.sites.items()}  # frames aligned
    lm = {
        "nose": rest_v[topo["nose"][0]],
        "chin": rest_v[topo["chin"][0]],
        "mouth": rest_v[topo["mouth"][0]],
        "head_top": rest_v[topo["head_top"][0]],
        "spine_top": rest_v[topo["spine_top"][0]],
        "neck": world["neck"],
        "pelvis": world["hip_center"],
    }
    for side in SIDES:
        lm[f"{side}_eye"] = rest_v[topo[f"{side}_eye"]].mean(axis=0)
        lm[f"{side}_ear"] = rest_v[topo[f"{side}_ear"]].mean(axis=0)
        for j in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle"):
            lm[f"{side}_{j}"] = world[f"{side}_{j}"]
        lm[f"{side}_toe"] = world[f"{side}_foot_end"]
    landmarks = {k: np.asarray(p, dtype=np.float32) for k, p in lm.items()}
    region = _regions(basis, topo, rest_v, landmarks)
    return BodyMesh(
        vertices=rest_v.astype(np.float32),
        faces=basis.faces,
        uv=basis.uv,
        face_uv=basis.face_uv,
        region=region,
        landmarks=landmarks,
        height=float(height),
    )


def _regions(basis: AnnyBasis, topo: dict[str, np.ndarray], v: np.ndarray, landmarks: dict) -> np.ndarray:
    names = basis.part_names
    part = np.array(names)[basis.vertex_part]
    dominant = np.array(BODY_NAMES)[topo["dominant"]]
    ri = REGION_INDEX
    out = np.full(len(v), ri["chest"], dtype=np.int16)
    by_body = {
        "pelvis": "pelvis",
        "neck": "neck",
        "head": "neck",  # body-part vertices the head bone dominates: the top of the neck
        **{f"{s}_{b}": f"{s}_{b}" for s in SIDES for b in ("upper_arm", "forearm", "hand", "thigh", "shin")},
        **{f"{s}_{b}": f"{s}_foot" for s in SIDES for b in ("foot", "toes")},
    }
    for b, r in by_body.items():
        out[(part == "body") & (dominant == b)] = ri[r]
    trunk = (part == "body") & np.isin(dominant, ["lumbar", "chest"])
    out[trunk] = split_torso(v[trunk], landmarks)
    head = part == "head"
    out[head] = np.where(split_face(v[head], landmarks), ri["face"], ri["head"])
    for p, r in (
        ("hand.L", "left_hand"),
        ("hand.R", "right_hand"),
        ("foot.L", "left_foot"),
        ("foot.R", "right_foot"),
        ("mouth_cavity", "mouth_inside"),
        ("tongue", "mouth_inside"),
    ):
        out[part == p] = ri[r]
    out[np.char.startswith(part, "eye_front") | np.char.startswith(part, "eye_back")] = ri["eyes"]
    out[np.char.startswith(part, "eye_cavity")] = ri["eye_sockets"]
    return out

