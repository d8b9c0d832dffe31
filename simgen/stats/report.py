"""`simgen stats` output: DIR/stats.json (every number), DIR/report.md and DIR/report.html, DIR/plots/*.png.

The report is built once as a list of blocks and rendered twice: Markdown (PNG links relative to DIR)
and self-contained HTML (PNGs embedded as base64 data URIs).
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import time
from collections.abc import Sequence
from pathlib import Path

from pedrec.atomic import atomic_dir, atomic_write, check_output_dir
from simgen.stats import plots
from simgen.stats.compute import SCALARS, compare, dataset_stats
from simgen.stats.labels import DatasetLabels, OpenOptions, open_labels

SCHEMA = "simgen-stats/1"

DEFINITIONS: dict[str, str] = {
    "n": "number of person records (person-frames) in the dataset",
    "b2d": "2D box size: diagonal sqrt(w^2 + h^2) of the person box in px (PedRec: persons/bbox, the visible "
    "box; COCO: the annotation box clipped to the image)",
    "box_h": "2D box height: the height of the person box in px (the same box as b2d); the report also gives its "
    "10th, 50th and 90th percentile (box_h_p10, _p50, _p90)",
    "b3d": "3D box size: diagonal of the axis-aligned bounding box of the labelled 3D joints in mm "
    "(records with at least 2 labelled 3D joints)",
    "d": "camera distance: Euclidean distance from the camera centre to the hip_center, |env_position|, in mm",
    "std": "population standard deviation (ddof = 0) over the records that have the quantity",
    "phi_entropy": "normalised Shannon entropy of the 36-bin (10 deg) phi histogram, H / log(36); "
    "1.0 = uniform, 0.0 = a single bin",
    "joint_rates": "per joint, share of the records whose joint has a visibility label (is supported): "
    "visible, occluded (by another object; real data: labelled but not visible), self-occluded, out of "
    "frame. The flags are not exclusive.",
    "overlap": "histogram overlap sum_i min(p_i, q_i) of two normalised histograms on shared bins "
    "(1 = identical, 0 = disjoint)",
}

Block = tuple


def slug(name: str) -> str:
    """A file-name-safe version of a dataset name."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "dataset"


def _unique_names(datasets: list[DatasetLabels]) -> None:
    seen: dict[str, int] = {}
    for d in datasets:
        base = d.name
        if base in seen:
            seen[base] += 1
            d.name = f"{base}_{seen[base]}"
        else:
            seen[base] = 1


def _num(value: float | int | None, digits: int = 0) -> str:
    if value is None:
        return "-"
    if isinstance(value, int):
        return f"{value:,}"
    return f"{value:,.{digits}f}"


def paper_table(all_stats: list[dict]) -> tuple[list[dict], list[str]]:
    """The paper's statistics table: a row per quantity, a column per dataset ('mean / std / min / max')."""
    columns = ["quantity"] + [s["name"] for s in all_stats]
    rows: list[dict] = [{"quantity": "n", **{s["name"]: _num(s["n"]) for s in all_stats}}]
    for key, unit in SCALARS.items():
        row = {"quantity": f"{key} [{unit}] mean / std / min / max"}
        for s in all_stats:
            vals = [s[f"{key}_{k}"] for k in ("mean", "std", "min", "max")]
            row[s["name"]] = " / ".join(_num(v) for v in vals) if vals[0] is not None else "-"
        rows.append(row)
    rows.append({"quantity": "box_h [px] p10 / median / p90",
                 **{s["name"]: " / ".join(_num(s.get(f"box_h_p{q}")) for q in (10, 50, 90)) for s in all_stats}})
    for key in ("body_phi_entropy", "head_phi_entropy"):
        rows.append({"quantity": key, **{s["name"]: _num(s[key], 3) for s in all_stats}})
    return rows, columns


def _joint_rows(stats: dict) -> tuple[list[dict], list[str]]:
    j = stats["joints"]
    keys = [k for k in ("visible_rate", "occluded_rate", "self_occluded_rate", "out_of_frame_rate") if j[k]]
    rows = []
    for i, name in enumerate(j["names"]):
        row = {"joint": name, "supported": _num(j["supported"][i])}
        for k in keys:
            row[k.replace("_rate", "")] = _num(j[k][i], 3)
        rows.append(row)
    return rows, ["joint", "supported"] + [k.replace("_rate", "") for k in keys]


