"""Development stand-in: an Anny body as a looks ``BodyMesh`` (rest pose), for looks' tests, dev script and sheet.

NOT the production converter: the bodies side (simgen/humanoid, Anny provider) writes that, with skinning to the
MuJoCo skeleton. This one only rotates Anny's rest pose into the BodyMesh frame (facing +x, left +y, soles at
z = 0), assigns REGIONS from Anny's UV body-part segmentation and its bone weights, and reads landmarks from the
rest bone heads and the mesh. Needs torch + anny (dev/test only).
"""

from __future__ import annotations

import functools
from pathlib import Path

import cv2
import numpy as np
import yaml

from simgen.humanoid.looks.mesh import REGION_INDEX, BodyMesh, split_face, split_torso

#: Anny age parameter anchors (newborn, baby, child, young, old) and MakeHuman's ages in years at them.
_AGE_ANCHORS = ((-1 / 3, 0.1), (0.0, 1.0), (1 / 3, 11.0), (2 / 3, 25.0), (1.0, 90.0))


def anny_age_years(age: float) -> float:
    """Anny's age phenotype (0 = baby, 1/3 child, 2/3 young adult, 1 old) in years (piecewise linear)."""
    xs, ys = zip(*_AGE_ANCHORS, strict=True)
    return float(np.interp(age, xs, ys))


@functools.lru_cache(maxsize=1)
def _model():
    import anny  # noqa: PLC0415 (torch-heavy, dev only)

    return anny.Anny()


def _bone_group(label: str) -> str:
    side = "left_" if label.endswith(".L") else "right_" if label.endswith(".R") else ""
    base = label.split(".")[0]
    if base.startswith(("upperleg",)):
        return side + "thigh"
    if base.startswith("lowerleg"):
        return side + "shin"
    if base.startswith(("foot", "toe")):
        return side + "foot"
    if base.startswith(("upperarm",)):
        return side + "upper_arm"
    if base.startswith("lowerarm"):
        return side + "forearm"
    if base.startswith(("wrist", "finger", "metacarpal")):
        return side + "hand"
    if base.startswith(("root", "pelvis")):
        return "pelvis"
    if base.startswith("neck"):
        return "neck"
    if base.startswith(("head", "eye")):
        return "head"
    return "torso"  # spine, clavicle, shoulder01


