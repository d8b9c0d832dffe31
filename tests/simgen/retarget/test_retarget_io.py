"""Trajectory .npz round trip, ground offsets, and the `simgen retarget` / `simgen preview` commands."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from simgen.humanoid.bodies.lofted.params import BodyParams
from simgen.humanoid.joints import ACTOR_NQ
from simgen.retarget import REPORT_KEYS, Trajectory, retarget_clip
from simgen.retarget.ground import ground_offsets


def test_trajectory_round_trip(tmp_path: Path, walk_clip) -> None:
    traj = retarget_clip(walk_clip, BodyParams(height=1.6), frames=np.arange(0, 30, 2))
    p = traj.save(tmp_path / "sub" / "t.npz")
    back = Trajectory.load(p)
    np.testing.assert_array_equal(back.qpos, traj.qpos)
    np.testing.assert_array_equal(back.times, traj.times)
    np.testing.assert_array_equal(back.frames, traj.frames)
    np.testing.assert_array_equal(back.landmarks, traj.landmarks)
    assert back.rig == "builtin" and back.fps == traj.fps
    assert back.report["mean_joint_error_mm"] == traj.report["mean_joint_error_mm"]
    assert back.body_params() == BodyParams(height=1.6)
    assert [x.name for x in p.parent.iterdir()] == ["t.npz"]  # no temporary file left behind
    with np.load(p, allow_pickle=False) as z:
        assert set(z.files) >= {"qpos", "times", "meta"}


def test_trajectory_load_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="nope.npz"):
        Trajectory.load(tmp_path / "nope.npz")
    bad = tmp_path / "bad.npz"
    np.savez(bad, qpos=np.zeros((2, ACTOR_NQ)))
    with pytest.raises(ValueError, match="bad.npz: missing array 'times'"):
        Trajectory.load(bad)
    with pytest.raises(ValueError, match="qpos must be"):
        Trajectory(qpos=np.zeros((2, 5)), fps=30.0, times=np.zeros(2), rig="x")


def test_ground_offsets_remove_penetration_smoothly() -> None:
    t = np.arange(90) / 30.0
    low = 0.02 + 0.01 * np.sin(2 * np.pi * t)  # feet 1-3 cm above a floor, drifting
    low[40:43] = -0.08  # a glitch through the floor
    base, lift = ground_offsets(low, t)
    out = low + base + lift
    assert out.min() >= -1e-12  # nothing penetrates
    assert np.all(lift >= 0)
    assert (base + lift)[41] >= 0.08  # the glitch frames are lifted out of the floor
    assert np.abs(np.diff(base + lift)).max() < 0.03  # no popping between frames
    assert np.percentile(out[:30], 10) < 0.003  # stance frames sit on the floor
    b2, l2 = ground_offsets(np.full(10, 0.05), np.arange(10) / 30.0)
    np.testing.assert_allclose(b2, -0.05) and np.testing.assert_array_equal(l2, 0.0)


def test_cli_retarget_writes_traj_and_report(tmp_path: Path) -> None:
    from simgen.cli import main

    out, rep = tmp_path / "o" / "walk.npz", tmp_path / "o" / "walk.json"
    rc = main(
        ["retarget", "builtin:walk", "--max-frames", "20", "--body-seed", "4", "--out", str(out), "--report", str(rep)]
    )
    assert rc == 0
    report = json.loads(rep.read_text())
    assert set(REPORT_KEYS) <= set(report) and report["frames"] == 20 and report["rig"] == "builtin"
    traj = Trajectory.load(out)
    assert traj.qpos.shape == (20, ACTOR_NQ)
    assert sorted(x.name for x in out.parent.iterdir()) == ["walk.json", "walk.npz"]


def test_cli_retarget_user_errors(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    from simgen.cli import main

    args = ["--out", str(tmp_path / "t.npz"), "--report", str(tmp_path / "r.json")]
    assert main(["retarget", str(tmp_path / "missing.bvh"), *args]) == 1
    assert "clip not found" in capsys.readouterr().err
    assert main(["retarget", "builtin:walk", "--rig", "klingon", *args]) == 1
    assert "unknown rig 'klingon'" in capsys.readouterr().err
    assert not (tmp_path / "t.npz").exists()


@pytest.mark.slow
def test_cli_preview_writes_png(tmp_path: Path) -> None:
    import cv2

    from simgen.cli import main

    traj_path = tmp_path / "t.npz"
    rep = tmp_path / "r.json"
    assert main(["retarget", "builtin:walk", "--max-frames", "12", "--out", str(traj_path), "--report", str(rep)]) == 0
    png = tmp_path / "sheet.png"
    assert main(["preview", str(traj_path), "--out", str(png), "--frames", "4", "--cols", "2"]) == 0
    img = cv2.imread(str(png))
    assert img is not None and img.shape == (2 * 320, 2 * 240, 3)
    # the humanoid is in the picture: each tile has pixels that differ from the sky-and-floor background
    tile = img[:320, :240].astype(int)
    assert tile.std() > 10
    fixed = tmp_path / "fixed.png"
    assert main(["preview", str(traj_path), "--out", str(fixed), "--frames", "2", "--camera", "fixed"]) == 0
    assert cv2.imread(str(fixed)).shape == (320, 4 * 240, 3)


def test_preview_rejects_bad_camera(walk_clip) -> None:
    from simgen.retarget.preview import render_sheet

    traj = retarget_clip(walk_clip, BodyParams(), frames=np.arange(3))
    with pytest.raises(ValueError, match="camera must be"):
        render_sheet(traj, BodyParams(), camera="drone")
