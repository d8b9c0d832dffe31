"""Retargeting quality on the real CMU clips and on procedural motions: the issue's targets, joint limits,
ground contact, walking direction, BVH vs AMC agreement, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simgen.humanoid.bodies.anny import AnnyBody, sample_anny_body
from simgen.humanoid.bodies.lofted.params import BodyParams, sample_body
from simgen.humanoid.joints import ACTOR_NQ
from simgen.retarget import REPORT_KEYS, retarget_clip


def _every4_first_3s(clip) -> np.ndarray:
    return np.arange(0, min(clip.num_frames, int(3 * clip.fps)), 4)


@pytest.fixture(scope="module")
def walk_02_01(clip_02_01):
    return retarget_clip(clip_02_01, BodyParams(), frames=_every4_first_3s(clip_02_01))


@pytest.fixture(scope="module")
def run_16_36(clip_16_36):
    return retarget_clip(clip_16_36, sample_body(7), frames=_every4_first_3s(clip_16_36))


@pytest.fixture(scope="module")
def walk_02_01_anny(clip_02_01):
    """The same walk on an Anny-proportioned skeleton (a short woman, joint centres from her mesh)."""
    return retarget_clip(clip_02_01, AnnyBody(gender=0.9, age=0.7, stature=0.3), frames=_every4_first_3s(clip_02_01))


@pytest.fixture(scope="module")
def run_16_36_anny(clip_16_36):
    return retarget_clip(clip_16_36, sample_anny_body(7), frames=_every4_first_3s(clip_16_36))


@pytest.mark.parametrize("name", ["walk_02_01", "run_16_36", "walk_02_01_anny", "run_16_36_anny"])
def test_issue_targets_on_real_clips(name: str, request: pytest.FixtureRequest) -> None:
    traj = request.getfixturevalue(name)
    r = traj.report
    assert set(REPORT_KEYS) <= set(r)
    assert r["frames"] == len(traj) == len(traj.times)
    assert r["fps"] == pytest.approx(30.0, rel=1e-3)
    assert r["mean_joint_error_mm"] <= 20.0
    assert r["foot_penetration_mm"] <= 10.0
    assert r["pelvis_orientation_error_deg"] <= 5.0
    assert r["head_orientation_error_deg"] <= 5.0
    assert r["max_joint_error_mm"] >= r["mean_joint_error_mm"] > 0.0
    assert r["frames_per_second"] > 0.0
    # the bone-length scaling matters: the uniformly scaled source is much farther from the humanoid
    assert r["mean_joint_error_uniform_scale_mm"] > 2 * r["mean_joint_error_mm"]
    assert traj.qpos.shape == (r["frames"], ACTOR_NQ)
    np.testing.assert_allclose(np.linalg.norm(traj.qpos[:, 3:7], axis=1), 1.0, atol=1e-9)


def _lowest_points(traj, body) -> np.ndarray:
    import mujoco

    from simgen.humanoid.mjcf import COLLISION_GROUP
    from simgen.retarget import ik

    model = ik.ik_model(body)
    data = mujoco.MjData(model)
    geoms = np.flatnonzero(np.asarray(model.geom_group) == COLLISION_GROUP)
    out = []
    for q in traj.qpos:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        out.append(ik.lowest_point_z(model, data, geoms))
    return np.array(out)


@pytest.mark.parametrize("name", ["walk_02_01", "walk_02_01_anny"])
def test_feet_on_the_ground_without_penetration(name: str, request: pytest.FixtureRequest) -> None:
    walk_02_01 = request.getfixturevalue(name)
    low = _lowest_points(walk_02_01, walk_02_01.body_params())
    assert low.min() >= -1e-6  # nothing below z = 0
    # a walk has a foot on the floor all the time: within every half second some frame touches it
    t = walk_02_01.times
    for start in np.arange(t[0], t[-1] - 0.5, 0.25):
        window = low[(t >= start) & (t < start + 0.5)]
        assert window.min() < 0.005, start
    assert np.median(low) < 0.015
    assert np.all(low < 0.05)
    # smooth: the root height of a walk changes by a few cm per 1/30 s at most
    assert np.abs(np.diff(walk_02_01.qpos[:, 2])).max() < 0.04


def test_root_follows_the_clip(walk_02_01, clip_02_01) -> None:
    # 02_01 walks about 3 m in 3 s: the humanoid's pelvis covers the scaled distance of the source root
    src = clip_02_01.to_z_up().root_translation[walk_02_01.frames]
    scale = walk_02_01.report["scale"]
    d_src = np.linalg.norm(src[-1, :2] - src[0, :2]) * scale
    d_hum = np.linalg.norm(walk_02_01.qpos[-1, :2] - walk_02_01.qpos[0, :2])
    assert d_src > 1.0
    assert d_hum == pytest.approx(d_src, abs=0.05)


def test_joint_limits_never_exceeded(cmu: Path) -> None:
    from simgen.mocap.bvh import read_bvh
    from simgen.retarget import ik

    clip = read_bvh(cmu / "mb_friendly" / "05_06.bvh")  # dance: large ranges of motion
    body = sample_body(11)
    traj = retarget_clip(clip, body, frames=np.arange(0, 360, 6))
    model = ik.ik_model(body)
    lo, hi = np.asarray(model.jnt_range)[1:, 0], np.asarray(model.jnt_range)[1:, 1]
    hinges = traj.qpos[:, 7:]
    assert np.all(hinges >= lo - 1e-9) and np.all(hinges <= hi + 1e-9)
    assert np.any(np.isclose(hinges, lo, atol=1e-3) | np.isclose(hinges, hi, atol=1e-3))  # limits were active


def test_bvh_and_amc_of_01_01_agree(cmu: Path) -> None:
    from simgen.mocap.amc import read_amc
    from simgen.mocap.bvh import read_bvh

    amc = read_amc(cmu / "asf_amc" / "01_01.amc", cmu / "asf_amc" / "01.asf")
    bvh = read_bvh(cmu / "mb_friendly" / "01_01.bvh")
    body = sample_body(3)
    frames = np.arange(0, 360, 6)
    ta = retarget_clip(amc, body, frames=frames)
    tb = retarget_clip(bvh, body, frames=frames + 1)  # the BVH has an extra T-pose frame 0
    assert (ta.rig, tb.rig) == ("cmu_asf", "cmu_mb")
    diff = np.linalg.norm(ta.landmarks - tb.landmarks, axis=-1) * 1000.0
    assert diff.mean() <= 20.0
    # and the agreement is not trivial: the motion itself moves the landmarks far more than that
    assert np.linalg.norm(ta.landmarks[-1] - ta.landmarks[0], axis=-1).mean() > 0.3


def test_procedural_walk_keeps_its_direction(walk_clip) -> None:
    traj = retarget_clip(walk_clip, sample_body(5))
    r = traj.report
    assert r["rig"] == "builtin"
    assert r["mean_joint_error_mm"] <= 20.0
    # pelvis forward (pelvis frame x axis) vs the horizontal velocity of the root
    w, x, y, z = traj.qpos[:, 3:7].T
    fwd = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y + w * z)], axis=1)
    vel = np.gradient(traj.qpos[:, :2], traj.times, axis=0)
    vel_dir = vel.mean(axis=0) / np.linalg.norm(vel.mean(axis=0))
    fwd_mean = fwd.mean(axis=0) / np.linalg.norm(fwd.mean(axis=0))
    angle = np.degrees(np.arccos(np.clip(fwd_mean @ vel_dir, -1, 1)))
    assert angle < 10.0
    heading = np.degrees(np.arctan2(vel_dir[1], vel_dir[0]))
    assert heading == pytest.approx(60.0, abs=5.0)


def test_head_follows_the_source_head() -> None:
    import mujoco

    from simgen.humanoid.frames import body_forward, head_forward
    from simgen.mocap.procedural import MOTIONS
    from simgen.retarget import ik

    clip = MOTIONS["look_around"](seed=2, duration=3.0)
    traj = retarget_clip(clip, BodyParams(), frames=np.arange(0, clip.num_frames, 2))
    r = traj.report
    assert r["head_orientation_error_deg"] <= 5.0 and r["head_forward_error_deg"] <= 5.0
    # the head really turns relative to the body in this clip, so matching it is not trivial
    model = ik.ik_model(BodyParams())
    data = mujoco.MjData(model)
    rel = []
    for q in traj.qpos:
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        rel.append(np.degrees(np.arccos(np.clip(body_forward(model, data, "") @ head_forward(model, data, ""), -1, 1))))
    assert max(rel) > 20.0


def test_deterministic_and_frame_selection(walk_clip) -> None:
    frames = np.arange(0, walk_clip.num_frames, 3)
    a = retarget_clip(walk_clip, BodyParams(), frames=frames)
    b = retarget_clip(walk_clip, BodyParams(), frames=frames)
    np.testing.assert_array_equal(a.qpos, b.qpos)
    np.testing.assert_array_equal(a.frames, frames)
    np.testing.assert_allclose(a.times, frames / walk_clip.fps)
    assert a.fps == pytest.approx(walk_clip.fps / 3)
    with pytest.raises(ValueError, match="strictly increasing"):
        retarget_clip(walk_clip, BodyParams(), frames=np.array([3, 1]))
    with pytest.raises(ValueError, match="must lie in"):
        retarget_clip(walk_clip, BodyParams(), frames=np.array([0, 10_000]))
