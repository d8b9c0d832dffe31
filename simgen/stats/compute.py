"""Statistics of :class:`~simgen.stats.labels.DatasetLabels`: summary numbers, histograms, entropy, overlap.

All vectorised numpy on label arrays. Conventions:
  * mean/std/min/max are over the records that have the quantity (NaN = absent); std is the
    population standard deviation (ddof = 0).
  * phi histograms have 36 bins of 10 deg over [0, 360); theta histograms 18 bins of 10 deg over [0, 180].
  * phi entropy = Shannon entropy of the 36-bin histogram / log(36): 1.0 = uniform, 0.0 = one bin.
  * per-joint rates are shares of the records whose joint is supported (has a visibility label);
    the flags are not exclusive (a joint can be out of frame and occluded).
  * histogram overlap of two datasets = sum_i min(p_i, q_i) over shared bins of the normalised
    histograms (1.0 = identical distributions, 0.0 = disjoint).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from pedrec.geometry import wrap_degrees
from pedrec.skeleton import JOINT_NAMES
from simgen.stats.labels import DatasetLabels

PHI_BINS = 36
THETA_BINS = 18
SIZE_BINS = 40
#: Scalar quantities with summary rows in the statistics table, with units.
SCALARS: dict[str, str] = {"b2d": "px", "box_h": "px", "b3d": "mm", "d": "mm"}
ANGLES: tuple[str, ...] = ("body_phi", "head_phi", "body_theta", "head_theta")
#: Quantities compared between datasets.
COMPARED: tuple[str, ...] = ("b2d", "box_h", "b3d", "d", "body_phi", "head_phi", "body_theta", "head_theta",
                             "body_height")
#: Percentiles reported for the box height (the photographs' yardstick: median and the 10-90 % range).
BOX_H_PERCENTILES: tuple[int, ...] = (10, 50, 90)


def summary(values: np.ndarray) -> dict[str, float | int | None]:
    """n, mean, std (ddof 0), min, max over the finite values; None where there are none."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return {"n": 0, "mean": None, "std": None, "min": None, "max": None}
    return {
        "n": int(v.size),
        "mean": float(v.mean()),
        "std": float(v.std()),
        "min": float(v.min()),
        "max": float(v.max()),
    }


def angle_edges(angle: str) -> np.ndarray:
    """Histogram bin edges for an angle kind: 'phi' (0..360 by 10) or 'theta' (0..180 by 10)."""
    if angle.endswith("phi"):
        return np.linspace(0.0, 360.0, PHI_BINS + 1)
    return np.linspace(0.0, 180.0, THETA_BINS + 1)


def phi_histogram(phi: np.ndarray, bins: int = PHI_BINS) -> np.ndarray:
    """Counts of finite phi values (deg, wrapped into [0, 360)) in `bins` equal bins."""
    p = np.asarray(phi, dtype=np.float64)
    p = wrap_degrees(p[np.isfinite(p)])
    idx = np.minimum((p * (bins / 360.0)).astype(np.int64), bins - 1)
    return np.bincount(idx, minlength=bins)


def normalized_entropy(counts: np.ndarray) -> float | None:
    """Shannon entropy of a histogram divided by log(number of bins); None for an empty histogram."""
    c = np.asarray(counts, dtype=np.float64)
    total = c.sum()
    if total <= 0 or c.size < 2:
        return None
    p = c[c > 0] / total
    return float(np.clip(-(p * np.log(p)).sum() / np.log(c.size), 0.0, 1.0))  # clip rounding to [0, 1]


