"""Write docs/results.md, docs/results.json and the ladder plot from the sim-to-real ladder's runs
(experiments/sim2real_ladder.sh).

Per rung it reads RUNS/<rung>/sim2real/sim2real.json (real persons), RUNS/<rung>/eval_c01/metrics.json (the street
set), RUNS/<rung>/metrics.jsonl (training time and samples) and the datasets' manifests; rungs not run yet are left
out. The best rung is the one with the lowest real-photo body phi MAE (the development half: a choice between
finished runs, the only tuning these labels see).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import yaml
from write_results import _num, _pct  # the sim-to-sim page's formatting (this folder is on sys.path)
from write_results import _optional_json as _json

from pedrec.atomic import atomic_write, atomic_write_json
from pedrec.dataset.real_persons import read_phi_labels
from pedrec.eval.metrics import orientation_errors

#: rung -> what it adds to the one below (experiments/sim2real_ladder.sh).
RUNGS: dict[str, str] = {
    "a": "lofted bodies, old scenes (no photos, fixed light, old sensor)",
    "b": "+ Anny bodies with clothes, hair, shoes and bags",
    "c": "+ photo backdrops, photo-textured world, buildings and street furniture",
    "d": "+ randomised sun and sky, full camera effects (the scenes' defaults)",
    "e": "+ photometric augmentation and random erasing in training",
    "f": "+ real 2D data: 116 COCO train persons (coco_train_mini)",
    "f_long": "f's recipe, longer training budget",
    "f_longer": "f_long's weights trained further (a warm restart)",
    "f_longest": "f_longer's weights trained further again",
    "f_leg4": "f_longest's weights trained further (a fourth leg)",
    "f_data2x": "f_leg4's leg on twice the rendered person-frames",
}
#: The paper's SIM-trained model on real photographs (MEBOW val) and on SIM-C01 (body phi).
PAPER_REAL = {"acc22_5": 0.802, "acc45": 0.947, "mae": 16.1}
PAPER_C01 = {"body_phi_acc22_5": 0.787, "body_phi_acc45": 0.965, "body_phi_mae": 16.0, "head_phi_acc22_5": 0.763}
REAL_KEYS = ("real_body_phi_acc22_5", "real_body_phi_acc45", "real_body_phi_mae", "real_body_phi_median",
             "real_body_phi_gross90", "real_body_phi_n", "real_2d_ap", "real_pck02")
STREET_KEYS = ("body_phi_acc22_5", "body_phi_acc45", "body_phi_mae", "head_phi_acc22_5", "head_phi_acc45",
               "head_phi_mae", "mpjpe_mm", "pck_0_2", "n")


def _manifest(path: Path) -> dict | None:
    m = _json(path / "manifest.json")
    if m is None:
        return None
    return {"frames": m["totals"]["frames"], "person_frames": m["totals"]["records"], "seed": m["seeds"]["seed"],
            "scenario": m.get("scenario"), "width": m["render"].get("width"), "height": m["render"].get("height"),
            "gl_renderer": m["render"].get("renderer")}


def init_chain(run: Path) -> list[Path]:
    """The run, then the run its init_checkpoint came from, and so on (the folders whose training its weights hold)."""
    chain: list[Path] = []
    while (run / "metrics.jsonl").is_file() and run.resolve() not in {r.resolve() for r in chain}:
        chain.append(run)
        cfg = yaml.safe_load((run / "config.yaml").read_text()) if (run / "config.yaml").is_file() else None
        if not (cfg or {}).get("init_checkpoint"):
            break
        run = Path(cfg["init_checkpoint"]).parent
    return chain


def training(run: Path) -> tuple[float, int, int]:
    """Seconds, samples and epochs a run's weights were trained for, counting the runs of its init chain."""
    rows = [json.loads(line) for r in init_chain(run) for line in (r / "metrics.jsonl").read_text().splitlines()
            if line.strip()]
    return (sum(float(e.get("seconds", 0.0)) for e in rows), sum(int(e.get("samples", 0)) for e in rows), len(rows))


