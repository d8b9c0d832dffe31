"""bench/model_speed.py and bench/orientation_loss.py run and print the documented JSON keys."""

from __future__ import annotations

import json
import runpy
import sys

import pytest

from tests.conftest import REPO_ROOT


@pytest.fixture
def run_bench(monkeypatch, capsys):
    def run(script: str, *args: str) -> dict:
        path = REPO_ROOT / "bench" / script
        monkeypatch.setattr(sys, "argv", [str(path), "--threads", "1", *args])
        runpy.run_path(str(path), run_name="__main__")
        return json.loads(capsys.readouterr().out)

    return run


def test_model_speed_json(run_bench):
    d = run_bench("model_speed.py", "--backbone", "resnet18", "--batch", "2", "--size", "64x64", "--deconv", "8",
             "--iterations", "1", "--rounds", "1", "--warmup", "0")  # fmt: skip
    for key in ("pedrecnet_train_sps", "backbone_train_sps", "ratio", "pedrecnet_infer_sps"):
        assert d[key] > 0, key
    assert abs(d["ratio"] - d["pedrecnet_train_sps"] / d["backbone_train_sps"]) < 1e-2
    assert d["pedrecnet_params"] > d["backbone_params"]


def test_orientation_loss_bench_json(run_bench):
    d = run_bench("orientation_loss.py", "--steps", "2", "--batch", "4", "--val", "8", "--deconv", "8",
             "--eval-every", "1", "--variants", "bins_ce", "softargmax_l1_linear")  # fmt: skip
    assert set(d) >= {"bins_ce", "softargmax_l1_linear", "settings"}
    for name in ("bins_ce", "softargmax_l1_linear"):
        assert [c["step"] for c in d[name]["curve"]] == [1, 2]
        assert 0 <= d[name]["final"]["mae_deg"] <= 180 and 0 <= d[name]["final"]["acc22_5"] <= 1
