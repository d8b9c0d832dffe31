"""Pose and orientation metrics on numpy arrays (torch- and mujoco-free).

Conventions (see :mod:`pedrec.geometry`): 3D joints in mm in camera axes, orientations as [theta, phi]
in degrees, 2D joints in pixels. Every metric takes masks so that missing labels never count.

Aggregation rules:
  * MPJPE / P-MPJPE are means over all valid (sample, joint) pairs. With complete labels this equals the
    mean of per-sample means. The "action mean" is the mean of per-action means (the H36M protocol).
  * Orientation accuracies are shares in [0, 1] (not percent) of samples with the label whose error is
    <= the threshold; MAE in degrees. Phi errors wrap around (min(|a-b|, 360-|a-b|)); theta errors are
    plain absolute differences.
  * PCK: a joint is correct when its pixel error is <= alpha * torso size, where the torso size of a
    sample is the mean of the two torso diagonals |left_shoulder - right_hip| and
    |right_shoulder - left_hip| of the ground truth (COCO / PedRec joint indices 5, 6, 11, 12). Samples
    whose four torso joints are not all labelled, or whose torso size is < 1 px, are excluded.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pedrec.geometry import angular_error
from pedrec.skeleton import H36M17_TO_PEDREC, JOINT_INDEX, NUM_JOINTS, ROOT_JOINT

#: Orientation accuracy thresholds in degrees.
ORIENTATION_THRESHOLDS: tuple[float, ...] = (5.0, 15.0, 22.5, 30.0, 45.0)
#: PCK thresholds as fractions of the torso size.
PCK_ALPHAS: tuple[float, ...] = (0.05, 0.2)
JOINT_SETS: tuple[str, ...] = ("h36m17", "all")

_LS, _RS = JOINT_INDEX["left_shoulder"], JOINT_INDEX["right_shoulder"]
_LH, _RH = JOINT_INDEX["left_hip"], JOINT_INDEX["right_hip"]


def threshold_key(threshold: float) -> str:
    """Key suffix of a threshold: 22.5 -> '22_5', 45 -> '45', 0.05 -> '0_05'."""
    text = f"{threshold:g}"
    return text.replace(".", "_")


# --- 3D pose ----------------------------------------------------------------------------------


def _select_joints(
    pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None, joint_set: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Check shapes, pick the joint subset and return (pred, gt, valid, root index in the subset)."""
    pred = np.asarray(pred, dtype=np.float64)
    gt = np.asarray(gt, dtype=np.float64)
    if pred.shape != gt.shape or pred.ndim != 3 or pred.shape[1:] != (NUM_JOINTS, 3):
        raise ValueError(f"expected pred and gt of shape (N, {NUM_JOINTS}, 3), got {pred.shape} and {gt.shape}")
    if valid is None:
        valid = np.ones(pred.shape[:2], dtype=bool)
    valid = np.asarray(valid, dtype=bool)
    if valid.shape != pred.shape[:2]:
        raise ValueError(f"expected a joint mask of shape {pred.shape[:2]}, got {valid.shape}")
    if joint_set == "h36m17":
        idx = list(H36M17_TO_PEDREC)
        return pred[:, idx], gt[:, idx], valid[:, idx], 0
    if joint_set == "all":
        return pred, gt, valid, ROOT_JOINT
    raise ValueError(f"unknown joint set {joint_set!r}; expected one of {JOINT_SETS}")


