"""Metric breakdowns per distance band or action label, as tables (lists of dicts) a report can print."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pedrec.eval.metrics import threshold_key

#: Default distance band edges in metres; the last band is open ("20+ m").
DISTANCE_EDGES_M: tuple[float, ...] = (0.0, 5.0, 10.0, 15.0, 20.0)
#: Orientation accuracy thresholds shown in breakdown tables.
BREAKDOWN_THRESHOLDS: tuple[float, ...] = (22.5, 45.0)


def camera_distance_mm(position_mm: np.ndarray, mode: str = "norm") -> np.ndarray:
    """(N,) distance of the hip from the camera: Euclidean norm ('norm') or depth along the axis ('z')."""
    p = np.asarray(position_mm, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"expected hip positions of shape (N, 3) mm, got {p.shape}")
    if mode == "norm":
        return np.linalg.norm(p, axis=1)
    if mode == "z":
        return p[:, 2]
    raise ValueError(f"unknown distance mode {mode!r}; expected 'norm' or 'z'")


def distance_bands(
    distance_mm: np.ndarray, edges_m: Sequence[float] = DISTANCE_EDGES_M
) -> tuple[np.ndarray, list[str]]:
    """Band label per sample ('0-5 m', ..., '20+ m') and the band order.

    Band k holds edges[k] <= d < edges[k+1] (in metres); the last band is open-ended. Distances below
    the first edge or non-finite get the label 'n/a' (appended to the order only if it occurs).
    """
    edges = [float(e) for e in edges_m]
    if len(edges) < 1 or any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
        raise ValueError(f"distance band edges must be increasing, got {edges}")
    names = [f"{a:g}-{b:g} m" for a, b in zip(edges, edges[1:], strict=False)] + [f"{edges[-1]:g}+ m"]
    d_m = np.asarray(distance_mm, dtype=np.float64) / 1000.0
    idx = np.searchsorted(np.asarray(edges), d_m, side="right") - 1
    bad = ~np.isfinite(d_m) | (idx < 0)
    labels = np.asarray(names, dtype=object)[np.clip(idx, 0, len(names) - 1)]
    labels[bad] = "n/a"
    order = names + (["n/a"] if bad.any() else [])
    return labels.astype(str), order


def _summarise(per_sample: dict[str, np.ndarray], sel: np.ndarray) -> dict[str, float | int | None]:
    row: dict[str, float | int | None] = {"n": int(sel.sum())}
    for key, values in per_sample.items():
        v = values[sel]
        v = v[np.isfinite(v)]
        if key.endswith("_err"):
            base = key[: -len("_err")]
            for t in BREAKDOWN_THRESHOLDS:
                row[f"{base}_acc{threshold_key(t)}"] = float(np.mean(v <= t)) if v.size else None
            row[f"{base}_mae"] = float(v.mean()) if v.size else None
        else:
            row[key] = float(v.mean()) if v.size else None
    return row


def breakdown_table(
    per_sample: dict[str, np.ndarray],
    groups: Sequence[str] | np.ndarray,
    group_name: str = "group",
    order: Sequence[str] | None = None,
    include_all: bool = True,
) -> list[dict[str, float | int | str | None]]:
    """One row per group (and a final 'all' row): n plus the mean of each per-sample metric.

    `per_sample` comes from :func:`pedrec.eval.summary.per_sample_errors`; keys ending in '_err'
    (orientation errors, degrees) become Acc(22.5), Acc(45) and MAE columns. NaN samples are skipped
    per metric. Groups appear in `order` (default: sorted), empty groups of `order` get n = 0.
    """
    labels = np.asarray(groups).astype(str)
    for key, values in per_sample.items():
        if np.asarray(values).shape != labels.shape:
            raise ValueError(f"per-sample {key} has shape {np.asarray(values).shape}, groups {labels.shape}")
    arrays = {k: np.asarray(v, dtype=np.float64) for k, v in per_sample.items()}
    names = list(order) if order is not None else sorted(set(labels.tolist()))
    rows: list[dict[str, float | int | str | None]] = []
    for name in names:
        rows.append({group_name: name, **_summarise(arrays, labels == name)})
    if include_all:
        rows.append({group_name: "all", **_summarise(arrays, np.ones(labels.shape, dtype=bool))})
    return rows


def distance_breakdown(
    per_sample: dict[str, np.ndarray],
    position_mm: np.ndarray,
    mode: str = "norm",
    edges_m: Sequence[float] = DISTANCE_EDGES_M,
) -> list[dict[str, float | int | str | None]]:
    """:func:`breakdown_table` over camera-distance bands of the hip positions (N, 3) mm."""
    labels, order = distance_bands(camera_distance_mm(position_mm, mode), edges_m)
    return breakdown_table(per_sample, labels, group_name="distance", order=order)


def action_breakdown(
    per_sample: dict[str, np.ndarray], actions: Sequence[str] | np.ndarray
) -> list[dict[str, float | int | str | None]]:
    """:func:`breakdown_table` per action label (sorted by name)."""
    return breakdown_table(per_sample, actions, group_name="action")