def build_blocks(
    all_stats: list[dict], comparison: dict, figures: dict[str, list[tuple[str, str]]], compare_figs: list
) -> list[Block]:
    """The report as blocks: ('h1'|'h2'|'h3'|'p', text), ('table', rows, columns), ('img', rel, caption)."""
    blocks: list[Block] = [("h1", "Dataset statistics")]
    blocks.append(("p", "Datasets: " + ", ".join(f"{s['name']} ({s['kind']}, {s['source']})" for s in all_stats)))
    blocks.append(("h2", "Statistics table"))
    rows, columns = paper_table(all_stats)
    blocks.append(("table", rows, columns))
    blocks.append(("h2", "Definitions"))
    for key, text in DEFINITIONS.items():
        blocks.append(("p", f"{key}: {text}"))
    for s in all_stats:
        blocks.append(("h2", f"Dataset {s['name']}"))
        counts = ", ".join(f"{k} {s[f'{k}_n']:,}" for k in ("body_phi", "head_phi", "body_theta", "head_theta"))
        blocks.append(("p", f"{s['n']:,} records; labelled orientations: {counts}."))
        if s["body_height_mean"] is not None:
            blocks.append(
                (
                    "p",
                    "body height [mm] mean / std / min / max: "
                    + " / ".join(_num(s[f"body_height_{k}"]) for k in ("mean", "std", "min", "max")),
                )
            )
        if s["actions"]:
            act_rows = [{"action": a, "records": _num(c)} for a, c in s["actions"].items()]
            blocks.append(("table", act_rows, ["action", "records"]))
        for rel, caption in figures.get(s["name"], []):
            blocks.append(("img", rel, caption))
        jrows, jcols = _joint_rows(s)
        if any(s["joints"]["supported"]):
            blocks.append(("h3", "Joint visibility and occlusion rates"))
            blocks.append(("table", jrows, jcols))
    if comparison or compare_figs:
        blocks.append(("h2", "Comparison" if comparison else "Person sizes"))
    if comparison:
        rows = []
        for key, entry in comparison.items():
            for pair, value in entry["overlap"].items():
                rows.append({"quantity": key, "pair": pair, "histogram overlap": _num(value, 3)})
        blocks.append(("table", rows, ["quantity", "pair", "histogram overlap"]))
    for rel, caption in compare_figs:
        blocks.append(("img", rel, caption))
    return blocks


def render_markdown(blocks: list[Block]) -> str:
    out: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind in ("h1", "h2", "h3"):
            out.append("#" * int(kind[1]) + " " + b[1] + "\n")
        elif kind == "p":
            out.append(b[1] + "\n")
        elif kind == "table":
            rows, columns = b[1], b[2]
            lines = ["| " + " | ".join(columns) + " |", "|" + "|".join("---" for _ in columns) + "|"]
            lines += ["| " + " | ".join(str(r.get(c, "-")) for c in columns) + " |" for r in rows]
            out.append("\n".join(lines) + "\n")
        elif kind == "img":
            out.append(f"![{b[2]}]({b[1]})\n")
    return "\n".join(out)


