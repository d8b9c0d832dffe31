"""`pedrec eval`: run a predictor over a dataset, decode, score and write metrics.json, report.md, predictions.npz.

The metrics come from :func:`pedrec.eval.summary.metrics_dict`. What is scored depends on the labels:
3D MPJPE / P-MPJPE over the H36M-17 joints for H36M and over all 26 joints for PedRec sim data;
orientation on samples with the label; PCK and visibility accuracy where 2D / visibility labels exist;
COCO keypoint AP (pycocotools, GT boxes) for COCO files and for any 2D-labelled set through a COCO-style
ground truth built from the samples (area = box w x h where no segment area exists).

Orientation frame: the predictor returns camera-frame phi whatever frame its model learnt
(``model_config.orientation_frame``, :mod:`pedrec.eval.inference`): a model trained on allocentric
(ray-relative) phi is turned back to the camera frame as at inference time, through the viewing ray of the
*predicted* hip pixel and the image's intrinsics K (:func:`pedrec.eval.decode.viewing_rays`). Samples without K
use the ray through the GT hip position; samples with neither keep the prediction as it is, as training
(:func:`pedrec.transforms.augment.to_model_frame`) keeps their camera-frame labels. For such a model the scores
in its own frame are reported beside (``<frame>_body_phi_mae``, ...), on the samples with a known hip.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.eval.breakdown import action_breakdown, distance_breakdown
from pedrec.eval.decode import Predictions, viewing_rays
from pedrec.eval.inference import Predictor, predict_samples, predictor_frame
from pedrec.eval.labels import GroundTruth, LabelCollector
from pedrec.eval.summary import metrics_dict, orientation_summary, per_sample_errors


@dataclass
class EvalResult:
    """Everything one evaluation produced."""

    metrics: dict[str, Any]
    predictions: Predictions
    gt: GroundTruth
    tables: dict[str, list[dict]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    #: the orientation frame of the model (its own phi is in predictions.model_phi when not "camera")
    orientation_frame: str = "camera"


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


def model_frame_metrics(pred: Predictions, gt: GroundTruth, frame: str) -> dict[str, Any]:
    """``<frame>_{body,head}_phi_*``: phi scored in the model's own frame (``model_phi``), on the samples whose
    labels could be turned into it (known hip position)."""
    known = gt.position_known.astype(bool)

    def own(angles: np.ndarray, phi: np.ndarray) -> np.ndarray:
        return np.stack([angles[:, 0], phi], axis=-1)

    p = replace(pred, body=own(pred.body, pred.model_phi[:, 0]), head=own(pred.head, pred.model_phi[:, 1]))
    g = replace(gt, body=own(gt.body, gt.model_phi[:, 0]), head=own(gt.head, gt.model_phi[:, 1]),
                has_body_phi=gt.has_body_phi & known, has_head_phi=gt.has_head_phi & known)
    return {f"{frame}_{k}": v for k, v in orientation_summary(p, g).items() if "_phi_" in k}


def score(
    pred: Predictions,
    gt: GroundTruth,
    kind: str,
    coco_annotation_file: str | Path | None = None,
    frame: str = "camera",
) -> tuple[dict[str, Any], dict[str, list[dict]]]:
    """metrics.json contents and the breakdown tables of camera-frame predictions against the labels.

    For a model of another orientation `frame` (``pred.model_phi`` set) the scores in that frame come beside.
    """
    joint_set = joint_set_for(kind)
    actions = gt.actions if np.any(gt.actions != "") else None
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
    metrics = metrics_dict(pred, gt, joint_set=joint_set, actions=actions, coco_gt=coco_gt, coco_keypoints=coco_kp,
                           coco_ann_ids=coco_ids)
    metrics["joint_set"] = joint_set
    metrics["n"] = len(pred)
    if frame != "camera" and pred.model_phi is not None:
        metrics.update(model_frame_metrics(pred, gt, frame))
    tables: dict[str, list[dict]] = {}
    per = per_sample_errors(pred, gt, joint_set=joint_set)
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
    coco_annotation_file: str | Path | None = None,
    limit: int | None = None,
    progress: bool = True,
    workers: int = 0,
) -> EvalResult:
    """Predict and score a sequence of Samples of dataset `kind` (see :mod:`pedrec.dataset.kinds`)."""
    frame = predictor_frame(predictor)
    n = len(samples) if limit is None else min(len(samples), int(limit))
    collector = LabelCollector(frame)
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n, desc="eval", unit="person", leave=False)
    t0 = time.perf_counter()
    try:
        pred, predict_seconds = predict_samples(
            predictor, (samples[i] for i in range(n)), flip_test=flip_test, batch_size=batch_size,
            on_sample=collector, progress=bar, workers=workers, keep_model_phi=frame != "camera",
        )
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - t0
    gt = collector.result()
    metrics, tables = score(pred, gt, kind, coco_annotation_file, frame)
    metrics["orientation_frame"] = frame
    if frame != "camera":
        metrics[f"{frame}_rays_from_predicted_hip"] = int(viewing_rays(pred, gt.K, gt.position)[1].sum())
    metrics["flip_test"] = bool(flip_test)
    info = {"kind": kind, "n": n, "wall_seconds": wall, "predict_seconds": predict_seconds,
            "persons_per_second": n / wall if wall > 0 else None}
    return EvalResult(metrics=metrics, predictions=pred, gt=gt, tables=tables, info=info, orientation_frame=frame)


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
    from pedrec.atomic import check_output_dir
    from pedrec.dataset.files import check_image_files
    from pedrec.dataset.spec import open_samples
    from pedrec.eval.coco_eval import load_coco_gt
    from pedrec.eval.inference import load_predictor
    from pedrec.eval.report import write_outputs

    check_output_dir(out_dir, "evaluation folder")
    samples, spec = open_samples(data)
    if len(samples) == 0:
        raise ValueError(f"{spec.path}: the dataset has no samples ({data!r})")
    check_image_files(samples, str(spec.path))  # inputs first: a missing image fails now, not at the end
    coco_file = spec.path if spec.kind == "coco" else (spec.options.get("coco") if spec.kind == "mebow" else None)
    if coco_file is not None:
        load_coco_gt(coco_file)  # what the COCO AP will read, checked before predicting
    predictor, _ = load_predictor(str(checkpoint), device=device, bf16=bf16)
    result = evaluate_samples(
        predictor, samples, spec.kind, flip_test=flip_test, batch_size=batch_size,
        coco_annotation_file=coco_file, limit=limit, progress=progress, workers=workers,
    )
    result.info.update(checkpoint=str(checkpoint), data=data, device=device, bf16=bool(bf16),
                       batch_size=int(batch_size), workers=int(workers))
    write_outputs(out_dir, result)
    return result
