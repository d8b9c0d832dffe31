"""`pedrec eval`: run a predictor over a dataset, decode, score and write metrics.json, report.md, predictions.npz.

The metrics come from :func:`pedrec.eval.summary.metrics_dict`. What is scored depends on the labels:
3D MPJPE / P-MPJPE over the H36M-17 joints for H36M and over all 26 joints for PedRec sim data;
orientation on samples with the label; PCK and visibility accuracy where 2D / visibility labels exist;
COCO keypoint AP (pycocotools, GT boxes) for COCO files and for any 2D-labelled set through a COCO-style
ground truth built from the samples (area = box w x h where no segment area exists).

Orientation frame: a checkpoint trained on allocentric (ray-relative) phi, flagged by
``extra["train_config"]["orientation_frame"] == "allocentric"`` (or ``extra["orientation_frame"]``), predicts
allocentric phi; it is converted back to the camera frame before scoring, as it would be at inference time:
through the viewing ray of the *predicted* hip pixel and the image's intrinsics K (pedrec.geometry.pixel_ray).
Samples without K use the ray through the GT hip position; samples with neither keep the prediction as it is,
as the trainer (pedrec.train.data.to_frame) keeps their camera-frame labels. The allocentric scores are
reported beside.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.eval.breakdown import action_breakdown, distance_breakdown
from pedrec.eval.decode import Predictions, allocentric_to_camera, hip_rays
from pedrec.eval.inference import Predictor, predict_samples
from pedrec.eval.summary import metrics_dict, per_sample_errors
from pedrec.geometry import camera_to_allocentric_phi
from pedrec.skeleton import NUM_JOINTS, ROOT_JOINT

ORIENTATION_FRAMES: tuple[str, ...] = ("camera", "allocentric")


@dataclass
class GroundTruth:
    """Labels of the evaluated samples, stacked (N first)."""

    joints_2d: np.ndarray
    joints_2d_valid: np.ndarray
    joints_3d: np.ndarray
    joints_3d_valid: np.ndarray
    visibility: np.ndarray
    visibility_supported: np.ndarray
    body: np.ndarray
    head: np.ndarray
    has_body_theta: np.ndarray
    has_body_phi: np.ndarray
    has_head_theta: np.ndarray
    has_head_phi: np.ndarray
    position: np.ndarray  # (N, 3) GT hip position mm, camera frame (NaN where unknown)
    position_known: np.ndarray  # (N,) the GT hip position exists
    K: np.ndarray  # (N, 3, 3) image intrinsics (NaN where unknown)
    bbox: np.ndarray
    actions: np.ndarray
    keys: np.ndarray
    annotation_ids: np.ndarray  # COCO annotation id or -1
    image_names: np.ndarray


class _Collector:
    """Gathers a sample's labels while the predictor pass reads it (one pass over the dataset)."""

    def __init__(self) -> None:
        self.rows: dict[str, list] = {k: [] for k in GroundTruth.__dataclass_fields__}

    def __call__(self, s: Any) -> None:
        r = self.rows
        r["joints_2d"].append(np.asarray(s.joints_2d, np.float64)[:, :2])
        r["joints_2d_valid"].append(np.asarray(s.joints_2d_valid, bool))
        r["joints_3d"].append(np.asarray(s.joints_3d, np.float64))
        r["joints_3d_valid"].append(np.asarray(s.joints_3d_valid, bool))
        r["visibility"].append(np.asarray(s.visibility, bool))
        r["visibility_supported"].append(np.asarray(s.visibility_supported, bool))
        r["body"].append(np.asarray(s.body_orientation, np.float64))
        r["head"].append(np.asarray(s.head_orientation, np.float64))
        for k in ("has_body_theta", "has_body_phi", "has_head_theta", "has_head_phi"):
            r[k].append(bool(getattr(s, k)))
        known = s.env_position is not None
        r["position"].append(np.asarray(s.env_position, np.float64) if known else np.full(3, np.nan))
        r["position_known"].append(known)
        r["K"].append(np.asarray(s.K, np.float64) if getattr(s, "K", None) is not None else np.full((3, 3), np.nan))
        r["bbox"].append(np.asarray(s.bbox, np.float64))
        r["actions"].append(str(s.action))
        r["keys"].append(str(s.key))
        r["annotation_ids"].append(int(s.meta.get("annotation_id", -1)))
        r["image_names"].append(str(s.meta.get("file_name", s.meta.get("image", ""))))

    def result(self) -> GroundTruth:
        out = {}
        for k, v in self.rows.items():
            if k in ("actions", "keys", "image_names"):
                out[k] = np.asarray(v, dtype=str)
            elif not v:
                shapes = {"joints_2d": (0, NUM_JOINTS, 2), "joints_3d": (0, NUM_JOINTS, 3), "body": (0, 2),
                          "head": (0, 2), "position": (0, 3), "bbox": (0, 4), "K": (0, 3, 3)}
                out[k] = np.zeros(shapes.get(k, (0, NUM_JOINTS) if "valid" in k or "visib" in k else (0,)))
            else:
                out[k] = np.stack(v) if isinstance(v[0], np.ndarray) else np.asarray(v)
        return GroundTruth(**out)


