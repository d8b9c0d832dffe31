"""experiments/write_ladder.py: the ladder page from finished rung folders (best rung, training budget, rebuild)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


@pytest.fixture
def write_ladder(monkeypatch):
    monkeypatch.syspath_prepend(str(EXPERIMENTS))  # the scripts import their sibling write_results
    sys.modules.pop("write_ladder", None)
    import write_ladder

    return write_ladder


GUESSES = {"270": {"acc22_5": 0.347, "acc45": 0.449, "mae": 74.9, "gross": 14, "n": 49}}


LABELS = {f"p{i:03d}": float(10 * i) for i in range(30)}


def _run(root: Path, name: str, mae: float, epochs: int, init: Path | None = None) -> Path:
    run = root / name
    (run / "sim2real").mkdir(parents=True)
    (run / "eval_c01").mkdir()
    (run / "sim2real" / "sim2real.json").write_text(json.dumps({
        "real_body_phi_acc22_5": 0.2, "real_body_phi_acc45": 0.4, "real_body_phi_mae": mae,
        "real_body_phi_median": mae, "real_body_phi_gross90": 20, "real_body_phi_n": 49, "real_2d_ap": 0.1,
        "real_pck02": 0.3, "constant_guesses": GUESSES,
        # every labelled person predicted `mae` deg off, alternating sides
        "persons": [{"id": k, "body_phi": (v + (mae if i % 2 else -mae)) % 360}
                    for i, (k, v) in enumerate(LABELS.items())]}))
    (run / "eval_c01" / "metrics.json").write_text(json.dumps({
        "body_phi_acc22_5": 0.5, "body_phi_acc45": 0.7, "body_phi_mae": 40.0, "head_phi_acc22_5": 0.4,
        "mpjpe_mm": 170.0, "n": 100, "tables": {}}))
    (run / "metrics.jsonl").write_text(
        "".join(json.dumps({"epoch": e, "samples": 4096, "seconds": 200.0}) + "\n" for e in range(epochs)))
    (run / "config.yaml").write_text(yaml.safe_dump({"init_checkpoint": str(init) if init else ""}))
    return run


def test_best_rung_counts_its_init_chain_and_names_the_rebuild(tmp_path, write_ladder):
    runs, docs = tmp_path / "runs", tmp_path / "docs"
    _run(runs, "a", mae=83.0, epochs=6)
    long = _run(runs, "f_long", mae=80.0, epochs=14)
    _run(runs, "f_longer", mae=70.0, epochs=12, init=long / "last.pt")
    (tmp_path / "labels.json").write_text(json.dumps({"labels": LABELS}))
    assert write_ladder.main(["--runs", str(runs), "--data", str(tmp_path / "none"), "--out", str(docs),
                              "--notes", str(tmp_path / "no_notes.md"), "--labels", str(tmp_path / "labels.json")]) == 0

    summary = json.loads((docs / "results.json").read_text())
    assert summary["best_rung"] == "f_longer"
    assert summary["real_body_phi_mae"] == 70.0
    # f_longer's weights hold f_long's 14 epochs and its own 12; a and f_long count only their own.
    assert summary["ladder"]["f_longer"]["train_samples"] == 26 * 4096
    assert summary["ladder"]["f_longer"]["train_epochs"] == 26
    assert summary["ladder"]["f_long"]["train_samples"] == 14 * 4096
    assert summary["ladder"]["a"]["train_seconds"] == 6 * 200.0
    assert list(summary["ladder"]) == ["a", "f_long", "f_longer"]

    page = (docs / "results.md").read_text()
    assert "| **f_longer** |" in page and "| a |" in page
    assert f"{26 * 4096} samples, {26 * 200 / 60:.0f} min" in page
    assert "sim2real_ladder.sh f_long f_longer`" in page  # rebuilding needs the run it started from
    assert "constant guess 270 deg" in page
    # the neighbour table: real persons 83 -> 80 -> 70 deg off, identical on every person, so the interval is a point
    assert "| a -> f_long | - | -3.0 [-3.0, -3.0] (better) |" in page
    assert "| f_long -> f_longer | - | -10.0 [-10.0, -10.0] (better) |" in page
    assert (docs / "images" / "sim2real_ladder.png").stat().st_size > 0


def test_no_finished_rung_is_a_clear_error(tmp_path, write_ladder):
    (tmp_path / "runs").mkdir()
    with pytest.raises(SystemExit, match="no finished rung under"):
        write_ladder.main(["--runs", str(tmp_path / "runs"), "--out", str(tmp_path / "docs")])


def test_paired_difference_tells_noise_from_a_change(write_ladder):
    rng = np.random.default_rng(1)
    e0 = rng.uniform(0, 180, 500)
    mean, lo, hi = write_ladder.paired_difference(e0, e0 - 5.0 + rng.normal(0, 1, 500))
    assert hi < 0 and abs(mean + 5.0) < 0.3
    mean, lo, hi = write_ladder.paired_difference(e0, rng.permutation(e0))  # the same errors, other persons
    assert lo < 0 < hi and abs(mean) < 1e-9


@pytest.fixture
def write_prior_ladder(monkeypatch):
    monkeypatch.syspath_prepend(str(EXPERIMENTS))
    sys.modules.pop("write_prior_ladder", None)
    import write_prior_ladder

    return write_prior_ladder


def test_prior_ladder_page_rows_levers_flip_table_and_anchor(tmp_path, write_prior_ladder):
    runs, docs = tmp_path / "runs", tmp_path / "docs"
    _run(runs, "bp", mae=40.0, epochs=6)
    _run(runs, "photo", mae=30.0, epochs=6)
    _run(runs, "blazepose_readout", mae=45.0, epochs=0)
    noflip = runs / "photo" / "sim2real_noflip"
    noflip.mkdir()
    (noflip / "sim2real.json").write_text(json.dumps({"real_body_phi_acc45": 0.5, "real_body_phi_mae": 33.0,
                                                      "real_body_phi_gross90": 7, "real_2d_ap": 0.6,
                                                      "real_body_phi_acc22_5": 0.3}))
    anchor = tmp_path / "random_init.json"
    anchor.write_text(json.dumps({"best_rung": "f_data2x", "ladder": {"f_data2x": {
        "real_body_phi_acc22_5": 0.306, "real_body_phi_acc45": 0.531, "real_body_phi_mae": 67.5,
        "real_body_phi_gross90": 18, "real_body_phi_n": 49, "real_2d_ap": 0.145, "real_pck02": 0.413,
        "street": {"body_phi_mae": 31.6}, "train_samples": 311296, "train_seconds": 16140.0}}}))
    (tmp_path / "labels.json").write_text(json.dumps({"labels": LABELS}))
    assert write_prior_ladder.main(["--runs", str(runs), "--data", str(tmp_path / "none"), "--out", str(docs),
                                    "--anchor", str(anchor), "--notes", str(tmp_path / "none.md"),
                                    "--labels", str(tmp_path / "labels.json")]) == 0
    summary = json.loads((docs / "results.json").read_text())
    assert summary["best_rung"] == "photo" and summary["predictions_from"] == "photo"  # no "long" yet
    assert list(summary["ladder"]) == ["bp", "photo", "blazepose_readout"]
    lo, hi = summary["ladder"]["photo"]["real_body_phi_mae_interval"]
    assert lo == hi == 30.0  # every person 30 deg off: the interval is a point
    assert summary["ladder"]["photo"]["no_flip"]["real_body_phi_mae"] == 33.0
    page = (docs / "results.md").read_text()
    assert "| **photo** |" in page and "off-the-shelf BlazePose (`builtin:blazepose`)" in page
    assert "anchor: the random-init ladder's best (f_data2x" in page and "| 67.5 |" in page
    assert "| renders: today's scale -> photo scale | bp -> photo | -10.0 [-10.0, -10.0] (better) | - |" in page
    assert "| photo | 50.0 / 33.0 / 7 | 40.0 / 30.0 / 20 | 0.600 / 0.100 |" in page
    assert (docs / "images" / "prior_ladder.png").stat().st_size > 0
    # the longest-trained rung gives the predictions even where a shorter one scores better
    _run(runs, "long", mae=25.0, epochs=12)
    _run(runs, "longest", mae=28.0, epochs=30)
    assert write_prior_ladder.main(["--runs", str(runs), "--data", str(tmp_path / "none"), "--out", str(docs),
                                    "--anchor", str(anchor), "--notes", str(tmp_path / "none.md"),
                                    "--labels", str(tmp_path / "labels.json")]) == 0
    summary = json.loads((docs / "results.json").read_text())
    assert summary["best_rung"] == "long" and summary["predictions_from"] == "longest"
    assert "| training budget: twice -> longest | long -> longest | +3.0 [+3.0, +3.0] (worse) |" in (
        docs / "results.md").read_text()
