"""Every script in bench/ runs with its smallest settings and prints one JSON object as its last line, on a single
line, with the machine facts (pedrec.machine.environment_facts) in `env`."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from tests.conftest import REPO_ROOT

ENV_KEYS = {"cpu", "cpu_capability", "cpu_bf16_supported", "cpu_count", "threads", "torch", "gpu", "precision",
            "channels_last", "device"}

#: One person in a bare scene: the smoke run checks the output, not the figures.
ONE_PERSON = ["--set", "actors.count=[1, 1]", "--set", "environment.props={}"]
#: script -> (its smallest settings, slow?)
SMALLEST: dict[str, tuple[list[str], bool]] = {
    "model_speed": (["--backbone", "resnet18", "--batch", "2", "--size", "64x64", "--deconv", "8", "--iterations",
                     "1", "--rounds", "1", "--warmup", "0"], True),
    "orientation_loss": (["--steps", "2", "--batch", "4", "--val", "8", "--deconv", "8", "--eval-every", "1",
                          "--variants", "bins_ce", "softargmax_l1_linear", "--precision", "fp32"], True),
    "retarget_speed": (["--max-frames", "10", "--rounds", "1"], False),
    "train_throughput": (["--steps", "1", "--warmup", "0", "--batch", "2", "--height", "64", "--width", "32",
                          "--deconv-channels", "8", "--precision", "fp32", "--channels-last", "off",
                          "--threads", "1"], True),
    "render_throughput": (["--frames", "2", "--vs-old-scale", *ONE_PERSON], True),
    "looks_paint": (["--bodies", "1", "--size", "256"], True),
    "render_memory": (["--frames", "8", "--episode-frames", "4", "--every", "2", "--set", "render.width=96",
                       "--set", "render.height=72", *ONE_PERSON], True),
}


def test_every_bench_is_covered():
    assert set(SMALLEST) == {p.stem for p in (REPO_ROOT / "bench").glob("*.py") if not p.name.startswith("_")}


def run_bench(name: str) -> dict:
    args, _ = SMALLEST[name]
    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    proc = subprocess.run([sys.executable, str(REPO_ROOT / "bench" / f"{name}.py"), *args], capture_output=True,
                          text=True, cwd=REPO_ROOT, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.rstrip("\n").splitlines()
    assert lines, f"{name} printed nothing"
    d = json.loads(lines[-1])
    assert isinstance(d, dict)
    assert ENV_KEYS <= set(d["env"]), sorted(ENV_KEYS - set(d["env"]))
    return d


@pytest.mark.parametrize("name", [pytest.param(n, marks=[pytest.mark.slow] if slow else [])
                                  for n, (_, slow) in SMALLEST.items()])
def test_bench_prints_one_json_line(name):
    d = run_bench(name)
    env = d["env"]
    assert env["torch"] and env["cpu_capability"] and env["threads"] >= 1
    if name == "model_speed":  # precision auto: the trainer's choice, with the probe's figures
        for key in ("pedrecnet_train_sps", "backbone_train_sps", "ratio", "pedrecnet_infer_sps"):
            assert d[key] > 0, key
        assert abs(d["ratio"] - d["pedrecnet_train_sps"] / d["backbone_train_sps"]) < 1e-2
        assert d["pedrecnet_params"] > d["backbone_params"]
        assert env["precision"] in ("fp32", "bf16") and set(d["precision_probe"]) >= {"fp32", "fp32_channels_last"}
        if not env["cpu_bf16_supported"]:
            assert env["precision"] == "fp32"
    elif name == "orientation_loss":
        assert set(d) >= {"bins_ce", "softargmax_l1_linear", "settings"}
        for variant in ("bins_ce", "softargmax_l1_linear"):
            assert [c["step"] for c in d[variant]["curve"]] == [1, 2]
            assert 0 <= d[variant]["final"]["mae_deg"] <= 180 and 0 <= d[variant]["final"]["acc22_5"] <= 1
        assert env["precision"] == "fp32"
    elif name == "train_throughput":
        assert d["train_sps"] > 0 and d["model_only_sps"] > 0 and d["loader_sps"] > 0
        assert (env["precision"], env["channels_last"]) == ("fp32", False)
    elif name == "retarget_speed":
        assert d["frames"] == 10 and d["frames_per_second"] > 0 and env["precision"] is None
    elif name == "render_throughput":
        assert d["person_frames"] > 0 and d["pipeline_fps"] > 0 and d["renderer_fps"] > 0
        assert (d["width"], d["height"]) == (960, 720) and d["old_scale_pipeline_fps"] > 0
        assert abs(d["vs_old_scale"] - d["pipeline_fps"] / d["old_scale_pipeline_fps"]) < 1e-9
        assert d["ms_per_person_frame"] > 0 and d["old_scale_ms_per_person_frame"] > 0
