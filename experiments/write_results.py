"""Write results.md and results.json (docs/v2/ for the second recipe) from a finished sim-to-sim run
(experiments/sim_to_sim*.sh).

Reads the validation metrics (RUN/eval_c01/metrics.json), the sim-to-real check (sim2real.json, when run), the
datasets' manifests and the training protocol, and lays our numbers beside the paper's.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import yaml

from pedrec.atomic import atomic_write, atomic_write_json

#: The paper's SIM-trained numbers on SIM-C01 (../shared/reference/pedrec-reference.md).
PAPER = {
    "body_phi_acc22_5": 0.787,
    "body_phi_acc45": 0.965,
    "body_phi_mae": 16.0,
    "head_phi_acc22_5": 0.763,
    "head_phi_acc45": 0.948,
    "head_phi_mae": 17.4,
    "mpjpe_mm": 91.8,  # the released model on SIM-C01, 26 joints
}
KEYS = ["mpjpe_mm", "pmpjpe_mm", "body_phi_acc22_5", "body_phi_acc45", "body_phi_mae", "head_phi_acc22_5",
        "head_phi_acc45", "head_phi_mae", "body_theta_mae", "head_theta_mae", "pck_0_2", "visibility_acc", "coco_ap"]


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def _num(v: float | None, fmt: str = "{:.1f}") -> str:
    return "-" if v is None else fmt.format(v)


def _optional_json(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.is_file() else None


def _manifest(path: Path) -> dict:
    m = json.loads((path / "manifest.json").read_text())
    return {"frames": m["totals"]["frames"], "person_frames": m["totals"]["records"], "seed": m["seeds"]["seed"],
            "scenario": m.get("scenario"), "gl_renderer": m["render"].get("renderer"),
            "width": m["render"].get("width"), "height": m["render"].get("height")}


def _row(label: str, m: dict) -> str:
    return (f"| {label} | {_pct(m.get('body_phi_acc22_5'))} | {_pct(m.get('body_phi_acc45'))} | "
            f"{_num(m.get('body_phi_mae'))} | {_pct(m.get('head_phi_acc22_5'))} | {_pct(m.get('head_phi_acc45'))} | "
            f"{_num(m.get('head_phi_mae'))} | {_num(m.get('mpjpe_mm'))} |")


def _run_config(run: Path) -> dict:
    """A run's resolved training config (config.yaml), {} when it has none."""
    path = run / "config.yaml"
    return (yaml.safe_load(path.read_text()) or {}) if path.is_file() else {}


def _config_name(run: Path) -> str:
    return str(_run_config(run).get("name", "sim_to_sim_cpu"))


def _train_sets(run: Path) -> list[str]:
    """Folder names of the training sets of a run."""
    return [Path(d["path"]).name for d in _run_config(run).get("data", {}).get("train", [])]


def _orientation_frame(run: Path) -> str:
    """model.orientation_frame of a run's config.yaml; a config written before it moved there is read as a
    checkpoint holding it is (``pedrec.nn.checkpoint.legacy_orientation_frame``)."""
    from pedrec.nn.checkpoint import legacy_orientation_frame  # torch: only where a run's frame is asked for

    cfg = _run_config(run)
    return str((cfg.get("model") or {}).get("orientation_frame") or legacy_orientation_frame({"config": cfg}))