def joint_errors_3d(
    pred: np.ndarray,
    gt: np.ndarray,
    valid: np.ndarray | None = None,
    joint_set: str = "h36m17",
    root_relative: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint Euclidean errors (N, J) in mm and the matching (N, J) mask, no alignment.

    pred, gt: (N, 26, 3). With `root_relative`, each pose has its own hip_center subtracted first (a
    no-op for labels that are already hip-relative). `valid` (N, 26) marks labelled GT joints.
    """
    p, g, v, root = _select_joints(pred, gt, valid, joint_set)
    if root_relative:
        p = p - p[:, root : root + 1]
        g = g - g[:, root : root + 1]
    return np.linalg.norm(p - g, axis=-1), v


def masked_mean(err: np.ndarray, mask: np.ndarray) -> float | None:
    """Mean of `err` over the True entries of `mask`; None when there are none."""
    n = int(mask.sum())
    return float(err[mask].sum() / n) if n else None


def per_sample_mean(err: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(N,) row means of (N, J) `err` over `mask`; NaN for rows without a True entry."""
    count = mask.sum(axis=1)
    total = np.where(mask, err, 0.0).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def mpjpe(pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, joint_set: str = "h36m17") -> float | None:
    """Mean per-joint position error in mm (hip-relative, no alignment); None when nothing is valid."""
    err, mask = joint_errors_3d(pred, gt, valid, joint_set)
    return masked_mean(err, mask)


def mpjpe_per_sample(
    pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, joint_set: str = "h36m17"
) -> np.ndarray:
    """(N,) per-sample MPJPE in mm; NaN for samples without a valid joint."""
    return per_sample_mean(*joint_errors_3d(pred, gt, valid, joint_set))


def similarity_align(
    pred: np.ndarray, gt: np.ndarray, weights: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Per-pose least-squares similarity alignment (Umeyama) of `pred` onto `gt`.

    pred, gt: (N, J, 3); weights: (N, J) (0/1 masks work). Solves min_{s,R,t} sum_j w_j |s R p_j + t - g_j|^2
    with R a proper rotation (det +1; a reflection from the SVD is turned into the nearest rotation).
    Returns the aligned poses (N, J, 3) and an (N,) flag of poses that could be aligned (>= 3 weighted
    joints and non-degenerate spread); the others are returned unchanged.
    """
    p = np.asarray(pred, dtype=np.float64)
    g = np.asarray(gt, dtype=np.float64)
    if p.shape != g.shape or p.ndim != 3 or p.shape[-1] != 3:
        raise ValueError(f"expected pred and gt of the same shape (N, J, 3), got {p.shape} and {g.shape}")
    w = np.ones(p.shape[:2]) if weights is None else np.asarray(weights, dtype=np.float64)
    if w.shape != p.shape[:2]:
        raise ValueError(f"expected weights of shape {p.shape[:2]}, got {w.shape}")
    wsum = w.sum(axis=1)
    safe = np.maximum(wsum, 1e-12)[:, None]
    mu_p = np.einsum("nj,njk->nk", w, p) / safe
    mu_g = np.einsum("nj,njk->nk", w, g) / safe
    pc = p - mu_p[:, None]
    gc = g - mu_g[:, None]
    var_p = np.einsum("nj,njk,njk->n", w, pc, pc) / safe[:, 0]
    cov = np.einsum("nj,nja,njb->nab", w, gc, pc) / safe[:, None]  # sum_j w (g - mu_g)(p - mu_p)^T
    u, d, vt = np.linalg.svd(cov)
    sign = np.sign(np.linalg.det(u) * np.linalg.det(vt))
    sign = np.where(sign == 0, 1.0, sign)
    s_diag = np.ones((p.shape[0], 3))
    s_diag[:, 2] = sign
    rot = np.einsum("nab,nb,nbc->nac", u, s_diag, vt)
    ok = (np.count_nonzero(w > 0, axis=1) >= 3) & (var_p > 1e-9)
    scale = np.where(ok, (d * s_diag).sum(axis=1) / np.where(ok, var_p, 1.0), 1.0)
    aligned = scale[:, None, None] * np.einsum("nab,njb->nja", rot, pc) + mu_g[:, None]
    return np.where(ok[:, None, None], aligned, p), ok


def pmpjpe_errors(
    pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, joint_set: str = "h36m17"
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint errors (N, J) after per-pose similarity alignment on the valid joints, and the mask.

    Poses that cannot be aligned (fewer than 3 valid joints) are masked out entirely.
    """
    p, g, v, _ = _select_joints(pred, gt, valid, joint_set)
    aligned, ok = similarity_align(p, g, v)
    return np.linalg.norm(aligned - g, axis=-1), v & ok[:, None]


def pmpjpe(
    pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, joint_set: str = "h36m17"
) -> float | None:
    """Procrustes-aligned MPJPE in mm (per-pose scale, rotation, translation); None when nothing is valid."""
    return masked_mean(*pmpjpe_errors(pred, gt, valid, joint_set))


def pmpjpe_per_sample(
    pred: np.ndarray, gt: np.ndarray, valid: np.ndarray | None = None, joint_set: str = "h36m17"
) -> np.ndarray:
    """(N,) per-sample P-MPJPE in mm; NaN for samples that could not be aligned."""
    return per_sample_mean(*pmpjpe_errors(pred, gt, valid, joint_set))


def per_action_mean(
    per_sample: np.ndarray, actions: Sequence[str] | np.ndarray
) -> tuple[dict[str, float], float | None]:
    """Mean of a per-sample metric per action (NaN samples skipped) and the mean of the per-action means.

    Returns ({action: mean}, mean over actions) with actions sorted by name; actions whose samples are
    all NaN are left out. The second value is None when no action has a value.
    """
    values = np.asarray(per_sample, dtype=np.float64)
    acts = np.asarray(actions).astype(str)
    if acts.shape != values.shape:
        raise ValueError(f"expected one action per sample: {acts.shape} actions for {values.shape} values")
    table: dict[str, float] = {}
    for name in np.unique(acts):
        sel = (acts == name) & np.isfinite(values)
        if sel.any():
            table[str(name)] = float(values[sel].mean())
    return table, (float(np.mean(list(table.values()))) if table else None)


# --- orientation ------------------------------------------------------------------------------


def orientation_errors(pred: np.ndarray, gt: np.ndarray, angle: str) -> np.ndarray:
    """Absolute angle errors in degrees: wrap-around for 'phi', plain |a - b| for 'theta'."""
    if angle == "phi":
        return angular_error(pred, gt)
    if angle == "theta":
        return np.abs(np.asarray(pred, dtype=np.float64) - np.asarray(gt, dtype=np.float64))
    raise ValueError(f"unknown orientation angle {angle!r}; expected 'phi' or 'theta'")


def orientation_metrics(
    pred: np.ndarray,
    gt: np.ndarray,
    valid: np.ndarray | None = None,
    angle: str = "phi",
    thresholds: Sequence[float] = ORIENTATION_THRESHOLDS,
) -> dict[str, float | int | None]:
    """Acc(X) (share in [0, 1] with error <= X deg) for each threshold, MAE (deg) and n, on labelled samples.

    pred, gt: (N,) angles in degrees; valid: (N,) label flags. Keys: 'acc5', 'acc22_5', ..., 'mae', 'n';
    the accuracies and MAE are None when no sample has the label.
    """
    pred = np.asarray(pred, dtype=np.float64).reshape(-1)
    gt = np.asarray(gt, dtype=np.float64).reshape(-1)
    if pred.shape != gt.shape:
        raise ValueError(f"expected pred and gt of the same length, got {pred.shape} and {gt.shape}")
    mask = np.ones(pred.shape, dtype=bool) if valid is None else np.asarray(valid, dtype=bool).reshape(-1)
    if mask.shape != pred.shape:
        raise ValueError(f"expected a label mask of shape {pred.shape}, got {mask.shape}")
    err = orientation_errors(pred[mask], gt[mask], angle)
    out: dict[str, float | int | None] = {}
    for t in thresholds:
        out[f"acc{threshold_key(t)}"] = float(np.mean(err <= t)) if err.size else None
    out["mae"] = float(err.mean()) if err.size else None
    out["n"] = int(err.size)
    return out


def orientation_scores(pred: np.ndarray, gt: np.ndarray, gross_deg: float = 90.0) -> dict[str, float | int | None]:
    """The sim-to-real orientation figures of phi predictions against labels (degrees, (N,) each):

    acc22_5 and acc45 (shares), mae (deg), median (deg), gross (count of errors > `gross_deg`) and n.
    """
    m = orientation_metrics(pred, gt, thresholds=(22.5, 45.0))
    err = orientation_errors(np.asarray(pred, np.float64).reshape(-1), np.asarray(gt, np.float64).reshape(-1), "phi")
    m["median"] = float(np.median(err)) if err.size else None
    m["gross"] = int(np.sum(err > gross_deg))
    return m


def constant_guess_scores(gt: np.ndarray, constants: Sequence[float], gross_deg: float = 90.0) -> dict[str, dict]:
    """:func:`orientation_scores` of answering one constant phi for every sample, per constant (key: degrees)."""
    gt = np.asarray(gt, np.float64).reshape(-1)
    return {f"{c:g}": orientation_scores(np.full_like(gt, float(c)), gt, gross_deg) for c in constants}


# --- 2D pose and visibility -------------------------------------------------------------------


def torso_size(gt_2d: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """(N,) torso size in px: mean of |left_shoulder - right_hip| and |right_shoulder - left_hip|.

    gt_2d: (N, J>=13, >=2) COCO-17 or PedRec-26 joints (same indices for these four). NaN where one of
    the four joints is not labelled.
    """
    j = np.asarray(gt_2d, dtype=np.float64)[..., :2]
    if j.ndim != 3 or j.shape[1] < 13:
        raise ValueError(f"expected 2D joints of shape (N, 17 or 26, 2), got {j.shape}")
    d1 = np.linalg.norm(j[:, _LS] - j[:, _RH], axis=-1)
    d2 = np.linalg.norm(j[:, _RS] - j[:, _LH], axis=-1)
    size = 0.5 * (d1 + d2)
    if valid is not None:
        v = np.asarray(valid, dtype=bool)
        size = np.where(v[:, _LS] & v[:, _RS] & v[:, _LH] & v[:, _RH], size, np.nan)
    return size


def pck_hits(
    pred_2d: np.ndarray, gt_2d: np.ndarray, valid: np.ndarray | None = None, alpha: float = 0.2
) -> tuple[np.ndarray, np.ndarray]:
    """(N, J) correct-joint flags at `alpha` x torso size and the (N, J) mask of joints that count."""
    p = np.asarray(pred_2d, dtype=np.float64)[..., :2]
    g = np.asarray(gt_2d, dtype=np.float64)[..., :2]
    if p.shape != g.shape:
        raise ValueError(f"expected pred and gt 2D joints of the same shape, got {p.shape} and {g.shape}")
    v = np.ones(g.shape[:2], dtype=bool) if valid is None else np.asarray(valid, dtype=bool)
    size = torso_size(g, v)
    usable = np.isfinite(size) & (size >= 1.0)
    mask = v & usable[:, None]
    dist = np.linalg.norm(p - g, axis=-1)
    with np.errstate(invalid="ignore"):
        hits = dist <= alpha * np.where(usable, size, 1.0)[:, None]
    return hits & mask, mask


def pck(pred_2d: np.ndarray, gt_2d: np.ndarray, valid: np.ndarray | None = None, alpha: float = 0.2) -> float | None:
    """Share of labelled joints within `alpha` x torso size (see module docstring); None if none count."""
    hits, mask = pck_hits(pred_2d, gt_2d, valid, alpha)
    n = int(mask.sum())
    return float(hits.sum() / n) if n else None


def visibility_accuracy(
    pred_conf: np.ndarray, gt_visible: np.ndarray, supported: np.ndarray | None = None, threshold: float = 0.5
) -> float | None:
    """Share of supported joints whose predicted visibility (conf >= threshold) equals the label."""
    conf = np.asarray(pred_conf, dtype=np.float64)
    vis = np.asarray(gt_visible, dtype=bool)
    if conf.shape != vis.shape:
        raise ValueError(f"expected confidences and labels of the same shape, got {conf.shape} and {vis.shape}")
    sup = np.ones(vis.shape, dtype=bool) if supported is None else np.asarray(supported, dtype=bool)
    n = int(sup.sum())
    return float(((conf >= threshold) == vis)[sup].sum() / n) if n else None
