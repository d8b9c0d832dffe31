"""Write docs/results.md, docs/results.json and the ladder plot from the prior ladder's runs
(experiments/prior_ladder.sh).

Per rung it reads RUNS/<rung>/sim2real/sim2real.json (real persons, flip test), RUNS/<rung>/sim2real_noflip/ (the
same without it), RUNS/<rung>/eval_c01/metrics.json (the street set) and RUNS/<rung>/metrics.jsonl (training);
rungs not run yet are left out. RUNS/blazepose_readout holds the off-the-shelf BlazePose row. The random-init
ladder's best rung is the anchor row (read from its results.json). The best rung is the trained one with the lowest
real-photo body phi MAE (the development half: a choice between finished runs, the only tuning these labels see).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from write_ladder import (  # the random-init ladder's readers (this folder is on sys.path)
    PAPER_C01,
    PAPER_REAL,
    _manifest,
    ckpt_size,
    data_section,
    init_chain,
    paired_cell,
    predict_command,
    real_phi_errors,
    rung_axes,
    rung_result,
    save_figure,
    street_cases_section,
    street_phi_errors,
    write_sheet,
)
from write_results import _num, _pct
from write_results import _optional_json as _json

from pedrec.atomic import atomic_write, atomic_write_json
from pedrec.dataset.real_persons import read_phi_labels

#: rung -> what it is (experiments/prior_ladder.sh).
RUNGS: dict[str, str] = {
    "bp": "BlazePose prior (real-photo pose weights), fine-tuned, 256x256, today's renders",
    "lite0": "EfficientNet-Lite0 ImageNet prior, fine-tuned, 256x192, today's renders",
    "photo": "bp + photo-scale renders (persons as tall as photographed ones)",
    "photo_lofted": "photo, lofted bodies instead of Anny",
    "photo_nophotos": "photo, no photo backdrops, textures or buildings",
    "photo_nolight": "photo, no randomised light or camera effects",
    "photo_frozen": "photo, backbone frozen (heads trained only)",
    "photo_partly": "photo, first three backbone stages frozen",
    "photo_192": "photo at 256x192 input",
    "photo_128": "photo at 128x128 input",
    "long": "the best recipe, twice the samples",
    "longest": "the best recipe, trained longest",
}
READOUT = "blazepose_readout"
#: (reference, changed): the paired comparisons on the page, each one lever.
PAIRS: tuple[tuple[str, str, str], ...] = (
    ("lite0", "bp", "prior: ImageNet (Lite0) -> real-photo pose (BlazePose)"),
    ("bp", "photo", "renders: today's scale -> photo scale"),
    ("photo", "photo_lofted", "bodies: Anny -> lofted"),
    ("photo", "photo_nophotos", "scenery: photos -> none"),
    ("photo", "photo_nolight", "light and camera effects -> none"),
    ("photo", "photo_frozen", "fine-tuned -> frozen backbone"),
    ("photo", "photo_partly", "fine-tuned -> first three stages frozen"),
    ("photo", "photo_192", "input 256x256 -> 256x192"),
    ("photo", "photo_128", "input 256x256 -> 128x128"),
    ("photo", "long", "training budget -> twice the samples"),
    ("long", "longest", "training budget: twice -> longest"),
    (READOUT, "longest", "off-the-shelf BlazePose -> the longest recipe"),
)
#: The milestone of the issue on the development half.
MILESTONE = {"acc45": 0.80, "mae": 30.0, "gross": 4}
MEAN_CI_RESAMPLES = 4000


def mean_interval(errors: np.ndarray, resamples: int = MEAN_CI_RESAMPLES, seed: int = 0) -> tuple[float, float]:
    """95 % bootstrap interval of the mean error over the persons."""
    e = np.asarray(errors, np.float64)
    idx = np.random.default_rng(seed).integers(0, len(e), size=(resamples, len(e)))
    lo, hi = np.percentile(e[idx].mean(axis=1), [2.5, 97.5])
    return float(lo), float(hi)


def noflip(run: Path) -> dict | None:
    """The real-photo figures of a rung without the flip test."""
    return _json(run / "sim2real_noflip" / "sim2real.json")


def paired_rows(runs: Path, results: dict[str, dict], labels: dict[str, float]) -> list[str]:
    """Markdown rows: body phi MAE change of each lever, on the real persons and the street set."""
    rows = []
    for r0, r1, what in PAIRS:
        if r0 not in results or r1 not in results:
            continue
        cells = [paired_cell(e0, e1) for e0, e1 in (
            (real_phi_errors(results[r0]["persons"], labels), real_phi_errors(results[r1]["persons"], labels)),
            (street_phi_errors(runs / r0), street_phi_errors(runs / r1)))]
        rows.append(f"| {what} | {r0} -> {r1} | {cells[0]} | {cells[1]} |")
    return rows


def ladder_plot(results: dict[str, dict], intervals: dict[str, tuple[float, float]], guesses: dict,
                path: Path) -> None:
    """Real-photo body phi per rung: Acc(22.5) and Acc(45) (left), MAE with its 95 % interval (right); the
    off-the-shelf read-out, the best constant guess and the milestone as lines."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rungs = [r for r in results if r != READOUT]
    x = np.arange(len(rungs))
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 4.4))
    for key, label, marker in (("real_body_phi_acc22_5", "Acc(22.5)", "o"), ("real_body_phi_acc45", "Acc(45)", "s")):
        ax1.plot(x, [100 * results[r][key] for r in rungs], marker=marker, ls="", ms=7, label=label)
    ro = results.get(READOUT)
    if ro:
        ax1.axhline(100 * ro["real_body_phi_acc45"], color="C1", ls="--", lw=1, label="off-the-shelf BlazePose Acc(45)")
    ax1.axhline(100 * MILESTONE["acc45"], color="green", ls=":", lw=1.2, label="milestone Acc(45) 80 %")
    c270 = guesses.get("270")
    if c270:
        ax1.axhline(100 * c270["acc45"], color="grey", ls="-.", lw=1, label="constant 270: Acc(45)")
    ax1.set_ylabel("real body phi accuracy %")
    ax1.set_ylim(0, 100)
    mae = np.array([results[r]["real_body_phi_mae"] for r in rungs])
    lo = np.array([intervals[r][0] for r in rungs])
    hi = np.array([intervals[r][1] for r in rungs])
    ax2.errorbar(x, mae, yerr=[mae - lo, hi - mae], fmt="o", color="C3", capsize=3, label="MAE, 95 % interval")
    if ro:
        ax2.axhline(ro["real_body_phi_mae"], color="C1", ls="--", lw=1, label="off-the-shelf BlazePose")
    best = min(guesses.values(), key=lambda g: g["mae"], default=None)
    if best:
        ax2.axhline(best["mae"], color="grey", ls="-.", lw=1, label="best constant guess")
    ax2.axhline(MILESTONE["mae"], color="green", ls=":", lw=1.2, label="milestone MAE 30 deg")
    ax2.set_ylabel("real body phi MAE deg")
    ax2.set_ylim(bottom=0)
    rung_axes((ax1, ax2), rungs)
    save_figure(fig, "The prior ladder: body orientation on real photographs (development half, 49 persons)", path)