def _table(rows: list[dict], key: str) -> list[str]:
    lines = [f"| {key} | n | body phi Acc(22.5) % | body phi Acc(45) % | body phi MAE | head phi Acc(22.5) % | "
             "head phi MAE | MPJPE mm | PCK@0.2 % |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[key]} | {r['n']} | {_pct(r.get('body_phi_acc22_5'))} | {_pct(r.get('body_phi_acc45'))} | "
                     f"{_num(r.get('body_phi_mae'))} | {_pct(r.get('head_phi_acc22_5'))} | "
                     f"{_num(r.get('head_phi_mae'))} | {_num(r.get('mpjpe_mm'))} | {_pct(r.get('pck_0_2'))} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--run", required=True, type=Path)
    ap.add_argument("--data", required=True, type=Path)
    ap.add_argument("--also-trained", type=Path, action="append", default=[],
                    help="earlier runs this one continued from (their epochs count towards the training time)")
    ap.add_argument("--render-seconds", type=float, default=0.0)
    ap.add_argument("--train-seconds", type=float, default=0.0)
    ap.add_argument("--out", type=Path, default=Path("docs"))
    ap.add_argument("--notes", type=Path, default=Path(__file__).with_name("results_notes.md"),
                    help="Markdown appended to results.md (the run's assessment; skipped when missing)")
    ap.add_argument("--script", default="experiments/sim_to_sim.sh", help="the script that produced the run")
    args = ap.parse_args(argv)

    metrics = json.loads((args.run / "eval_c01" / "metrics.json").read_text())
    hd = _optional_json(args.run / "eval_c01_1080" / "metrics.json")  # the validation scenes at 1080 rows
    fresh = _optional_json(args.run / "eval_circle_fresh" / "metrics.json")  # unseen training-distribution renders
    epochs = [json.loads(line) for run in [*args.also_trained, args.run]
              for line in (run / "metrics.jsonl").read_text().splitlines() if line.strip()]
    if epochs:  # the run's own epoch timings (survive a resumed script)
        args.train_seconds = sum(float(e.get("seconds", 0.0)) for e in epochs)
    frames = [_orientation_frame(run) for run in [*args.also_trained, args.run]]
    s2r = _optional_json(args.run / "eval_c01" / "sim2real.json") or {}
    runs = [*args.also_trained, args.run]
    names = list(dict.fromkeys(n for run in runs for n in _train_sets(run)))  # in order, once each
    names += ["c01_val"] + (["c01_val_1080"] if hd is not None else []) + (["circle_fresh"] if fresh else [])
    data = {name: _manifest(args.data / name) for name in names if (args.data / name).is_dir()}
    results = {k: metrics.get(k) for k in KEYS}
    results.update({
        "real_2d_ap": s2r.get("real_2d_ap"),
        "real_pck02": s2r.get("real_pck02"),
        "validation_n": metrics.get("n"),
        "flip_test": metrics.get("flip_test"),
        "datasets": data,
        "render_seconds": args.render_seconds,
        "train_seconds": args.train_seconds,
        "train_epochs": len(epochs),
        "train_samples": sum(int(e.get("samples", 0)) for e in epochs),
        "train_budget": "2 CPU cores (x86_64, shared), no GPU",
        "cycle_orientation_frames": frames,
        "paper": PAPER,
        "tables": metrics.get("tables", {}),
    })
    if hd is not None:
        results["validation_1080"] = {**{k: hd.get(k) for k in KEYS}, "validation_n": hd.get("n"),
                                      "tables": hd.get("tables", {})}
    if fresh is not None:
        results["training_distribution"] = {**{k: fresh.get(k) for k in KEYS}, "validation_n": fresh.get("n")}
    atomic_write_json(args.out / "results.json", results)

    r = results
    lines = [
        "# Results: sim-to-sim and sim-to-real",
        "",
        f"Produced by `bash {args.script}` (renders, trains, evaluates and writes this page and",
        "`results.json`). Training data: SIM-ROM and SIM-Circle renders; validation: a SIM-C01-style street set",
        "rendered with other seeds, other body and appearance seed ranges and other motion clips.",
        "",
        "## Data",
        "",
        "| set | scenario | seed | size | frames | person-frames |",
        "|---|---|---|---|---|---|",
    ]
    for name, d in data.items():
        lines.append(f"| {name} | {d['scenario']} | {d['seed']} | {d['width']}x{d['height']} | {d['frames']} | "
                     f"{d['person_frames']} |")
    lines += [
        "",
        f"Rendering took {args.render_seconds / 60:.1f} min and training {args.train_seconds / 60:.1f} min "
        f"({r['train_epochs']} epochs, {r['train_samples']} samples, in {1 + len(args.also_trained)} 1cycle "
        f"cycle(s)) on "
        f"{r['train_budget']}; renderer: {next(iter(data.values()))['gl_renderer'] if data else '-'}.",
        "Model: PedRecNet with a ResNet-18 backbone, 128x96 input, bins cross-entropy orientation loss, bf16 "
        f"(configs/{_config_name(args.run)}.yaml); flip test: {'on' if r['flip_test'] else 'off'}; "
        f"orientation frame per cycle: {', '.join(frames)}.",
        "",
        "## SIM-C01-style validation, beside the paper",
        "",
        "| | body phi Acc(22.5) % | body phi Acc(45) % | body phi MAE | head phi Acc(22.5) % | head phi Acc(45) % | "
        "head phi MAE | MPJPE mm (26 joints) |",
        "|---|---|---|---|---|---|---|---|",
        f"| paper (SIM-trained, SIM-C01 val; MPJPE: released model) | {_pct(PAPER['body_phi_acc22_5'])} | "
        f"{_pct(PAPER['body_phi_acc45'])} | {PAPER['body_phi_mae']} | {_pct(PAPER['head_phi_acc22_5'])} | "
        f"{_pct(PAPER['head_phi_acc45'])} | {PAPER['head_phi_mae']} | {PAPER['mpjpe_mm']} |",
        _row(f"ours, {data.get('c01_val', {}).get('height', 360)} rows (n = {r['validation_n']})", r),
        *([_row(f"ours, the same scenes at 1440x1080 (n = {hd.get('n')})", hd)] if hd is not None else []),
        *([_row(f"ours on fresh SIM-Circle renders: the training distribution, unseen seed (n = {fresh.get('n')})",
                fresh)] if fresh is not None else []),
        "",
        f"P-MPJPE {_num(r['pmpjpe_mm'])} mm; body theta MAE {_num(r['body_theta_mae'])} deg, head theta MAE "
        f"{_num(r['head_theta_mae'])} deg; PCK@0.2 {_pct(r['pck_0_2'])} %; visibility accuracy "
        f"{_pct(r['visibility_acc'])} %.",
        "",
        "### Per distance band",
        "",
        *_table(r["tables"].get("distance", []), "distance"),
        "",
        "### Per action",
        "",
        *_table(r["tables"].get("action", []), "action"),
        "",
        *([
            "### The same validation scenes at 1440x1080, per distance band",
            "",
            "The paper rendered at 1920x1080; with 1080 rows a person is three times as tall in pixels as at 360 "
            "rows (same field of view), as in the paper's data. Same seed, so the same scenes, people and poses; more "
            "of the far people pass the minimum-size filter at 1080 rows, hence the larger n.",
            "",
            *_table(hd.get("tables", {}).get("distance", []), "distance"),
            "",
        ] if hd is not None else []),
        "## Sim-to-real (2D pose on real photographs)",
        "",
        "The model trained on simulation only, on the real persons with COCO-17 keypoints in ../shared/data "
        "(coco_sample + real_persons):",
        "",
        "| | OKS AP | PCK@0.2 % |",
        "|---|---|---|",
        f"| sim only | {_num(r['real_2d_ap'], '{:.3f}')} | {_pct(r['real_pck02'])} |",
        "",
        "A model that also mixes in real 2D data needs COCO train2017 (not on this machine: the only real 2D "
        "labels here are the evaluation persons themselves, which must not be trained on). With COCO on disk, add "
        f"`{{kind: coco, path: ..., images: ...}}` to `data.train` in configs/{_config_name(args.run)}.yaml and rerun.",
        "",
        "Predicted body (long) and head (short) orientation arrows on all 104 real persons, for a person to judge: "
        f"`{args.run}/eval_c01/real_persons_orientation.png`.",
    ]
    sheet = args.run / "eval_c01" / "real_persons_orientation.png"
    if sheet.is_file():  # a small copy for the docs; the full-size sheet stays in the run folder
        import cv2

        img = cv2.imread(str(sheet))
        scale = min(1.0, 1100 / img.shape[1])
        small = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
        (args.out / "images").mkdir(exist_ok=True)
        cv2.imwrite(str(args.out / "images" / "real_persons_orientation.jpg"), small, [cv2.IMWRITE_JPEG_QUALITY, 80])
        lines.append("")
        lines.append("![orientation arrows on real persons](images/real_persons_orientation.jpg)")
    notes = args.notes
    if notes.is_file():  # the run's assessment, kept beside the script so a rerun keeps it
        lines += ["", notes.read_text().rstrip()]
    atomic_write(args.out / "results.md", "\n".join(lines) + "\n")
    print(f"wrote {args.out / 'results.md'} and {args.out / 'results.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
