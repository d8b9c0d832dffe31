"""`simgen render`: validity, determinism, resume after SIGKILL, workers, shard slices, Ray, bad input."""

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.validate import validate_dataset
from simgen.cli import main as simgen_main
from simgen.generate.job import ShardSlice, run_render
from simgen.scene.scenario_config import load_scenario
from tests.conftest import REPO_ROOT

TINY = [
    "render.width=160",
    "render.height=120",
    "shards=3",
    "episodes_per_shard=1",
    "frames_per_episode=3",
    "actors.count=[1, 2]",
    "camera.distance_m=[3, 8]",
    "labels.min_visible_pixels=20",
    "environment.props={}",
    "actors.look_around_share=0.5",
]


def _shas(out: Path) -> list[str]:
    return [s["sha256"] for s in json.loads((out / "manifest.json").read_text())["shards"]]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref") / "circle"
    summary = run_render(load_scenario("circle", TINY), 7, out, workers=1, quiet=True)
    assert summary["shards_done"] == 3 and summary["manifest"]
    return out


@pytest.mark.slow
def test_render_is_valid_and_labelled(reference):
    s = validate_dataset(reference)
    assert s.shards == 3 and s.frames == 9 and s.records >= 9
    m = json.loads((reference / "manifest.json").read_text())
    assert m["generator"]["name"] == "simgen" and m["seeds"] == {"seed": 7}
    assert m["render"]["backend"] in ("egl", "osmesa") and m["render"]["renderer"]
    assert m["config"]["render"]["width"] == 160 and m["scenario"] == "circle"
    r = DatasetReader(reference)
    assert set(r.read_field("persons/action").tolist()) == {m["actions"].index("walk_circle")}
    heights = r.read_field("persons/body_height")
    assert np.all((heights >= 1000) & (heights <= 2100))
    # the hip is about hip-height above the ground: the camera frame's y axis is (near) world up
    img = r.image(0)
    assert img.shape == (120, 160, 3) and img.std() > 5


@pytest.mark.slow
def test_same_seed_same_bytes_and_workers(reference, tmp_path):
    out = tmp_path / "w2"
    run_render(load_scenario("circle", TINY), 7, out, workers=2, quiet=True)
    assert _shas(out) == _shas(reference)
    other = tmp_path / "seed8"
    run_render(load_scenario("circle", TINY + ["shards=1"]), 8, other, quiet=True)
    assert _shas(other)[0] != _shas(reference)[0]


@pytest.mark.slow
def test_shard_slices_make_the_same_dataset(reference, tmp_path):
    out = tmp_path / "sliced"
    cfg = load_scenario("circle", TINY)
    first = run_render(cfg, 7, out, shard_slice=ShardSlice.parse("1/2"), quiet=True)
    assert first["manifest"] is None and first["shards_done"] == 1  # shard 1 of 0..2
    second = run_render(cfg, 7, out, shard_slice=ShardSlice.parse("0/2"), quiet=True)
    assert second["manifest"] and _shas(out) == _shas(reference)
    with pytest.raises(ValueError, match="i/N"):
        ShardSlice.parse("2")
    with pytest.raises(ValueError, match="0 <= i < N"):
        ShardSlice.parse("3/3")


@pytest.mark.slow
def test_resume_after_sigkill(reference, tmp_path):
    out = tmp_path / "killed"
    cmd = [
        sys.executable,
        "-m",
        "simgen.cli",
        "render",
        "--scenario",
        "circle",
        "--seed",
        "7",
        "--out",
        str(out),
        "--workers",
        "1",
        "--quiet",
    ] + [a for kv in TINY for a in ("--set", kv)]
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    proc = subprocess.Popen(
        cmd, cwd=REPO_ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 240
    while time.time() < deadline and not list((out / "shards").glob("*.json")):
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done = list((out / "shards").glob("*.json"))
    assert 1 <= len(done) < 3, "the kill must land between the first and the last shard"
    assert not (out / "manifest.json").exists()
    assert simgen_main(cmd[3:]) == 0
    assert _shas(out) == _shas(reference)
    assert not list(out.rglob("*.tmp*")), "no temporary files may survive"


@pytest.mark.slow
def test_ray_backend(reference, tmp_path):
    import ray  # installed with the dev extra

    out = tmp_path / "ray"
    try:  # one shard of the three: a Ray worker's cold start is most of the cost, and one shard shows the bytes
        summary = run_render(load_scenario("circle", TINY), 7, out, shard_slice=ShardSlice.parse("1/2"),
                             backend="ray", quiet=True)
    finally:
        ray.shutdown()
    assert summary["shards_done"] == 1 and summary["manifest"] is None
    shard = json.loads((reference / "manifest.json").read_text())["shards"][1]
    assert hashlib.sha256((out / shard["name"]).read_bytes()).hexdigest() == shard["sha256"]


@pytest.mark.slow
def test_bad_input_is_named(tmp_path, capsys):
    assert simgen_main(["render", "--scenario", "nowhere", "--out", str(tmp_path / "a")]) == 1
    assert "unknown scenario 'nowhere'" in capsys.readouterr().err
    assert simgen_main(["render", "--scenario", "circle", "--set", "render.widht=5", "--out", str(tmp_path / "b")]) == 1
    assert "render.widht: unknown key" in capsys.readouterr().err
    assert (
        simgen_main(
            [
                "render",
                "--scenario",
                "rom",
                "--set",
                "actors.motions=[fly]",
                "--set",
                "shards=1",
                "--set",
                "episodes_per_shard=1",
                "--set",
                "frames_per_episode=1",
                "--out",
                str(tmp_path / "c"),
                "--quiet",
            ]
        )
        == 1
    )
    assert "unknown built-in motion 'fly'" in capsys.readouterr().err
    assert not list((tmp_path / "c").rglob("*.h5"))
    out = tmp_path / "d"
    run_render(load_scenario("circle", TINY + ["shards=1"]), 1, out, quiet=True)
    with pytest.raises(ValueError, match="different render job"):
        run_render(load_scenario("circle", TINY + ["shards=1"]), 2, out, quiet=True)


@pytest.mark.slow
def test_optional_depth_and_segmentation_maps(tmp_path):
    import h5py

    from pedrec.dataset.imageio import decode_map

    out = tmp_path / "maps"
    cfg = load_scenario("circle", TINY + ["shards=1", "render.store_depth=true", "render.store_segmentation=true"])
    run_render(cfg, 3, out, quiet=True)
    validate_dataset(out)
    r = DatasetReader(out)
    with h5py.File(out / "shards" / "000000.h5") as f:
        seg = decode_map(f["frames/segmentation"][0])
        depth = decode_map(f["frames/depth"][0])
    assert seg.shape == depth.shape == (120, 160) and depth.dtype == np.uint16
    frames = r.read_field("persons/frame")
    for i in np.flatnonzero(frames == 0):
        rec = r.record(int(i))
        x, y, w, h = rec["persons/bbox"].astype(int)
        mask = seg == int(rec["persons/track_id"]) + 1
        rows, cols = np.nonzero(mask)
        assert (cols.min(), rows.min(), cols.max() + 1 - cols.min(), rows.max() + 1 - rows.min()) == (x, y, w, h)
        # the person's pixels are about as far as the person's hip (mm along the camera axis)
        hip_z = rec["persons/env_position"][2]
        assert abs(np.median(depth[mask]) - hip_z) < 400