def _face_parts(model) -> np.ndarray:
    """(F,) part name per triangle from Anny's UV segmentation image (as anny.face_segmentation reads it)."""
    root = Path(__import__("anny").__file__).parent / "data/segmentation"
    img = cv2.cvtColor(cv2.imread(str(root / "body_parts_segmentation.png"), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
    colors = yaml.safe_load((root / "body_parts_segmentation.yaml").read_text())["colors"]
    uv = model.texture_coordinates.numpy()[model.face_texture_coordinate_indices.numpy()].mean(1)
    h, w = img.shape[:2]
    px = img[np.clip(np.round((1 - uv[:, 1]) * h).astype(int), 0, h - 1), np.clip(np.round(uv[:, 0] * w).astype(int),
                                                                                  0, w - 1)]
    names = np.full(len(uv), "body", dtype=object)
    for name, c in colors.items():
        names[np.all(px == np.asarray(c), axis=1)] = name
    return names


def anny_body_mesh(gender: float = 0.5, age: float = 0.667, muscle: float = 0.5, weight: float = 0.5,
                   height: float = 0.5, proportions: float = 0.5) -> BodyMesh:
    """An Anny body in its rest pose as a BodyMesh (dev stand-in, see module docstring)."""
    import torch  # noqa: PLC0415

    model = _model()
    with torch.no_grad():
        out = model(phenotype_kwargs=dict(gender=gender, age=age, muscle=muscle, weight=weight, height=height,
                                          proportions=proportions))
    rot = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # Anny faces -y, left +x
    v = out["rest_vertices"][0].numpy() @ rot.T
    heads = out["rest_bone_heads"][0].numpy() @ rot.T
    z0 = v[:, 2].min()
    v[:, 2] -= z0
    heads[:, 2] -= z0
    faces = model.faces.numpy().astype(np.int32)
    face_uv = model.face_texture_coordinate_indices.numpy().astype(np.int32)
    uv = model.texture_coordinates.numpy().astype(np.float32)

    # Regions: segmentation part per vertex (first triangle wins), then bone groups for the body part.
    parts = _face_parts(model)
    vpart = np.full(len(v), "body", dtype=object)
    vpart[faces.ravel()] = np.repeat(parts, 3)
    labels = list(model.bone_labels)
    groups = sorted({_bone_group(b) for b in labels})
    w = np.zeros((len(v), len(groups)))
    bi, bw = model.vertex_bone_indices.numpy(), model.vertex_bone_weights.numpy()
    gidx = np.array([groups.index(_bone_group(b)) for b in labels])
    np.add.at(w, (np.repeat(np.arange(len(v)), bi.shape[1]), gidx[bi.ravel()]), bw.ravel())
    group = np.array(groups, dtype=object)[w.argmax(1)]

    def head(name: str) -> np.ndarray:
        return heads[labels.index(name)].astype(np.float64)

    def vmax(mask: np.ndarray, axis: int, sign: float = 1.0) -> np.ndarray:
        idx = np.flatnonzero(mask)
        return v[idx[np.argmax(sign * v[idx, axis])]].astype(np.float64)

    is_head = vpart == "head"
    eye_l = np.isin(vpart, ["eye_front.L", "eye_back.L"])
    eye_r = np.isin(vpart, ["eye_front.R", "eye_back.R"])
    mouth = vpart == "mouth_cavity"
    lm: dict[str, np.ndarray] = {
        "head_top": vmax(is_head, 2),
        "nose": vmax(is_head & (np.abs(v[:, 1]) < 0.01), 0),
        "left_eye": vmax(eye_l, 0),
        "right_eye": vmax(eye_r, 0),
        "left_ear": vmax(is_head, 1),
        "right_ear": vmax(is_head, 1, -1.0),
        "mouth": vmax(mouth | (vpart == "tongue"), 0),
        "neck": head("neck01"),
        "spine_top": head("neck01"),
        "pelvis": head("root"),
    }
    chin_band = is_head & (np.abs(v[:, 1]) < 0.01) & (v[:, 2] < lm["mouth"][2]) & (v[:, 0] > lm["mouth"][0] - 0.03)
    lm["chin"] = vmax(chin_band, 2, -1.0)
    for side, s in (("left", "L"), ("right", "R")):
        lm[f"{side}_shoulder"] = head(f"upperarm01.{s}")
        lm[f"{side}_elbow"] = head(f"lowerarm01.{s}")
        lm[f"{side}_wrist"] = head(f"wrist.{s}")
        lm[f"{side}_hip"] = head(f"upperleg01.{s}")
        lm[f"{side}_knee"] = head(f"lowerleg01.{s}")
        lm[f"{side}_ankle"] = head(f"foot.{s}")
        foot = np.isin(vpart, [f"foot.{s}"])
        lm[f"{side}_toe"] = vmax(foot, 0)

    region = np.zeros(len(v), dtype=np.int16)
    seg_map = {"eye_front.L": "eyes", "eye_back.L": "eyes", "eye_front.R": "eyes", "eye_back.R": "eyes",
               "eye_cavity.L": "eye_sockets", "eye_cavity.R": "eye_sockets", "mouth_cavity": "mouth_inside",
               "tongue": "mouth_inside", "hand.L": "left_hand", "hand.R": "right_hand", "foot.L": "left_foot",
               "foot.R": "right_foot"}
    for i in range(len(v)):
        p, g = vpart[i], group[i]
        if p in seg_map:
            name = seg_map[p]
        elif p == "head":
            name = "head"
        elif g == "head":
            name = "neck"  # body-part vertices bound to the head bone: the upper neck
        elif g.endswith("hand"):
            name = g.replace("hand", "forearm")  # the wrist ring outside the segmented hand
        elif g.endswith("foot"):
            name = g.replace("foot", "shin")
        else:
            name = g
        region[i] = REGION_INDEX.get(name, -1)
    torso = np.flatnonzero(group == "torso")
    torso = torso[~np.isin(vpart[torso], list(seg_map) + ["head"])]
    region[torso] = split_torso(v[torso], lm)
    face = np.flatnonzero(is_head)
    region[face[split_face(v[face], lm)]] = REGION_INDEX["face"]
    assert (region >= 0).all()
    return BodyMesh(vertices=v.astype(np.float32), faces=faces, uv=uv, face_uv=face_uv, region=region,
                    landmarks={k: np.asarray(p, dtype=np.float64) for k, p in lm.items()},
                    height=float(v[:, 2].max()))