def rung_result(run: Path) -> dict | None:
    """The figures of one finished rung (None when it has no real-photo score yet)."""
    s2r = _json(run / "sim2real" / "sim2real.json")
    if s2r is None:
        return None
    street = _json(run / "eval_c01" / "metrics.json") or {}
    out = {k: s2r.get(k) for k in REAL_KEYS}
    out["constant_guesses"] = s2r.get("constant_guesses", {})
    out["street"] = {k: street.get(k) for k in STREET_KEYS}
    out["train_seconds"], out["train_samples"], out["train_epochs"] = training(run)
    out["persons"] = s2r.get("persons", [])
    out["street_tables"] = street.get("tables", {})
    return out


def street_phi_errors(run: Path) -> np.ndarray | None:
    """Per-person body phi errors (deg) of a rung on the street set, in the order of its predictions.npz."""
    path = run / "eval_c01" / "predictions.npz"
    if not path.is_file():
        return None
    with np.load(path) as z:
        m = z["gt_has_body_phi"].astype(bool)
        return orientation_errors(z["pred_body"][m, 1], z["gt_body"][m, 1], "phi")


def real_phi_errors(persons: list[dict], labels: dict[str, float]) -> np.ndarray | None:
    """Body phi errors (deg) on the labelled real persons, in the labels' order (None unless all are predicted)."""
    pred = {p["id"]: p["body_phi"] for p in persons}
    if not labels or any(k not in pred for k in labels):
        return None
    return orientation_errors(np.array([pred[k] for k in labels]), np.array(list(labels.values())), "phi")


def paired_difference(
    e0: np.ndarray, e1: np.ndarray, resamples: int = 4000, seed: int = 0
) -> tuple[float, float, float]:
    """Mean of e1 - e0 with a 95 % paired-bootstrap interval (the same persons scored by two models)."""
    d = np.asarray(e1, np.float64) - np.asarray(e0, np.float64)
    idx = np.random.default_rng(seed).integers(0, len(d), size=(resamples, len(d)))
    lo, hi = np.percentile(d[idx].mean(axis=1), [2.5, 97.5])
    return float(d.mean()), float(lo), float(hi)


def paired_cell(e0: np.ndarray | None, e1: np.ndarray | None) -> str:
    """A table cell: the mean change e1 - e0 with its paired 95 % interval and a verdict; "-" where the two runs
    were not scored on the same persons."""
    if e0 is None or e1 is None or len(e0) != len(e1):
        return "-"
    mean, lo, hi = paired_difference(e0, e1)
    verdict = "better" if hi < 0 else "worse" if lo > 0 else "no clear change"
    return f"{mean:+.1f} [{lo:+.1f}, {hi:+.1f}] ({verdict})"


def neighbour_rows(runs: Path, results: dict[str, dict], labels: dict[str, float]) -> list[str]:
    """Markdown rows: each rung against the one below it, body phi MAE change on the street set and real persons."""
    rows, names = [], list(results)
    for r0, r1 in zip(names, names[1:], strict=False):
        cells = [paired_cell(e0, e1) for e0, e1 in (
            (street_phi_errors(runs / r0), street_phi_errors(runs / r1)),
            (real_phi_errors(results[r0]["persons"], labels), real_phi_errors(results[r1]["persons"], labels)))]
        rows.append(f"| {r0} -> {r1} | {cells[0]} | {cells[1]} |")
    return rows


def weak_cases(tables: dict) -> list[str]:
    """Markdown rows of the street set's body/head phi and MPJPE per action and per distance band."""
    rows = []
    for key in ("action", "distance"):
        for r in tables.get(key, []):
            if r.get("n"):
                rows.append(f"| {key} | {r[key]} | {r['n']} | {_pct(r.get('body_phi_acc22_5'))} | "
                            f"{_pct(r.get('body_phi_acc45'))} | {_num(r.get('body_phi_mae'))} | "
                            f"{_pct(r.get('head_phi_acc22_5'))} | {_num(r.get('mpjpe_mm'))} |")
    return rows


def data_section(data: dict[str, dict | None]) -> list[str]:
    """Page lines: the rendered sets a ladder used (scenario, seed, size, frames, person-frames)."""
    lines = ["", "## Data", "", "| set | scenario | seed | size | frames | person-frames |",
             "|---|---|---|---|---|---|"]
    for name, d in data.items():
        if d:
            lines.append(f"| {name} | {d['scenario']} | {d['seed']} | {d['width']}x{d['height']} | {d['frames']} | "
                         f"{d['person_frames']} |")
    return lines