def _row(name: str, what: str, res: dict, bold: bool, training: str) -> str:
    s = res["street"]
    label = f"**{name}**" if bold else name
    return (f"| {label} | {what} | {_pct(res['real_body_phi_acc22_5'])} | {_pct(res['real_body_phi_acc45'])} | "
            f"{_num(res['real_body_phi_mae'])} | {res['real_body_phi_gross90']} / {res['real_body_phi_n']} | "
            f"{_num(res['real_2d_ap'], '{:.3f}')} | {_pct(res['real_pck02'])} | {_pct(s.get('body_phi_acc22_5'))} | "
            f"{_pct(s.get('body_phi_acc45'))} | {_num(s.get('body_phi_mae'))} | {_pct(s.get('head_phi_acc22_5'))} | "
            f"{_num(s.get('mpjpe_mm'))} | {training} |")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=Path, default=Path("runs/prior"))
    ap.add_argument("--data", type=Path, default=Path("out/prior"))
    ap.add_argument("--out", type=Path, default=Path("docs"))
    ap.add_argument("--anchor", type=Path, default=Path("docs/random_init/results.json"),
                    help="the random-init ladder's results.json (its best rung is the anchor row)")
    ap.add_argument("--notes", type=Path, default=Path(__file__).with_name("prior_ladder_notes.md"),
                    help="Markdown appended to results.md (the assessment; skipped when missing)")
    ap.add_argument("--labels", type=Path, default=Path("../shared/data/real_persons/body_phi_dev.json"))
    ap.add_argument("--script", default="experiments/prior_ladder.sh")
    args = ap.parse_args(argv)

    results = {r: res for r in [*RUNGS, READOUT] if (res := rung_result(args.runs / r)) is not None}
    trained = [r for r in results if r != READOUT]
    if not trained:
        raise SystemExit(f"no finished rung under {args.runs} (each needs sim2real/sim2real.json)")
    labels = read_phi_labels(args.labels) if args.labels.is_file() else {}
    guesses = results[trained[0]]["constant_guesses"]
    best = min(trained, key=lambda r: results[r]["real_body_phi_mae"])
    predictor = next((r for r in ("longest", "long") if r in results), best)
    intervals = {}
    for r in results:
        e = real_phi_errors(results[r]["persons"], labels)
        intervals[r] = mean_interval(e) if e is not None else (np.nan, np.nan)
    anchor = _json(args.anchor)
    anchor_rung = anchor["best_rung"] if anchor else None
    sets = sorted(p.name for p in args.data.iterdir() if (p / "manifest.json").is_file()) if args.data.is_dir() else []
    data = {name: _manifest(args.data / name) for name in sets}
    flips = {r: noflip(args.runs / r) for r in results}
    b = results[best]
    summary = {
        "best_rung": best,
        "predictions_from": predictor,
        **{k: b[k] for k in ("real_body_phi_acc22_5", "real_body_phi_acc45", "real_body_phi_mae",
                             "real_body_phi_gross90", "real_body_phi_n", "real_2d_ap", "real_pck02")},
        "street": b["street"],
        "constant_guesses": guesses,
        "ladder": {r: {k: v for k, v in res.items() if k not in ("persons", "constant_guesses", "street_tables")}
                   | {"real_body_phi_mae_interval": list(intervals[r]),
                      "no_flip": {k: (flips[r] or {}).get(k) for k in ("real_body_phi_acc22_5", "real_body_phi_acc45",
                                                                        "real_body_phi_mae", "real_body_phi_gross90",
                                                                        "real_2d_ap")}}
                   for r, res in results.items()},
        "rungs": {r: RUNGS.get(r, "off-the-shelf BlazePose, no training") for r in results},
        "milestone": MILESTONE,
        "datasets": data,
        "paper_real_mebow": PAPER_REAL,
        "paper_sim_c01": PAPER_C01,
        "anchor": {"rung": anchor_rung, "results": args.anchor.as_posix()} if anchor else None,
    }
    atomic_write_json(args.out / "results.json", summary)
    ladder_plot(results, intervals, guesses, args.out / "images" / "prior_ladder.png")

    lines = [
        "# Results: the sim-to-real ladder from real-image priors",
        "",
        f"Produced by `bash {args.script} {' '.join(trained)}` (renders, trains, scores and writes this page,",
        "`results.json` and the plot). Every rung trains PedRecNet (allocentric orientation,",
        "configs/sim2real_prior_cpu.yaml) from a prior whose weights come from a PyPI wheel, on rendered SIM-Circle +",
        "SIM-ROM person-frames mixed with the 116 COCO persons of coco_train_mini, with photometric augmentation, for",
        "the same number of training samples (except `long` and `longest`), on 2 CPU cores. Each rung changes one",
        "thing against the rung it is compared with below. Real photographs: the 49 persons of the development half of",
        "../shared/data/real_persons (body phi labelled by eye, about +-20 deg, crop-relative); they are never",
        "trained on and only choose between finished runs. Street set: a SIM-C01-style validation set in the",
        "realistic look at the new c01 default (1280x960; other seeds, bodies, appearances and clips than training).",
        "Real and street figures are with the flip test (the protocol, fixed before scoring); the figures without it",
        "are in their own table.",
        "",
        "![the prior ladder](images/prior_ladder.png)",
        "",
        "## The ladder",
        "",
        "| rung | what | real body phi Acc(22.5) % | Acc(45) % | MAE deg | errors > 90 deg | real 2D OKS AP | "
        "real PCK@0.2 % | street body phi Acc(22.5) % | street Acc(45) % | street MAE | street head phi "
        "Acc(22.5) % | street MPJPE mm | training |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in trained:
        res = results[r]
        lines.append(_row(r, RUNGS[r], res, r == best,
                          f"{res['train_samples']} samples, {res['train_seconds'] / 60:.0f} min"))
    if READOUT in results:
        lines.append(_row("-", "off-the-shelf BlazePose (`builtin:blazepose`), no training", results[READOUT], False,
                          "none"))
    if anchor and anchor_rung:
        a = anchor["ladder"][anchor_rung]
        lines.append(_row("-", f"anchor: the random-init ladder's best ({anchor_rung}, ResNet-18 128x96; street "
                               "figures on its 480x360 street set)", a, False,
                          f"{a['train_samples']} samples, {a['train_seconds'] / 60:.0f} min"))
    for c, g in guesses.items():
        name = f"best constant guess ({c[5:]} deg, tuned on the labels)" if c.startswith("best_") else \
            f"constant guess {c} deg"
        lines.append(f"| - | {name} | {_pct(g['acc22_5'])} | {_pct(g['acc45'])} | {_num(g['mae'])} | "
                     f"{g['gross']} / {g['n']} | | | | | | | | |")
    lines.append(f"| - | milestone (development half) | | {_pct(MILESTONE['acc45'])} | {MILESTONE['mae']} | "
                 f"{MILESTONE['gross']} | 0.300 | | | | | | | |")
    lines.append(f"| - | paper, SIM-trained, on real MEBOW photographs / on SIM-C01 | {_pct(PAPER_REAL['acc22_5'])} | "
                 f"{_pct(PAPER_REAL['acc45'])} | {PAPER_REAL['mae']} | | | | {_pct(PAPER_C01['body_phi_acc22_5'])} | "
                 f"{_pct(PAPER_C01['body_phi_acc45'])} | {PAPER_C01['body_phi_mae']} | "
                 f"{_pct(PAPER_C01['head_phi_acc22_5'])} | | |")
    lines += ["", "Training time is wall time on 2 CPU cores shared with other work (the budget is the sample count).",
              "The MAE's 95 % interval (bootstrap over the 49 persons) is in the plot and in results.json."]
    if rows := paired_rows(args.runs, results, labels):
        lines += ["", "## What each lever changes, with its uncertainty", "",
                  "Body phi MAE of the changed rung minus its reference, on the same persons (negative: better), with",
                  "a 95 % paired-bootstrap interval (4000 resamples of the persons). \"no clear change\" means the",
                  "interval holds 0. The interval covers the choice of persons, not the training seed (one run per",
                  "rung), and treats the street set's person-frames as independent (frames of one clip are not).",
                  "", "| lever | rungs | real persons body phi MAE change, deg | street set body phi MAE change, deg |",
                  "|---|---|---|---|", *rows]
    flip_rows = []
    for r in results:
        f = flips[r]
        if f is None:
            continue
        res = results[r]
        flip_rows.append(f"| {r} | {_pct(f['real_body_phi_acc45'])} / {_num(f['real_body_phi_mae'])} / "
                         f"{f['real_body_phi_gross90']} | {_pct(res['real_body_phi_acc45'])} / "
                         f"{_num(res['real_body_phi_mae'])} / {res['real_body_phi_gross90']} | "
                         f"{_num(f['real_2d_ap'], '{:.3f}')} / {_num(res['real_2d_ap'], '{:.3f}')} |")
    if flip_rows:
        lines += ["", "## The flip test", "",
                  "Real persons, body phi Acc(45) % / MAE deg / errors > 90 deg, and real 2D OKS AP, without and with",
                  "the flip test (the prediction of the mirrored crop merged in):", "",
                  "| rung | without | with | 2D AP without / with |", "|---|---|---|---|", *flip_rows]
    lines += [*data_section(data), *street_cases_section(best, b["street_tables"])]
    sheet = args.runs / predictor / "sim2real" / "real_persons_orientation.png"
    if sheet.is_file():
        write_sheet(sheet, args.out / "images" / "prior_real_persons_orientation.jpg")
        lines += ["", f"## {predictor} on the real persons", "",
                  "Predicted body (yellow) and head (magenta) phi of all 104 persons; under each labelled person its "
                  "label and error (red above 90 deg):", "",
                  "![orientation on real persons](images/prior_real_persons_orientation.jpg)"]
    rebuild = " ".join(c.name for c in reversed(init_chain(args.runs / predictor)) if c.name in RUNGS) or predictor
    lines += ["", "## Predictions on all 104 real persons", "",
              f"`sim2real/real_persons_predictions.json` holds the body and head phi of every real person "
              f"(crop-relative, degrees, with the flip test) of `{predictor}`, made by the ladder script's last step:",
              "", "```", predict_command(args.runs / predictor / "last.pt", args.out, args.data), "```", "",
              f"The checkpoint is not committed ({ckpt_size(args.runs / predictor / 'last.pt')}). It is rebuilt by "
              f"`bash {args.script} {rebuild}` (seed 0, every render seed fixed in the script; the priors come from "
              "the pinned wheels)."]
    if args.notes.is_file():
        lines += ["", args.notes.read_text().rstrip()]
    atomic_write(args.out / "results.md", "\n".join(lines) + "\n")
    print(f"wrote {args.out / 'results.md'}, {args.out / 'results.json'} and "
          f"{args.out / 'images' / 'prior_ladder.png'} (best rung: {best}; predictions from {predictor})")
    print(json.dumps({"best_rung": best, "predictions_from": predictor}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
