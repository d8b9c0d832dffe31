"""Assemble the flat metrics dict (the contents of metrics.json) and per-sample errors from arrays.

Every key is always present; a value is None where the data has no such label (for example coco_ap
for a dataset without 2D keypoints). Accuracies are shares in [0, 1], errors in mm or degrees.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pedrec.eval import metrics as m

PARTS: tuple[str, ...] = ("body", "head")
ANGLES: tuple[str, ...] = ("theta", "phi")


def _flags(valid: np.ndarray | None, n: int) -> np.ndarray:
    return np.ones(n, dtype=bool) if valid is None else np.asarray(valid, dtype=bool).reshape(-1)


def _orientation_arrays(
    pred: np.ndarray | None, gt: np.ndarray | None, theta_valid: np.ndarray | None, phi_valid: np.ndarray | None
) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]] | None:
    """{'theta': (pred, gt, valid), 'phi': ...} from (N, 2) [theta, phi] arrays, or None if absent."""
    if pred is None or gt is None:
        return None
    p = np.asarray(pred, dtype=np.float64)
    g = np.asarray(gt, dtype=np.float64)
    if p.shape != g.shape or p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"expected orientations of shape (N, 2) [theta, phi], got {p.shape} and {g.shape}")
    n = p.shape[0]
    return {
        "theta": (p[:, 0], g[:, 0], _flags(theta_valid, n)),
        "phi": (p[:, 1], g[:, 1], _flags(phi_valid, n)),
    }


def metrics_dict(
    *,
    joints_3d_pred: np.ndarray | None = None,
    joints_3d_gt: np.ndarray | None = None,
    joints_3d_valid: np.ndarray | None = None,
    joint_set: str = "h36m17",
    actions: Sequence[str] | np.ndarray | None = None,
    body_pred: np.ndarray | None = None,
    body_gt: np.ndarray | None = None,
    body_theta_valid: np.ndarray | None = None,
    body_phi_valid: np.ndarray | None = None,
    head_pred: np.ndarray | None = None,
    head_gt: np.ndarray | None = None,
    head_theta_valid: np.ndarray | None = None,
    head_phi_valid: np.ndarray | None = None,
    joints_2d_pred: np.ndarray | None = None,
    joints_2d_gt: np.ndarray | None = None,
    joints_2d_valid: np.ndarray | None = None,
    visibility_pred: np.ndarray | None = None,
    visibility_gt: np.ndarray | None = None,
    visibility_supported: np.ndarray | None = None,
    coco_gt: str | Path | dict | None = None,
    coco_keypoints: np.ndarray | None = None,
    coco_ann_ids: Sequence[int] | None = None,
) -> dict[str, float | int | None]:
    """The flat metrics dict for one evaluation.

    3D: joints (N, 26, 3) mm, mask (N, 26); `actions` (N,) adds the mean of per-action means.
    Orientation: (N, 2) [theta, phi] degrees with (N,) label flags per angle.
    2D: joints (N, J, 2) px with mask (N, J) for PCK; visibility confidences (N, J) in [0, 1] vs labels.
    COCO AP: GT JSON path/dict and predictions (M, 17, 3) aligned with its evaluable annotations.
    """
    out: dict[str, float | int | None] = {}
    # 3D pose
    out["mpjpe_mm"] = out["pmpjpe_mm"] = out["mpjpe_action_mean_mm"] = out["pmpjpe_action_mean_mm"] = None
    out["n_3d"] = 0
    if joints_3d_pred is not None and joints_3d_gt is not None:
        err, mask = m.joint_errors_3d(joints_3d_pred, joints_3d_gt, joints_3d_valid, joint_set)
        perr, pmask = m.pmpjpe_errors(joints_3d_pred, joints_3d_gt, joints_3d_valid, joint_set)
        out["mpjpe_mm"] = m.masked_mean(err, mask)
        out["pmpjpe_mm"] = m.masked_mean(perr, pmask)
        out["n_3d"] = int(mask.any(axis=1).sum())
        if actions is not None:
            out["mpjpe_action_mean_mm"] = m.per_action_mean(m.per_sample_mean(err, mask), actions)[1]
            out["pmpjpe_action_mean_mm"] = m.per_action_mean(m.per_sample_mean(perr, pmask), actions)[1]
    # orientation
    for part, (pred, gt, tv, pv) in {
        "body": (body_pred, body_gt, body_theta_valid, body_phi_valid),
        "head": (head_pred, head_gt, head_theta_valid, head_phi_valid),
    }.items():
        arrays = _orientation_arrays(pred, gt, tv, pv)
        for angle in ANGLES:
            if arrays is None:
                res = m.orientation_metrics(np.zeros(0), np.zeros(0), angle=angle)
            else:
                res = m.orientation_metrics(*arrays[angle], angle=angle)
            for key, value in res.items():
                out[f"{part}_{angle}_{key}"] = value
    # 2D pose
    for alpha in m.PCK_ALPHAS:
        key = f"pck_{m.threshold_key(alpha)}"
        out[key] = None
        if joints_2d_pred is not None and joints_2d_gt is not None:
            out[key] = m.pck(joints_2d_pred, joints_2d_gt, joints_2d_valid, alpha)
    out["visibility_acc"] = None
    if visibility_pred is not None and visibility_gt is not None:
        out["visibility_acc"] = m.visibility_accuracy(visibility_pred, visibility_gt, visibility_supported)
    out["coco_ap"] = out["coco_ap50"] = out["coco_ap75"] = None
    if coco_gt is not None and coco_keypoints is not None:
        from pedrec.eval.coco_eval import coco_keypoint_eval

        stats = coco_keypoint_eval(coco_gt, coco_keypoints, coco_ann_ids)
        out["coco_ap"], out["coco_ap50"], out["coco_ap75"] = stats["ap"], stats["ap50"], stats["ap75"]
    return out


def per_sample_errors(
    *,
    n: int,
    joints_3d_pred: np.ndarray | None = None,
    joints_3d_gt: np.ndarray | None = None,
    joints_3d_valid: np.ndarray | None = None,
    joint_set: str = "h36m17",
    body_pred: np.ndarray | None = None,
    body_gt: np.ndarray | None = None,
    body_theta_valid: np.ndarray | None = None,
    body_phi_valid: np.ndarray | None = None,
    head_pred: np.ndarray | None = None,
    head_gt: np.ndarray | None = None,
    head_theta_valid: np.ndarray | None = None,
    head_phi_valid: np.ndarray | None = None,
    joints_2d_pred: np.ndarray | None = None,
    joints_2d_gt: np.ndarray | None = None,
    joints_2d_valid: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
    """(n,) per-sample arrays for breakdown tables; NaN where a sample has no such label.

    Keys: mpjpe_mm, pmpjpe_mm, {body,head}_{theta,phi}_err (deg), pck_0_05 / pck_0_2 (share of the
    sample's counted joints).
    """
    nan = np.full(n, np.nan)
    out: dict[str, np.ndarray] = {"mpjpe_mm": nan.copy(), "pmpjpe_mm": nan.copy()}
    if joints_3d_pred is not None and joints_3d_gt is not None:
        out["mpjpe_mm"] = m.mpjpe_per_sample(joints_3d_pred, joints_3d_gt, joints_3d_valid, joint_set)
        out["pmpjpe_mm"] = m.pmpjpe_per_sample(joints_3d_pred, joints_3d_gt, joints_3d_valid, joint_set)
    for part, (pred, gt, tv, pv) in {
        "body": (body_pred, body_gt, body_theta_valid, body_phi_valid),
        "head": (head_pred, head_gt, head_theta_valid, head_phi_valid),
    }.items():
        arrays = _orientation_arrays(pred, gt, tv, pv)
        for angle in ANGLES:
            key = f"{part}_{angle}_err"
            out[key] = nan.copy()
            if arrays is not None:
                p, g, v = arrays[angle]
                out[key] = np.where(v, m.orientation_errors(p, g, angle), np.nan)
    for alpha in m.PCK_ALPHAS:
        key = f"pck_{m.threshold_key(alpha)}"
        out[key] = nan.copy()
        if joints_2d_pred is not None and joints_2d_gt is not None:
            hits, mask = m.pck_hits(joints_2d_pred, joints_2d_gt, joints_2d_valid, alpha)
            count = mask.sum(axis=1)
            out[key] = np.where(count > 0, hits.sum(axis=1) / np.maximum(count, 1), np.nan)
    for key, value in out.items():
        if value.shape != (n,):
            raise ValueError(f"per-sample {key} has shape {value.shape}, expected ({n},)")
    return out