def street_cases_section(best: str, tables: dict) -> list[str]:
    """Page lines: the best rung on the street set per action and distance (none without its tables)."""
    rows = weak_cases(tables)
    if not rows:
        return []
    return ["", f"## The best rung ({best}) on the street set, per action and distance", "",
            "| by | case | persons | body phi Acc(22.5) % | Acc(45) % | MAE deg | head phi Acc(22.5) % | MPJPE mm |",
            "|---|---|---|---|---|---|---|---|", *rows]


def ckpt_size(path: Path) -> str:
    """'last.pt is N MB' (or that it is not on this machine)."""
    return f"last.pt is {path.stat().st_size / 1e6:.0f} MB with its optimiser state" if path.is_file() else \
        "last.pt is not on this machine"


def predict_command(checkpoint: Path, docs: Path, data: Path = Path("out/ladder")) -> str:
    """The `pedrec predict` call that writes the committed predictions on the real persons."""
    return (f"pedrec predict ../shared/data/real_persons/images --checkpoint {checkpoint} "
            f"--boxes ../shared/data/real_persons/persons.json --flip-test --no-draw "
            f"--by-id {docs}/sim2real/real_persons_predictions.json --out {data}/real_persons_predict")


def write_sheet(sheet: Path, path: Path) -> None:
    """A sim2real contact sheet as a JPEG at most 1100 px wide, for the page."""
    import cv2

    img = cv2.imread(str(sheet))
    scale = min(1.0, 1100 / img.shape[1])
    small = cv2.resize(img, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    path.parent.mkdir(exist_ok=True)
    cv2.imwrite(str(path), small, [cv2.IMWRITE_JPEG_QUALITY, 80])


def ladder_plot(results: dict[str, dict], guesses: dict[str, dict], path: Path) -> None:
    """Two panels: real-photo body phi Acc(22.5) / Acc(45) and MAE per rung, with the constant guesses as lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rungs = list(results)
    x = range(len(rungs))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for key, label, marker in (("real_body_phi_acc22_5", "real Acc(22.5)", "o"),
                               ("real_body_phi_acc45", "real Acc(45)", "s")):
        ax1.plot(x, [100 * results[r][key] for r in rungs], marker=marker, label=label)
    ax1.plot(x, [100 * (results[r]["street"]["body_phi_acc22_5"] or 0) for r in rungs], marker="^", ls="--",
             label="street set Acc(22.5)")
    c270 = guesses.get("270")
    if c270:
        ax1.axhline(100 * c270["acc45"], color="grey", ls=":", label="constant 270: Acc(45)")
        ax1.axhline(100 * c270["acc22_5"], color="grey", ls="-.", label="constant 270: Acc(22.5)")
    ax1.axhline(100 * PAPER_REAL["acc45"], color="green", ls=":", lw=1, label="paper on MEBOW: Acc(45)")
    ax1.set_ylabel("body phi accuracy %")
    ax1.set_ylim(0, 100)
    ax2.plot(x, [results[r]["real_body_phi_mae"] for r in rungs], marker="o", color="C3", label="real MAE")
    ax2.plot(x, [results[r]["street"]["body_phi_mae"] or 0 for r in rungs], marker="^", ls="--", color="C4",
             label="street set MAE")
    best = min((g for g in guesses.values()), key=lambda g: g["mae"], default=None)
    if best:
        ax2.axhline(best["mae"], color="grey", ls=":", label="best constant guess MAE")
    ax2b = ax2.twinx()
    ax2b.bar(x, [results[r]["real_body_phi_gross90"] for r in rungs], alpha=0.2, color="C3", width=0.5)
    ax2b.set_ylabel("real persons with error > 90 deg (bars)")
    ax2.set_ylabel("body phi MAE deg")
    ax2.set_ylim(bottom=0)
    ax2b.set_ylim(bottom=0)
    rung_axes((ax1, ax2), rungs)
    save_figure(fig, "The sim-to-real ladder: body orientation on real photographs (development half)", path)


def rung_axes(axes, rungs: list[str]) -> None:
    """One tick per rung, named at a slant, a light grid and a small legend on each panel."""
    for ax in axes:
        ax.set_xticks(list(range(len(rungs))))
        ax.set_xticklabels(rungs, rotation=30, ha="right", rotation_mode="anchor")
        ax.set_xlabel("rung")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")


def save_figure(fig, title: str, path: Path) -> None:
    """Title, lay out and write a figure as PNG atomically (a killed run leaves no half image)."""
    import matplotlib.pyplot as plt

    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=Path, default=Path("runs/ladder"))
    ap.add_argument("--data", type=Path, default=Path("out/ladder"))
    ap.add_argument("--out", type=Path, default=Path("docs"))
    ap.add_argument("--notes", type=Path, default=Path(__file__).with_name("ladder_notes.md"),
                    help="Markdown appended to results.md (the assessment; skipped when missing)")
    ap.add_argument("--labels", type=Path, default=Path("../shared/data/real_persons/body_phi_dev.json"),
                    help="the real persons' development labels, for the paired differences (skipped when missing)")
    ap.add_argument("--script", default="experiments/sim2real_ladder.sh")
    ap.add_argument("--render-seconds", type=float, default=0.0)
    args = ap.parse_args(argv)

    results = {r: res for r in RUNGS if (res := rung_result(args.runs / r)) is not None}
    if not results:
        raise SystemExit(f"no finished rung under {args.runs} (each needs sim2real/sim2real.json)")
    guesses = next(iter(results.values()))["constant_guesses"]
    best = min(results, key=lambda r: results[r]["real_body_phi_mae"])
    sets = sorted(p.name for p in args.data.iterdir() if (p / "manifest.json").is_file()) if args.data.is_dir() else []
    data = {name: _manifest(args.data / name) for name in sets}
    b = results[best]
    summary = {
        "best_rung": best,
        **{k: b[k] for k in REAL_KEYS},
        "street": b["street"],
        "constant_guesses": guesses,
        "ladder": {r: {k: v for k, v in res.items() if k not in ("persons", "constant_guesses", "street_tables")}
                   for r, res in results.items()},
        "rungs": {r: RUNGS[r] for r in results},
        "datasets": data,
        "paper_real_mebow": PAPER_REAL,
        "paper_sim_c01": PAPER_C01,
        "init": "random (nothing can be downloaded on this machine)",
    }
    atomic_write_json(args.out / "results.json", summary)
    ladder_plot(results, guesses, args.out / "images" / "sim2real_ladder.png")

    lines = [
        "# Results: the sim-to-real ladder",
        "",
        f"Produced by `bash {args.script} {' '.join(results)}` (renders, trains, scores and writes this page,"
        " `results.json` and the",
        "plot). Every rung trains PedRecNet (ResNet-18, 128x96 input, allocentric orientation,",
        "configs/sim2real_ladder_cpu.yaml) from **random initialisation** (nothing can be downloaded on this machine,",
        "so no ImageNet or COCO weights), on the same rendered SIM-Circle + SIM-ROM person-frames, for the same number",
        "of training samples; each rung adds one thing to the one below (f_long: f's recipe, trained longer; f_longer:",
        "f_long's weights trained further, f_longest f_longer's and f_leg4 f_longest's; their training column counts",
        "the whole chain; f_data2x is f_leg4's leg on twice the person-frames, the second half from new render seeds).",
        "Real photographs: the 49 persons of the",
        "development half of ../shared/data/real_persons (body phi labelled by eye, about +-20 deg, crop-relative);",
        "they are never trained on and only choose between finished runs. Street set: a SIM-C01-style validation set",
        "in the realistic look (other seeds, bodies, appearances and clips than training).",
        "",
        "![the ladder](images/sim2real_ladder.png)",
        "",
        "## The ladder",
        "",
        "| rung | adds | real body phi Acc(22.5) % | Acc(45) % | MAE deg | errors > 90 deg | real 2D OKS AP | "
        "real PCK@0.2 % | street body phi Acc(22.5) % | street Acc(45) % | street MAE | street head phi "
        "Acc(22.5) % | street MPJPE mm | training |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r, res in results.items():
        s = res["street"]
        lines.append(
            f"| {'**' + r + '**' if r == best else r} | {RUNGS[r]} | {_pct(res['real_body_phi_acc22_5'])} | "
            f"{_pct(res['real_body_phi_acc45'])} | {_num(res['real_body_phi_mae'])} | "
            f"{res['real_body_phi_gross90']} / {res['real_body_phi_n']} | {_num(res['real_2d_ap'], '{:.3f}')} | "
            f"{_pct(res['real_pck02'])} | {_pct(s['body_phi_acc22_5'])} | {_pct(s['body_phi_acc45'])} | "
            f"{_num(s['body_phi_mae'])} | {_pct(s['head_phi_acc22_5'])} | {_num(s['mpjpe_mm'])} | "
            f"{res['train_samples']} samples, {res['train_seconds'] / 60:.0f} min |")
    for c, g in guesses.items():
        name = f"best constant guess ({c[5:]} deg, tuned on the labels)" if c.startswith("best_") else \
            f"constant guess {c} deg"
        lines.append(f"| - | {name} | {_pct(g['acc22_5'])} | {_pct(g['acc45'])} | {_num(g['mae'])} | "
                     f"{g['gross']} / {g['n']} | | | | | | | | |")
    lines.append(f"| - | paper, SIM-trained, on real MEBOW photographs | {_pct(PAPER_REAL['acc22_5'])} | "
                 f"{_pct(PAPER_REAL['acc45'])} | {PAPER_REAL['mae']} | | | | {_pct(PAPER_C01['body_phi_acc22_5'])} | "
                 f"{_pct(PAPER_C01['body_phi_acc45'])} | {PAPER_C01['body_phi_mae']} | "
                 f"{_pct(PAPER_C01['head_phi_acc22_5'])} | | |")
    lines += ["", "Training time is wall time on 2 CPU cores shared with other work (the budget is the sample count).",
              *data_section(data), *street_cases_section(best, b["street_tables"])]
    labels = read_phi_labels(args.labels) if args.labels.is_file() else {}
    if len(results) > 1 and (rows := neighbour_rows(args.runs, results, labels)):
        lines += ["", "## What each rung changes, with its uncertainty", "",
                  "Body phi MAE of each rung minus the rung above it in the table, on the same persons (negative:",
                  "better), with a 95 % paired-bootstrap interval (4000 resamples of the persons). \"no clear",
                  "change\" means the interval holds 0: on 49 real persons a change of a few degrees is noise. The",
                  "interval covers the choice of persons, not the training seed (one run per rung), and treats the",
                  "street set's person-frames as independent (frames of one clip are not), so there it is optimistic;",
                  "the notes below measure what a second training seed does.",
                  "",
                  "| step | street set body phi MAE change, deg | real persons body phi MAE change, deg |",
                  "|---|---|---|", *rows]
    renderer = next((d["gl_renderer"] for d in data.values() if d), "-")
    lines += ["", f"Renderer: {renderer}."]
    sheet = args.runs / best / "sim2real" / "real_persons_orientation.png"
    if sheet.is_file():
        write_sheet(sheet, args.out / "images" / "real_persons_orientation.jpg")
        lines += ["", f"## The best rung ({best}) on the real persons", "",
                  "Predicted body (yellow) and head (magenta) phi of all 104 persons; under each labelled person its "
                  "label and error (red above 90 deg):", "", "![orientation on real persons]"
                  "(images/real_persons_orientation.jpg)"]
    rebuild = " ".join(c.name for c in reversed(init_chain(args.runs / best)) if c.name in RUNGS) or best
    lines += ["", "## Predictions on all 104 real persons", "",
              f"`sim2real/real_persons_predictions.json` holds the best rung's ({best}) body and head phi of every "
              "real person (crop-relative, degrees, with the flip test), made by the ladder script's last step:", "",
              "```", predict_command(args.runs / best / "last.pt", args.out), "```", "",
              f"The checkpoint is not committed: {ckpt_size(args.runs / best / 'last.pt')}, and the weights alone "
              f"of this ResNet-18 PedRecNet are over 50 MB. It is rebuilt by `bash {args.script} {rebuild}` (seed 0 in "
              "every rung, every render seed fixed in the script)."]
    if args.notes.is_file():
        lines += ["", args.notes.read_text().rstrip()]
    atomic_write(args.out / "results.md", "\n".join(lines) + "\n")
    print(f"wrote {args.out / 'results.md'}, {args.out / 'results.json'} and "
          f"{args.out / 'images' / 'sim2real_ladder.png'} (best rung: {best})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
