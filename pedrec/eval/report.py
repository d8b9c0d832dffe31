"""Write an evaluation's outputs: metrics.json, report.md (paper-style tables) and predictions.npz (atomic writes)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.atomic import atomic_path, atomic_write, atomic_write_json
from pedrec.eval.metrics import ORIENTATION_THRESHOLDS, threshold_key
from pedrec.eval.tables import format_value, markdown_table


def save_predictions(path: str | os.PathLike, result: Any) -> Path:
    """predictions.npz: per-sample predictions (pred_*) and labels (gt_*), readable with allow_pickle=False."""
    p, g = result.predictions, result.gt
    arrays = {
        "pred_joints_2d": p.joints_2d, "pred_joints_3d": p.joints_3d, "pred_visibility": p.visibility,
        "pred_body": p.body, "pred_head": p.head, "pred_phi_confidence": p.phi_confidence,
    }
    frame = result.orientation_frame
    if frame != "camera":
        arrays[f"pred_body_phi_{frame}"], arrays[f"pred_head_phi_{frame}"] = p.model_phi[:, 0], p.model_phi[:, 1]
    for name in g.__dataclass_fields__:
        if name != "model_phi":  # follows from gt_body, gt_head and gt_position
            arrays[f"gt_{name}"] = np.asarray(getattr(g, name))
    with atomic_path(path, suffix=".tmp.npz") as tmp:
        np.savez_compressed(tmp, **arrays)
    return Path(path)


def _table(rows: list[dict[str, Any]], floatfmt: str) -> str:
    return markdown_table(rows, floatfmt=floatfmt).rstrip("\n")


def _pct(v: Any) -> Any:
    return None if v is None else 100.0 * float(v)


def orientation_rows(metrics: dict[str, Any], prefix: str = "") -> list[dict[str, Any]]:
    """Rows 'body phi', 'body theta', 'head phi', 'head theta': Acc(X) in %, MAE in degrees, n."""
    rows = []
    for part in ("body", "head"):
        for angle in ("phi", "theta"):
            base = f"{prefix}{part}_{angle}"
            if metrics.get(f"{base}_mae") is None and not prefix:
                continue
            row: dict[str, Any] = {"label": f"{part} {angle}"}
            for t in ORIENTATION_THRESHOLDS:
                row[f"Acc({t:g}) %"] = _pct(metrics.get(f"{base}_acc{threshold_key(t)}"))
            row["MAE deg"] = metrics.get(f"{base}_mae")
            row["n"] = metrics.get(f"{base}_n")
            rows.append(row)
    return [r for r in rows if r["MAE deg"] is not None]


def paper_summary_row(metrics: dict[str, Any]) -> dict[str, Any]:
    """One row like the paper's result tables: MPJPE and body/head phi Acc(22.5) %, Acc(45) %, MAE (deg).

    Columns without a value are left out; an empty dict when nothing applies.
    """
    row: dict[str, Any] = {"MPJPE mm": metrics.get("mpjpe_mm")}
    for part in ("body", "head"):
        row[f"{part} phi Acc(22.5) %"] = _pct(metrics.get(f"{part}_phi_acc22_5"))
        row[f"{part} phi Acc(45) %"] = _pct(metrics.get(f"{part}_phi_acc45"))
        row[f"{part} phi MAE"] = metrics.get(f"{part}_phi_mae")
    row["COCO AP"] = _pct(metrics.get("coco_ap"))
    return {k: v for k, v in row.items() if v is not None}


def action_mpjpe_row(action_rows: list[dict], metrics: dict[str, Any]) -> dict[str, Any]:
    """MPJPE per action as one row (actions as columns) plus the mean of the per-action means (H36M layout)."""
    row = {r["action"]: r["mpjpe_mm"] for r in action_rows if r["action"] != "all" and r.get("mpjpe_mm") is not None}
    if not row:
        return {}
    row["mean"] = metrics.get("mpjpe_action_mean_mm")
    return row


def _breakdown_rows(rows: list[dict], group: str) -> list[dict[str, Any]]:
    out = []
    for r in rows:
        out.append({
            group: r[group], "n": r["n"], "MPJPE mm": r.get("mpjpe_mm"), "P-MPJPE mm": r.get("pmpjpe_mm"),
            "body phi Acc(22.5) %": _pct(r.get("body_phi_acc22_5")),
            "body phi Acc(45) %": _pct(r.get("body_phi_acc45")),
            "body phi MAE": r.get("body_phi_mae"),
            "head phi Acc(22.5) %": _pct(r.get("head_phi_acc22_5")),
            "head phi Acc(45) %": _pct(r.get("head_phi_acc45")),
            "head phi MAE": r.get("head_phi_mae"),
            "PCK@0.2 %": _pct(r.get("pck_0_2")),
        })
    keep = [c for c in out[0] if any(row[c] is not None for row in out)] if out else []
    return [{c: row[c] for c in keep} for row in out]


def render_report(result: Any) -> str:
    """The Markdown report of an evaluation (tables laid out like the paper's)."""
    m, info = result.metrics, result.info
    lines = ["# PedRecNet evaluation", ""]
    for key in ("checkpoint", "data", "kind", "n", "device", "bf16", "batch_size"):
        if key in info:
            lines.append(f"- {key}: {format_value(info[key])}")
    lines.append(f"- flip test: {m.get('flip_test')}; orientation frame of the model: {m.get('orientation_frame')}")
    pps = info.get("persons_per_second")
    if pps:
        lines.append(f"- speed: {pps:.1f} persons/s end to end ({info.get('wall_seconds', 0):.2f} s wall)")
    lines.append("")
    summary = paper_summary_row(m)
    if summary:
        lines += ["## Summary (paper layout)", "", _table([summary], floatfmt=".1f"), ""]
    if m.get("mpjpe_mm") is not None:
        joints = "H36M-17 joints" if m.get("joint_set") == "h36m17" else "all 26 joints"
        lines += [f"## 3D pose ({joints}, hip-relative, mm)", ""]
        row = {"MPJPE": m["mpjpe_mm"], "P-MPJPE": m.get("pmpjpe_mm"), "n": m.get("n_3d")}
        if m.get("mpjpe_action_mean_mm") is not None:
            row["MPJPE (mean of action means)"] = m["mpjpe_action_mean_mm"]
            row["P-MPJPE (mean of action means)"] = m.get("pmpjpe_action_mean_mm")
        lines += [_table([row], floatfmt=".1f"), ""]
    orient = orientation_rows(m)
    if orient:
        lines += ["## Orientation (degrees; wrap-around error for phi)", "", _table(orient, floatfmt=".1f"), ""]
    allo = orientation_rows(m, prefix="allocentric_")
    if allo:
        lines += ["## Orientation in the allocentric (ray-relative) frame the model predicts", "",
                  _table(allo, floatfmt=".1f"), ""]
    two_d = {"COCO AP": _pct(m.get("coco_ap")), "AP50": _pct(m.get("coco_ap50")), "AP75": _pct(m.get("coco_ap75")),
             "PCK@0.05 %": _pct(m.get("pck_0_05")), "PCK@0.2 %": _pct(m.get("pck_0_2")),
             "visibility acc %": _pct(m.get("visibility_acc"))}
    if any(v is not None for v in two_d.values()):
        lines += ["## 2D pose (GT boxes; PCK torso-normalised)", "", _table([two_d], floatfmt=".1f"), ""]
    per_action = action_mpjpe_row(result.tables.get("action") or [], m)
    if per_action:
        lines += ["## MPJPE per action (mm; mean = mean of the per-action means)", "",
                  _table([per_action], floatfmt=".1f"), ""]
    for name, group in (("action", "action"), ("distance", "distance")):
        rows = result.tables.get(name)
        if rows:
            lines += [f"## Per {name}", "", _table(_breakdown_rows(rows, group), floatfmt=".1f"), ""]
    lines += ["Accuracies in %, errors in mm or degrees; '-' where the data has no such label. "
              "All numbers are also in metrics.json (accuracies there as shares in [0, 1]).", ""]
    return "\n".join(lines)


def write_outputs(out_dir: str | os.PathLike, result: Any) -> dict[str, Path]:
    """Write metrics.json, report.md and predictions.npz into `out_dir`; returns their paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    metrics = dict(result.metrics)
    metrics["info"] = result.info
    metrics["tables"] = result.tables
    return {
        "metrics": atomic_write_json(out / "metrics.json", metrics, nan_as_null=True),
        "report": atomic_write(out / "report.md", render_report(result)),
        "predictions": save_predictions(out / "predictions.npz", result),
    }