def render_html(blocks: list[Block], root: Path) -> str:
    esc = html.escape
    body: list[str] = []
    for b in blocks:
        kind = b[0]
        if kind in ("h1", "h2", "h3"):
            body.append(f"<{kind}>{esc(b[1])}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{esc(b[1])}</p>")
        elif kind == "table":
            rows, columns = b[1], b[2]
            head = "".join(f"<th>{esc(c)}</th>" for c in columns)
            trs = "".join(
                "<tr>" + "".join(f"<td>{esc(str(r.get(c, '-')))}</td>" for c in columns) + "</tr>" for r in rows
            )
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{trs}</tbody></table>")
        elif kind == "img":
            data = base64.b64encode((root / b[1]).read_bytes()).decode("ascii")
            body.append(
                f'<figure><img alt="{esc(b[2])}" src="data:image/png;base64,{data}">'
                f"<figcaption>{esc(b[2])}</figcaption></figure>"
            )
    style = (
        "body{font-family:sans-serif;max-width:1200px;margin:2em auto}table{border-collapse:collapse;"
        "margin:1em 0}td,th{border:1px solid #bbb;padding:2px 8px;font-size:13px}img{max-width:100%}"
    )
    return (
        '<!DOCTYPE html>\n<html><head><meta charset="utf-8"><title>Dataset statistics</title>'
        f"<style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )


def dataset_figures(labels: DatasetLabels, stats: dict, plot_dir: Path, thumbnails: int, seed: int):
    """Draw one dataset's figures; returns [(path relative to the report, caption)]."""
    s = slug(labels.name)
    figs: list[tuple[str, str]] = []

    def add(fn, suffix: str, caption: str) -> None:
        fn(stats, plot_dir / f"{s}_{suffix}.png")
        figs.append((f"plots/{s}_{suffix}.png", f"{labels.name}: {caption}"))

    if stats["body_phi_n"] or stats["head_phi_n"]:
        add(plots.plot_phi_polar, "phi_polar", "body and head phi (polar histogram, top view; camera at the bottom)")
    if stats["body_theta_n"] or stats["head_theta_n"]:
        add(plots.plot_theta, "theta", "body and head theta")
    add(plots.plot_sizes, "sizes", "b2D, b3D and camera distance d")
    if any(stats["joints"]["supported"]):
        add(plots.plot_joints, "joints", "joint visibility and occlusion rates")
    if stats["actions"]:
        add(plots.plot_actions, "actions", "action distribution")
    if stats["body_height_n"]:
        add(plots.plot_body_height, "body_height", "body height distribution")
    grid = plots.thumbnail_grid(labels, plot_dir / f"{s}_thumbnails.png", count=thumbnails, seed=seed)
    if grid is not None:
        figs.append((f"plots/{s}_thumbnails.png", f"{labels.name}: {grid[1]} random samples with skeletons"))
    return figs


def write_report(
    datasets: Sequence[DatasetLabels], out_dir: str | os.PathLike, *, thumbnails: int = 16, seed: int = 0
) -> dict:
    """Compute statistics of the datasets and write stats.json, report.md, report.html and plots/ to `out_dir`."""
    datasets = list(datasets)
    if not datasets:
        raise ValueError("no datasets given")
    _unique_names(datasets)
    with atomic_dir(out_dir) as work:  # the folder appears, complete, only when everything is written
        return _write_report(datasets, work, thumbnails, seed)


def _write_report(datasets: list[DatasetLabels], out: Path, thumbnails: int, seed: int) -> dict:
    plot_dir = out / "plots"
    plot_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    all_stats = [dataset_stats(d) for d in datasets]
    comparison = compare(datasets) if len(datasets) >= 2 else {}
    t_stats = time.perf_counter() - t0
    figures = {
        d.name: dataset_figures(d, s, plot_dir, thumbnails, seed) for d, s in zip(datasets, all_stats, strict=True)
    }
    compare_figs: list[tuple[str, str]] = []
    heights = {d.name: d.box_h for d in datasets if d.box_h is not None and (d.box_h > 0).any()}
    if heights:
        plots.plot_box_heights(heights, plot_dir / "box_heights.png")
        compare_figs.append(("plots/box_heights.png", "person box heights side by side (median, 10-90 %)"))
    if comparison:
        for key, entry in comparison.items():
            plots.plot_compare_quantity(key, entry, plot_dir / f"compare_{key}.png")
            compare_figs.append((f"plots/compare_{key}.png", f"{key}: overlaid normalised histograms"))
        plots.plot_overlap(comparison, [d.name for d in datasets], plot_dir / "compare_overlap.png")
        compare_figs.append(("plots/compare_overlap.png", "pairwise histogram overlap per quantity"))
    result = {
        "schema": SCHEMA,
        "definitions": DEFINITIONS,
        "datasets": {s["name"]: s for s in all_stats},
        "comparison": comparison,
        "figures": {name: [rel for rel, _ in figs] for name, figs in figures.items()}
        | ({"comparison": [rel for rel, _ in compare_figs]} if compare_figs else {}),
        "seed": seed,
        "timing_s": {"statistics": round(t_stats, 4), "total": round(time.perf_counter() - t0, 4)},
    }
    blocks = build_blocks(all_stats, comparison, figures, compare_figs)
    atomic_write(out / "stats.json", json.dumps(result, indent=1) + "\n")
    atomic_write(out / "report.md", render_markdown(blocks))
    atomic_write(out / "report.html", render_html(blocks, out))
    return result


def run_stats(
    specs: Sequence[str],
    out_dir: str | os.PathLike,
    *,
    thumbnails: int = 16,
    seed: int = 0,
    options: OpenOptions | None = None,
) -> dict:
    """Open each dataset spec ('[NAME=][KIND:]PATH') and write the report to `out_dir`."""
    check_output_dir(out_dir, "statistics folder")  # before any work
    datasets = [open_labels(s, options) for s in specs]
    return write_report(datasets, out_dir, thumbnails=thumbnails, seed=seed)