@dataclass
class EvalResult:
    """Everything one evaluation produced."""

    metrics: dict[str, Any]
    predictions: Predictions
    gt: GroundTruth
    tables: dict[str, list[dict]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    #: an allocentric model's raw (allocentric) body and head phi before conversion, else None
    allocentric: tuple[np.ndarray, np.ndarray] | None = None


def orientation_frame_of(extra: dict[str, Any] | None) -> str:
    """The orientation frame a checkpoint was trained on ('camera' unless its extra says 'allocentric').

    Looked up in extra["config"] (pedrec.train's TrainConfig dict), extra["train_config"], then extra itself.
    """
    extra = extra or {}
    frame = None
    for key in ("config", "train_config"):
        cfg = extra.get(key)
        if frame is None and isinstance(cfg, dict):
            frame = cfg.get("orientation_frame")
    frame = frame or extra.get("orientation_frame") or "camera"
    if frame not in ORIENTATION_FRAMES:
        raise ValueError(f"checkpoint orientation_frame {frame!r} is not one of {ORIENTATION_FRAMES}")
    return str(frame)


def joint_set_for(kind: str) -> str:
    """H36M-17 joints for H36M, all 26 joints otherwise (sim data)."""
    return "h36m17" if kind == "h36m" else "all"


def coco_gt_from_samples(gt: GroundTruth, image_ids: np.ndarray | None = None) -> tuple[dict, list[int]]:
    """A COCO keypoints ground truth of the samples with 2D COCO-17 labels -> (gt dict, their sample indices).

    Image ids group samples by image name (or use `image_ids`); annotation ids are sample index + 1.
    Area is the box area (these sets carry no segment area), which makes OKS slightly more lenient than COCO's.
    """
    names = gt.image_names if image_ids is None else np.asarray(image_ids).astype(str)
    ids: dict[str, int] = {}
    images, annotations, rows = [], [], []
    for i in range(len(gt.keys)):
        valid = gt.joints_2d_valid[i, :17]
        if not valid.any():
            continue
        name = names[i] or gt.keys[i]
        if name not in ids:
            ids[name] = len(ids) + 1
            images.append({"id": ids[name], "file_name": name})
        kp = np.zeros((17, 3))
        kp[:, :2] = np.where(valid[:, None], gt.joints_2d[i, :17], 0.0)
        kp[:, 2] = np.where(valid, 2, 0)
        x, y, w, h = (float(v) for v in gt.bbox[i])
        annotations.append({
            "id": i + 1, "image_id": ids[name], "category_id": 1, "iscrowd": 0, "bbox": [x, y, w, h],
            "area": w * h, "keypoints": [float(v) for v in kp.reshape(-1)], "num_keypoints": int(valid.sum()),
        })
        rows.append(i)
    return {"images": images, "annotations": annotations, "categories": [{"id": 1, "name": "person"}]}, rows


def restrict_coco_gt(annotation_file: str | Path, ann_ids: Sequence[int]) -> dict:
    """The COCO ground truth limited to the predicted annotations (plus crowd regions) on their images.

    Without this, a subset evaluation (``--limit``, MEBOW-labelled persons only) would count every
    unpredicted person of the file as a miss.
    """
    from pedrec.eval.coco_eval import load_coco_gt

    data = load_coco_gt(annotation_file)
    keep = {int(i) for i in ann_ids}
    anns = [a for a in data["annotations"] if int(a["id"]) in keep]
    image_ids = {a["image_id"] for a in anns}
    anns += [a for a in data["annotations"] if a.get("iscrowd", 0) and a["image_id"] in image_ids]
    data["annotations"] = anns
    data["images"] = [im for im in data["images"] if im["id"] in image_ids]
    return data


def coco_keypoints(pred: Predictions, rows: Sequence[int]) -> np.ndarray:
    """(M, 17, 3) COCO result keypoints (x, y, predicted visibility as confidence) of the given samples."""
    idx = np.asarray(rows, dtype=int)
    return np.concatenate([pred.joints_2d[idx, :17], pred.visibility[idx, :17, None]], axis=-1)


def conversion_rays(pred: Predictions, gt: GroundTruth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Viewing rays for allocentric -> camera phi: (N, 3) rays, has_K (N,), has_ray (N,).

    Where K is known the ray goes through the predicted hip pixel (what inference has), else through the GT
    hip position; rows with neither are NaN.
    """
    has_k = np.all(np.isfinite(gt.K.reshape(len(gt.K), -1)), axis=1) & np.all(
        np.isfinite(pred.joints_2d[:, ROOT_JOINT]), axis=1)
    rays = np.where(np.all(np.isfinite(gt.position), axis=1)[:, None], gt.position, np.nan)
    if has_k.any():
        rays[has_k] = hip_rays(pred.take(has_k), gt.K[has_k])
    return rays, has_k, np.all(np.isfinite(rays), axis=1)


def _to_camera(pred: Predictions, gt: GroundTruth) -> tuple[Predictions, tuple[np.ndarray, np.ndarray], int]:
    """Allocentric phi predictions -> camera frame (see :func:`conversion_rays`); also how many used K."""
    rays, has_k, known = conversion_rays(pred, gt)
    out = allocentric_to_camera(pred, rays, known)
    return out, (pred.body[:, 1].copy(), pred.head[:, 1].copy()), int(has_k.sum())


def score(
    pred: Predictions,
    gt: GroundTruth,
    kind: str,
    coco_annotation_file: str | Path | None = None,
    allocentric: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[dict[str, Any], dict[str, list[dict]]]:
    """metrics.json contents and the breakdown tables of camera-frame predictions against the labels."""
    joint_set = joint_set_for(kind)
    actions = gt.actions if np.any(gt.actions != "") else None
    common = dict(
        joints_3d_pred=pred.joints_3d, joints_3d_gt=gt.joints_3d, joints_3d_valid=gt.joints_3d_valid,
        joint_set=joint_set,
        body_pred=pred.body, body_gt=gt.body, body_theta_valid=gt.has_body_theta, body_phi_valid=gt.has_body_phi,
        head_pred=pred.head, head_gt=gt.head, head_theta_valid=gt.has_head_theta, head_phi_valid=gt.has_head_phi,
        joints_2d_pred=pred.joints_2d, joints_2d_gt=gt.joints_2d, joints_2d_valid=gt.joints_2d_valid,
    )
    coco_gt, coco_kp, coco_ids = None, None, None
    if kind in ("coco", "mebow") and coco_annotation_file is not None:
        rows = [i for i in range(len(pred)) if gt.annotation_ids[i] >= 0 and gt.joints_2d_valid[i, :17].any()]
        coco_ids = [int(gt.annotation_ids[i]) for i in rows]
        coco_gt = restrict_coco_gt(coco_annotation_file, coco_ids)
        coco_kp = coco_keypoints(pred, rows)
    elif gt.joints_2d_valid[:, :17].any():
        coco_gt, rows = coco_gt_from_samples(gt)
        coco_ids, coco_kp = [i + 1 for i in rows], coco_keypoints(pred, rows)
    if coco_kp is not None and len(coco_kp) == 0:
        coco_gt = coco_kp = coco_ids = None
    metrics = metrics_dict(
        **common, actions=actions,
        visibility_pred=pred.visibility, visibility_gt=gt.visibility, visibility_supported=gt.visibility_supported,
        coco_gt=coco_gt, coco_keypoints=coco_kp, coco_ann_ids=coco_ids,
    )
    metrics["joint_set"] = joint_set
    metrics["n"] = len(pred)
    if allocentric is not None:
        known = np.all(np.isfinite(gt.position), axis=1)
        body_gt, head_gt = gt.body.copy(), gt.head.copy()
        body_gt[known, 1] = camera_to_allocentric_phi(body_gt[known, 1], gt.position[known])
        head_gt[known, 1] = camera_to_allocentric_phi(head_gt[known, 1], gt.position[known])
        body_p = np.stack([pred.body[:, 0], allocentric[0]], axis=-1)
        head_p = np.stack([pred.head[:, 0], allocentric[1]], axis=-1)
        allo = metrics_dict(
            body_pred=body_p, body_gt=body_gt, body_phi_valid=gt.has_body_phi & known,
            body_theta_valid=np.zeros(len(pred), bool),
            head_pred=head_p, head_gt=head_gt, head_phi_valid=gt.has_head_phi & known,
            head_theta_valid=np.zeros(len(pred), bool),
        )
        for part in ("body", "head"):
            for key, value in allo.items():
                if key.startswith(f"{part}_phi_"):
                    metrics[f"allocentric_{key}"] = value
    tables: dict[str, list[dict]] = {}
    per = per_sample_errors(n=len(pred), **common)
    if actions is not None:
        tables["action"] = action_breakdown(per, gt.actions)
    if len(pred) and gt.position_known.all():
        tables["distance"] = distance_breakdown(per, gt.position)
    return metrics, tables


def evaluate_samples(
    predictor: Predictor,
    samples: Sequence[Any],
    kind: str,
    *,
    flip_test: bool = False,
    batch_size: int = 32,
    orientation_frame: str = "camera",
    coco_annotation_file: str | Path | None = None,
    limit: int | None = None,
    progress: bool = True,
    workers: int = 0,
) -> EvalResult:
    """Predict and score a sequence of Samples of dataset `kind` (see :mod:`pedrec.dataset.spec`)."""
    if orientation_frame not in ORIENTATION_FRAMES:
        raise ValueError(f"orientation_frame must be one of {ORIENTATION_FRAMES}, got {orientation_frame!r}")
    n = len(samples) if limit is None else min(len(samples), int(limit))
    collector = _Collector()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, desc="eval", unit="person", leave=False)
    t0 = time.perf_counter()
    try:
        pred, predict_seconds = predict_samples(
            predictor, (samples[i] for i in range(n)), flip_test=flip_test, batch_size=batch_size,
            on_sample=collector, progress=bar, workers=workers,
        )
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    gt = collector.result()
    allocentric, rays_from_pixels = None, 0
    if orientation_frame == "allocentric":
        pred, allocentric, rays_from_pixels = _to_camera(pred, gt)
    metrics, tables = score(pred, gt, kind, coco_annotation_file, allocentric)
    metrics["orientation_frame"] = orientation_frame
    if allocentric is not None:
        metrics["allocentric_rays_from_predicted_hip"] = rays_from_pixels
    metrics["flip_test"] = bool(flip_test)
    info = {"kind": kind, "n": n, "wall_seconds": wall, "predict_seconds": predict_seconds,
            "persons_per_second": n / wall if wall > 0 else None}
    return EvalResult(metrics=metrics, predictions=pred, gt=gt, tables=tables, info=info, allocentric=allocentric)


def evaluate(
    checkpoint: str | os.PathLike,
    data: str,
    out_dir: str | os.PathLike,
    *,
    flip_test: bool = False,
    batch_size: int = 32,
    bf16: bool = False,
    device: str = "cpu",
    limit: int | None = None,
    progress: bool = True,
    workers: int = 0,
) -> EvalResult:
    """Evaluate a checkpoint on a dataset spec and write metrics.json, report.md and predictions.npz to out_dir."""
    from pedrec.dataset.spec import open_samples
    from pedrec.eval.inference import load_predictor
    from pedrec.eval.report import write_outputs

    samples, spec = open_samples(data)
    if len(samples) == 0:
        raise ValueError(f"dataset {data!r} has no samples")
    predictor, extra = load_predictor(str(checkpoint), device=device, bf16=bf16)
    frame = orientation_frame_of(extra)
    coco_file = spec.path if spec.kind == "coco" else (spec.options.get("coco") if spec.kind == "mebow" else None)
    result = evaluate_samples(
        predictor, samples, spec.kind, flip_test=flip_test, batch_size=batch_size, orientation_frame=frame,
        coco_annotation_file=coco_file, limit=limit, progress=progress, workers=workers,
    )
    result.info.update(checkpoint=str(checkpoint), data=data, device=device, bf16=bool(bf16),
                       batch_size=int(batch_size), workers=int(workers))
    write_outputs(out_dir, result)
    return result