def histogram(values: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Counts of the finite values in the bins (values outside the edges are dropped)."""
    v = np.asarray(values, dtype=np.float64)
    return np.histogram(v[np.isfinite(v)], bins=edges)[0]


def histogram_overlap(a: np.ndarray, b: np.ndarray) -> float | None:
    """sum_i min(p_i, q_i) of two count histograms on the same bins; None if either is empty."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.sum() <= 0 or b.sum() <= 0:
        return None
    return float(np.minimum(a / a.sum(), b / b.sum()).sum())


def _rate(flags: np.ndarray | None, supported: np.ndarray, count: np.ndarray) -> list[float | None] | None:
    if flags is None:
        return None
    hits = (flags & supported).sum(axis=0)
    return [float(h / c) if c else None for h, c in zip(hits, count, strict=True)]


def joint_rates(labels: DatasetLabels) -> dict[str, list]:
    """Per joint: supported count and visible / occluded / self-occluded / out-of-frame rates."""
    sup = labels.visibility_supported
    count = sup.sum(axis=0)
    return {
        "names": list(JOINT_NAMES),
        "supported": [int(c) for c in count],
        "visible_rate": _rate(labels.visible, sup, count),
        "occluded_rate": _rate(labels.occluded, sup, count),
        "self_occluded_rate": _rate(labels.self_occluded, sup, count),
        "out_of_frame_rate": _rate(labels.out_of_frame, sup, count),
    }


def quantity(labels: DatasetLabels, key: str) -> np.ndarray | None:
    """The per-record array of a compared quantity (None where the dataset has no such field)."""
    value = getattr(labels, key)
    if value is None:
        return None
    return np.asarray(value, dtype=np.float64)


def size_edges(values: list[np.ndarray], bins: int = SIZE_BINS) -> np.ndarray | None:
    """Shared bin edges over the finite values of several arrays (None if all are empty)."""
    finite = [v[np.isfinite(v)] for v in values if v is not None]
    finite = [v for v in finite if v.size]
    if not finite:
        return None
    lo = min(float(v.min()) for v in finite)
    hi = max(float(v.max()) for v in finite)
    if hi <= lo:
        hi = lo + 1.0
    return np.linspace(lo, hi, bins + 1)


def dataset_stats(labels: DatasetLabels) -> dict:
    """Every statistic of one dataset as a JSON-ready dict (see the module docstring)."""
    out: dict = {"name": labels.name, "kind": labels.kind, "source": labels.source, "n": labels.n}
    for key in SCALARS:
        s = summary(getattr(labels, key))
        out[f"{key}_n"] = s["n"]
        for stat in ("mean", "std", "min", "max"):
            out[f"{key}_{stat}"] = s[stat]
    hists: dict[str, dict] = {}
    for key in ANGLES:
        values = getattr(labels, key)
        out[f"{key}_n"] = int(np.isfinite(values).sum())
        edges = angle_edges(key)
        counts = phi_histogram(values) if key.endswith("phi") else histogram(values, edges)
        hists[key] = {"edges": edges.tolist(), "counts": counts.astype(int).tolist()}
        if key.endswith("phi"):
            out[f"{key}_entropy"] = normalized_entropy(counts)
        s = summary(values)
        out[f"{key}_mean"] = s["mean"]
    box_h = quantity(labels, "box_h")
    finite = box_h[np.isfinite(box_h)] if box_h is not None else np.zeros(0)
    for q in BOX_H_PERCENTILES:
        out[f"box_h_p{q}"] = float(np.percentile(finite, q)) if finite.size else None
    for key in ("b2d", "box_h", "b3d", "d", "body_height"):
        values = quantity(labels, key)
        edges = size_edges([values]) if values is not None else None
        if edges is not None:
            hists[key] = {"edges": edges.tolist(), "counts": histogram(values, edges).astype(int).tolist()}
    hs = summary(labels.body_height) if labels.body_height is not None else summary(np.zeros(0))
    for stat in ("n", "mean", "std", "min", "max"):
        out[f"body_height_{stat}"] = hs[stat]
    out["histograms"] = hists
    out["joints"] = joint_rates(labels)
    if labels.actions is not None:
        names, counts = np.unique(labels.actions, return_counts=True)
        out["actions"] = {str(a) if a else "(none)": int(c) for a, c in zip(names, counts, strict=True)}
    else:
        out["actions"] = {}
    return out


def compare(datasets: list[DatasetLabels]) -> dict:
    """Pairwise histogram overlap per quantity on shared bins, for two or more datasets.

    Returns {quantity: {"edges": [...], "counts": {name: [...]}, "overlap": {"A vs B": value|None}}};
    quantities that fewer than two datasets have are left out.
    """
    out: dict = {}
    for key in COMPARED:
        arrays = {d.name: quantity(d, key) for d in datasets}
        present = {k: v for k, v in arrays.items() if v is not None and np.isfinite(v).any()}
        if len(present) < 2:
            continue
        edges = angle_edges(key) if key in ANGLES else size_edges(list(present.values()))
        if key.endswith("phi"):
            counts = {k: phi_histogram(v) for k, v in present.items()}
        else:
            counts = {k: histogram(v, edges) for k, v in present.items()}
        overlap = {f"{a} vs {b}": histogram_overlap(counts[a], counts[b]) for a, b in combinations(present, 2)}
        out[key] = {
            "edges": edges.tolist(),
            "counts": {k: c.astype(int).tolist() for k, c in counts.items()},
            "overlap": overlap,
        }
    return out
