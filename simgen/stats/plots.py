"""PNG figures of dataset statistics (matplotlib, Agg backend), drawn from the histograms in the stats dict.

Polar phi plots follow the PedRec convention seen from above: 0 deg = facing image-right (east),
90 = facing away from the camera (north), 270 = facing the camera (south).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_path
from pedrec.draw import write_image
from pedrec.skeleton import LIMB_COLORS, LIMBS
from simgen.stats.labels import DatasetLabels

DPI = 90


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | os.PathLike) -> Path:
    """Save a figure as PNG atomically (temporary name, then rename) and close it."""
    plt = _plt()
    path = Path(path)
    try:
        with atomic_path(path, suffix=".tmp.png") as tmp:
            fig.savefig(tmp, format="png", dpi=DPI)
    finally:
        plt.close(fig)
    return path


def _empty(ax, text: str = "no labels") -> None:
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, color="grey")


def _polar_bars(ax, edges: list[float], counts: list[int], label: str | None = None, alpha: float = 0.8) -> None:
    e = np.radians(np.asarray(edges))
    c = np.asarray(counts, dtype=np.float64)
    total = c.sum()
    share = c / total if total else c
    ax.bar(e[:-1], share, width=np.diff(e), align="edge", alpha=alpha, edgecolor="black", linewidth=0.3, label=label)
    ax.set_theta_zero_location("E")
    ax.set_theta_direction(1)
    ax.set_xticks(np.radians([0, 90, 180, 270]))
    ax.set_xticklabels(["0 right", "90 away", "180 left", "270 towards"], fontsize=7)
    ax.tick_params(axis="y", labelsize=6)


def plot_phi_polar(stats: dict, path: str | os.PathLike) -> Path:
    """Polar histograms (share per 10-deg bin) of body and head phi."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, subplot_kw={"projection": "polar"}, figsize=(8, 4))
    for ax, key in zip(axes, ("body_phi", "head_phi"), strict=True):
        h = stats["histograms"][key]
        entropy = stats.get(f"{key}_entropy")
        title = f"{key.replace('_', ' ')} (n={stats[f'{key}_n']}"
        title += f", H={entropy:.3f})" if entropy is not None else ")"
        ax.set_title(title, fontsize=9)
        if sum(h["counts"]):
            _polar_bars(ax, h["edges"], h["counts"])
        else:
            _empty(ax)
    fig.tight_layout()
    return save_figure(fig, path)


def _bars(ax, edges: list[float], counts: list[int], xlabel: str, label: str | None = None, step: bool = False):
    e = np.asarray(edges)
    c = np.asarray(counts, dtype=np.float64)
    if step:
        share = c / c.sum() if c.sum() else c
        ax.stairs(share, e, label=label, linewidth=1.5)
        ax.set_ylabel("share")
    else:
        ax.bar(e[:-1], c, width=np.diff(e), align="edge", edgecolor="black", linewidth=0.3)
        ax.set_ylabel("records")
    ax.set_xlabel(xlabel)


