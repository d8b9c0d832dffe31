"""Assemble the flat metrics dict (the contents of metrics.json) and per-sample errors of
:class:`~pedrec.eval.decode.Predictions` against :class:`~pedrec.eval.labels.GroundTruth`.

Every key is always present; a value is None where the data has no such label (for example coco_ap
for a dataset without 2D keypoints). Accuracies are shares in [0, 1], errors in mm or degrees.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pedrec.eval import metrics as m
from pedrec.eval.decode import Predictions
from pedrec.eval.labels import GroundTruth

PARTS: tuple[str, ...] = ("body", "head")
ANGLES: tuple[str, ...] = ("theta", "phi")


def _check(pred: Predictions, gt: GroundTruth) -> int:
    if len(pred) != len(gt):
        raise ValueError(f"{len(pred)} predictions but {len(gt)} labels")
    for part in PARTS:
        p, g = getattr(pred, part), getattr(gt, part)
        if np.shape(p) != np.shape(g) or np.ndim(p) != 2 or np.shape(p)[1] != 2:
            raise ValueError(f"expected {part} orientations of shape (N, 2) [theta, phi], got {np.shape(p)} and "
                             f"{np.shape(g)}")
    return len(pred)


def _orientation(pred: Predictions, gt: GroundTruth, part: str, angle: str) -> tuple[np.ndarray, ...]:
    """(pred, gt, label flags) of one angle of one part, degrees."""
    j = ANGLES.index(angle)
    p, g = np.asarray(getattr(pred, part), np.float64), np.asarray(getattr(gt, part), np.float64)
    return p[:, j], g[:, j], np.asarray(getattr(gt, f"has_{part}_{angle}"), bool).reshape(-1)


def orientation_summary(pred: Predictions, gt: GroundTruth) -> dict[str, float | int | None]:
    """``{body,head}_{theta,phi}_{acc<X>,mae,n}`` of the labelled samples."""
    _check(pred, gt)
    out: dict[str, float | int | None] = {}
    for part in PARTS:
        for angle in ANGLES:
            for key, value in m.orientation_metrics(*_orientation(pred, gt, part, angle), angle=angle).items():
                out[f"{part}_{angle}_{key}"] = value
    return out


def metrics_dict(
    pred: Predictions,
    gt: GroundTruth,
    *,
    joint_set: str = "h36m17",
    actions: Sequence[str] | np.ndarray | None = None,
    coco_gt: str | Path | dict | None = None,
    coco_keypoints: np.ndarray | None = None,
    coco_ann_ids: Sequence[int] | None = None,
) -> dict[str, float | int | None]:
    """The flat metrics dict for one evaluation.

    3D: MPJPE / P-MPJPE over `joint_set`; `actions` (N,) adds the mean of per-action means.
    Orientation: :func:`orientation_summary`. 2D: PCK of the joints in pixels; visibility confidences vs labels.
    COCO AP: GT JSON path/dict and predictions (M, 17, 3) aligned with its evaluable annotations.
    """
    _check(pred, gt)
    out: dict[str, float | int | None] = {}
    # 3D pose
    err, mask = m.joint_errors_3d(pred.joints_3d, gt.joints_3d, gt.joints_3d_valid, joint_set)
    perr, pmask = m.pmpjpe_errors(pred.joints_3d, gt.joints_3d, gt.joints_3d_valid, joint_set)
    out["mpjpe_mm"] = m.masked_mean(err, mask)
    out["pmpjpe_mm"] = m.masked_mean(perr, pmask)
    out["mpjpe_action_mean_mm"] = out["pmpjpe_action_mean_mm"] = None
    if actions is not None:
        out["mpjpe_action_mean_mm"] = m.per_action_mean(m.per_sample_mean(err, mask), actions)[1]
        out["pmpjpe_action_mean_mm"] = m.per_action_mean(m.per_sample_mean(perr, pmask), actions)[1]
    out["n_3d"] = int(mask.any(axis=1).sum())
    out.update(orientation_summary(pred, gt))
    # 2D pose
    for alpha in m.PCK_ALPHAS:
        out[f"pck_{m.threshold_key(alpha)}"] = m.pck(pred.joints_2d, gt.joints_2d, gt.joints_2d_valid, alpha)
    out["visibility_acc"] = m.visibility_accuracy(pred.visibility, gt.visibility, gt.visibility_supported)
    out["coco_ap"] = out["coco_ap50"] = out["coco_ap75"] = None
    if coco_gt is not None and coco_keypoints is not None:
        from pedrec.eval.coco_eval import coco_keypoint_eval

        stats = coco_keypoint_eval(coco_gt, coco_keypoints, coco_ann_ids)
        out["coco_ap"], out["coco_ap50"], out["coco_ap75"] = stats["ap"], stats["ap50"], stats["ap75"]
    return out


def per_sample_errors(pred: Predictions, gt: GroundTruth, *, joint_set: str = "h36m17") -> dict[str, np.ndarray]:
    """(N,) per-sample arrays for breakdown tables; NaN where a sample has no such label.

    Keys: mpjpe_mm, pmpjpe_mm, {body,head}_{theta,phi}_err (deg), pck_0_05 / pck_0_2 (share of the
    sample's counted joints).
    """
    n = _check(pred, gt)
    out: dict[str, np.ndarray] = {
        "mpjpe_mm": m.mpjpe_per_sample(pred.joints_3d, gt.joints_3d, gt.joints_3d_valid, joint_set),
        "pmpjpe_mm": m.pmpjpe_per_sample(pred.joints_3d, gt.joints_3d, gt.joints_3d_valid, joint_set),
    }
    for part in PARTS:
        for angle in ANGLES:
            p, g, v = _orientation(pred, gt, part, angle)
            out[f"{part}_{angle}_err"] = np.where(v, m.orientation_errors(p, g, angle), np.nan)
    for alpha in m.PCK_ALPHAS:
        hits, mask = m.pck_hits(pred.joints_2d, gt.joints_2d, gt.joints_2d_valid, alpha)
        count = mask.sum(axis=1)
        out[f"pck_{m.threshold_key(alpha)}"] = np.where(count > 0, hits.sum(axis=1) / np.maximum(count, 1), np.nan)
    for key, value in out.items():
        if value.shape != (n,):
            raise ValueError(f"per-sample {key} has shape {value.shape}, expected ({n},)")
    return out