def plot_theta(stats: dict, path: str | os.PathLike) -> Path:
    """Histograms of body and head theta (0 = up, 90 = horizontal, 180 = down)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    for ax, key in zip(axes, ("body_theta", "head_theta"), strict=True):
        h = stats["histograms"][key]
        ax.set_title(f"{key.replace('_', ' ')} (n={stats[f'{key}_n']})", fontsize=9)
        if sum(h["counts"]):
            _bars(ax, h["edges"], h["counts"], "theta [deg]")
        else:
            _empty(ax)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_sizes(stats: dict, path: str | os.PathLike) -> Path:
    """Histograms of b2D (px), b3D (mm) and camera distance d (mm)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(11, 3))
    for ax, key, xlabel in zip(
        axes,
        ("b2d", "b3d", "d"),
        ("b2D box diagonal [px]", "b3D joint-box diagonal [mm]", "distance d [mm]"),
        strict=True,
    ):
        ax.set_title(f"{key} (n={stats[f'{key}_n']})", fontsize=9)
        h = stats["histograms"].get(key)
        if h and sum(h["counts"]):
            _bars(ax, h["edges"], h["counts"], xlabel)
        else:
            _empty(ax)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_joints(stats: dict, path: str | os.PathLike) -> Path:
    """Per-joint visible / occluded / self-occluded / out-of-frame rates over supported joints."""
    plt = _plt()
    j = stats["joints"]
    names = j["names"]
    series = [(k, j[k]) for k in ("visible_rate", "occluded_rate", "self_occluded_rate", "out_of_frame_rate") if j[k]]
    fig, ax = plt.subplots(figsize=(11, 3.5))
    x = np.arange(len(names))
    width = 0.8 / max(len(series), 1)
    for i, (key, rates) in enumerate(series):
        values = np.array([np.nan if r is None else r for r in rates], dtype=np.float64)
        ax.bar(x + i * width, np.nan_to_num(values), width=width, label=key.replace("_rate", "").replace("_", " "))
    if not any(j["supported"]):
        _empty(ax, "no visibility labels")
    ax.set_xticks(x + 0.4 - width / 2)
    ax.set_xticklabels(names, rotation=70, fontsize=7)
    ax.set_ylim(0, 1)
    ax.set_ylabel("share of supported")
    ax.legend(fontsize=7, ncol=4, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_actions(stats: dict, path: str | os.PathLike) -> Path:
    """Bar chart of records per action label."""
    plt = _plt()
    actions = stats["actions"]
    fig, ax = plt.subplots(figsize=(max(4, 0.5 * len(actions) + 2), 3))
    if actions:
        names = list(actions)
        ax.bar(np.arange(len(names)), [actions[a] for a in names])
        ax.set_xticks(np.arange(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=7)
        ax.set_ylabel("records")
    else:
        _empty(ax, "no action labels")
    ax.set_title("actions", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_body_height(stats: dict, path: str | os.PathLike) -> Path:
    """Histogram of the standing body height (mm)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 3))
    h = stats["histograms"].get("body_height")
    if h and sum(h["counts"]):
        _bars(ax, h["edges"], h["counts"], "body height [mm]")
    else:
        _empty(ax, "no body heights")
    ax.set_title(f"body height (n={stats['body_height_n']})", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


# --- thumbnails -------------------------------------------------------------------------------


def _crop_with_skeleton(image: np.ndarray, joints: np.ndarray, valid: np.ndarray, bbox: np.ndarray, size: int):
    """A square `size` crop around the box (x1.25, padded) with the valid limbs and joints drawn."""
    import cv2

    x, y, w, h = (float(v) for v in bbox)
    if not (np.isfinite([x, y, w, h]).all() and w > 0 and h > 0):
        x, y, w, h = 0.0, 0.0, float(image.shape[1]), float(image.shape[0])
    side = 1.25 * max(w, h)
    cx, cy = x + w / 2, y + h / 2
    scale = size / side
    # affine map image -> thumbnail, so drawing happens in thumbnail pixels (lines stay crisp)
    m = np.array([[scale, 0.0, size / 2 - scale * cx], [0.0, scale, size / 2 - scale * cy]])
    out = cv2.warpAffine(image, m, (size, size), flags=cv2.INTER_AREA, borderValue=(0, 0, 0))
    pts = np.asarray(joints, dtype=np.float64)[:, :2] * scale + m[:, 2]
    ok = np.asarray(valid, dtype=bool) & np.isfinite(pts).all(axis=1)
    for (a, b), color in zip(LIMBS, LIMB_COLORS, strict=True):
        if ok[a] and ok[b]:
            pa = tuple(int(round(v)) for v in pts[a])
            pb = tuple(int(round(v)) for v in pts[b])
            cv2.line(out, pa, pb, tuple(int(c) for c in color), 2, cv2.LINE_AA)
    for p, good in zip(pts, ok, strict=True):
        if good:
            cv2.circle(out, (int(round(p[0])), int(round(p[1]))), 2, (255, 255, 255), -1, cv2.LINE_AA)
    return out


def thumbnail_grid(
    labels: DatasetLabels, path: str | os.PathLike, count: int = 16, seed: int = 0, size: int = 128, cols: int = 4
) -> tuple[Path, int] | None:
    """A grid of `count` random records (seeded) with skeleton overlays; returns (path, shown) or None.

    Records whose image cannot be read (missing file) are skipped and replaced by the next candidate.
    """
    if labels.thumbnail is None or count <= 0 or labels.n == 0:
        return None
    rng = np.random.default_rng(seed)
    order = rng.permutation(labels.n)
    tiles = []
    for i in order[: count * 3]:
        try:
            image, joints, valid, bbox = labels.thumbnail(int(i))
        except (FileNotFoundError, ValueError):
            continue
        tiles.append(_crop_with_skeleton(image, joints, valid, bbox, size))
        if len(tiles) == count:
            break
    if not tiles:
        return None
    cols = min(cols, len(tiles))
    rows = int(np.ceil(len(tiles) / cols))
    grid = np.zeros((rows * size, cols * size, 3), np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, cols)
        grid[r * size : (r + 1) * size, c * size : (c + 1) * size] = tile
    write_image(str(path), grid)
    return Path(path), len(tiles)


# --- comparison -------------------------------------------------------------------------------


def plot_compare_quantity(key: str, entry: dict, path: str | os.PathLike) -> Path:
    """Overlaid normalised histograms of one quantity for every dataset that has it."""
    plt = _plt()
    if key.endswith("phi"):
        fig, ax = plt.subplots(subplot_kw={"projection": "polar"}, figsize=(5, 5))
        for name, counts in entry["counts"].items():
            _polar_bars(ax, entry["edges"], counts, label=name, alpha=0.45)
    else:
        fig, ax = plt.subplots(figsize=(6, 3.5))
        unit = {"b2d": "px", "box_h": "px", "b3d": "mm", "d": "mm", "body_height": "mm"}.get(key, "deg")
        for name, counts in entry["counts"].items():
            _bars(ax, entry["edges"], counts, f"{key} [{unit}]", label=name, step=True)
    ax.set_title(key, fontsize=9)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return save_figure(fig, path)


def plot_box_heights(heights: dict[str, np.ndarray], path: str | os.PathLike) -> Path:
    """The person-box heights of each dataset side by side (log scale): a violin per dataset with its 10th, 50th
    and 90th percentile marked and written beside it."""
    plt = _plt()
    named = {k: np.asarray(v, np.float64)[np.isfinite(v) & (np.asarray(v) > 0)] for k, v in heights.items()
             if v is not None}
    named = {k: v for k, v in named.items() if v.size}
    fig, ax = plt.subplots(figsize=(max(4.0, 1.6 * len(named) + 1.5), 4.0))
    if not named:
        _empty(ax, "no person boxes")
        return save_figure(fig, path)
    names = list(named)
    logs = [np.log10(named[k]) for k in names]
    parts = ax.violinplot(logs, showextrema=False, widths=0.8)
    for body in parts["bodies"]:
        body.set_alpha(0.45)
    for i, k in enumerate(names, start=1):
        p10, p50, p90 = np.percentile(named[k], [10, 50, 90])
        ax.vlines(i, np.log10(p10), np.log10(p90), color="k", lw=2)
        ax.plot([i], [np.log10(p50)], "o", color="white", mec="k", ms=6)
        ax.text(i + 0.12, np.log10(p50), f"{p50:.0f} px\n({p10:.0f}-{p90:.0f})\nn={named[k].size}", fontsize=7,
                va="center")
    ticks = [v for v in (10, 20, 50, 100, 200, 500, 1000, 2000) if
             min(x.min() for x in logs) - 0.3 <= np.log10(v) <= max(x.max() for x in logs) + 0.3]
    ax.set_yticks(np.log10(ticks))
    ax.set_yticklabels([str(t) for t in ticks])
    ax.set_xticks(range(1, len(names) + 1))
    ax.set_xticklabels(names, rotation=20, ha="right", fontsize=7)
    ax.set_ylabel("person box height [px] (log)")
    ax.set_title("person box heights: median (10-90 %)", fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def plot_overlap(comparison: dict, names: list[str], path: str | os.PathLike) -> Path:
    """Pairwise histogram-overlap matrices, one panel per compared quantity."""
    plt = _plt()
    keys = list(comparison)
    cols = min(4, max(len(keys), 1))
    rows = int(np.ceil(max(len(keys), 1) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.0 * rows), squeeze=False)
    for ax in axes.ravel()[len(keys) :]:
        ax.axis("off")
    index = {n: i for i, n in enumerate(names)}
    for ax, key in zip(axes.ravel(), keys, strict=False):
        mat = np.full((len(names), len(names)), np.nan)
        for n in comparison[key]["counts"]:
            mat[index[n], index[n]] = 1.0
        for pair, value in comparison[key]["overlap"].items():
            a, b = pair.split(" vs ")
            if value is not None:
                mat[index[a], index[b]] = mat[index[b], index[a]] = value
        ax.imshow(mat, vmin=0, vmax=1, cmap="viridis")
        for (r, c), v in np.ndenumerate(mat):
            if np.isfinite(v):
                ax.text(c, r, f"{v:.2f}", ha="center", va="center", fontsize=7, color="white" if v < 0.6 else "black")
        ax.set_xticks(range(len(names)))
        ax.set_yticks(range(len(names)))
        ax.set_xticklabels(names, rotation=45, ha="right", fontsize=6)
        ax.set_yticklabels(names, fontsize=6)
        ax.set_title(f"{key} overlap", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)
