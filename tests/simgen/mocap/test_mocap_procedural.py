"""Procedural motions: kinematic facts of every motion, determinism, and the committed built-in BVH files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simgen.mocap import quaternion as quat
from simgen.mocap import rig
from simgen.mocap.bvh import read_bvh
from simgen.mocap.procedural import MOTIONS, ROM_GROUPS, _style, main, rom, walk

REPO = Path(__file__).resolve().parents[3]


def _fk(clip):
    fk = clip.forward_kinematics()
    return fk, clip.end_site_positions(fk)


def _root_yaw(clip) -> np.ndarray:
    fwd = quat.to_matrix(clip.rotations[:, 0]) @ [1.0, 0.0, 0.0]
    return np.arctan2(fwd[:, 1], fwd[:, 0])


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def _ankles(clip, fk):
    return fk.positions[:, clip.index("LeftFoot")], fk.positions[:, clip.index("RightFoot")]


@pytest.mark.parametrize("name", list(MOTIONS))
def test_every_motion_is_a_labelled_clip_and_deterministic(name):
    a = MOTIONS[name](seed=3, duration=2.0, fps=30.0)
    assert a.action and a.up_axis == "z" and a.source_unit == "m"
    assert a.joint_names == rig.JOINT_NAMES and a.fps == 30.0
    if name != "rom":
        assert a.num_frames == 61
    fk, ends = _fk(a)
    assert np.all(np.isfinite(fk.positions))
    assert np.allclose(np.linalg.norm(a.rotations, axis=-1), 1.0)
    b = MOTIONS[name](seed=3, duration=2.0, fps=30.0)
    np.testing.assert_array_equal(a.rotations, b.rotations)
    np.testing.assert_array_equal(a.root_translation, b.root_translation)
    assert fk.positions[..., 2].min() > -0.01 or name == "rom"  # nothing below the floor


def test_rig_is_a_175m_cmu_like_person():
    assert {"Hips", "Spine", "Neck", "Head", "LeftShoulder", "LeftArm", "LeftForeArm", "LeftHand", "LeftFingers",
            "LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"} <= set(rig.JOINT_NAMES)  # fmt: skip
    clip = walk(duration=0.1)
    assert clip.rest_height() == pytest.approx(1.74, abs=0.005)
    fk, ends = _fk(rom(groups=["knees"])[0:1])
    assert ends[rig.JOINT_INDEX["Head"]][0, 2] == pytest.approx(1.75)
    assert {k for k in rig.LIMITS} == {j for g in ROM_GROUPS.values() for js in g for j in js}


def test_seed_changes_style():
    a, b = walk(seed=0), walk(seed=1)
    assert not np.allclose(a.rotations, b.rotations)
    np.testing.assert_allclose(a.root_translation[:, :2], b.root_translation[:, :2])  # same path and speed


@pytest.mark.parametrize(("seed", "style"), [(2, 0.3), (5, 1.0), (11, 1.0)])
def test_walk_speed_direction_and_feet(seed, style):
    clip = walk(seed=seed, duration=4.0, fps=30.0, speed=1.4, heading_deg=30.0, style=style)
    d = np.deg2rad(30.0)
    vel = np.diff(clip.root_translation[:, :2], axis=0) * clip.fps
    np.testing.assert_allclose(vel, np.tile(1.4 * np.array([np.cos(d), np.sin(d)]), (len(vel), 1)), atol=1e-9)
    np.testing.assert_allclose(_root_yaw(clip), d, atol=1e-9)
    fk, ends = _fk(clip)
    la, ra = _ankles(clip, fk)
    lb, rb = fk.positions[:, clip.index("LeftToeBase")], fk.positions[:, clip.index("RightToeBase")]
    ball = rig.ANKLE_HEIGHT + rig.OFFSETS[clip.index("LeftToeBase"), 2]
    # always at least one foot's ball on the ground (walking has double support), nothing below it
    np.testing.assert_allclose(np.minimum(lb[:, 2], rb[:, 2]), ball, atol=1e-6)
    assert min(la[:, 2].min(), ra[:, 2].min()) > rig.ANKLE_HEIGHT - 1e-6
    assert max(la[:, 2].max(), ra[:, 2].max()) < rig.ANKLE_HEIGHT + 0.12
    for e in (ends[clip.index("LeftToeBase")], ends[clip.index("RightToeBase")]):
        assert e[:, 2].min() > ball - 1e-6
    # feet alternate: fore-aft offsets from the root along the heading are in anti-phase
    fwd = np.array([np.cos(d), np.sin(d)])
    xl = (la[:, :2] - clip.root_translation[:, :2]) @ fwd
    xr = (ra[:, :2] - clip.root_translation[:, :2]) @ fwd
    assert np.corrcoef(xl, xr)[0, 1] < -0.8
    # a stance foot does not slide; the heel rises before toe-off (the foot rolls over the ball)
    for b, a in ((lb, la), (rb, ra)):
        planted = (b[1:, 2] < ball + 1e-9) & (b[:-1, 2] < ball + 1e-9)
        assert 0.5 < planted.mean() < 0.7
        assert np.abs(np.diff(b[:, :2], axis=0)[planted]).max() < 1e-9
        assert a[1:][planted, 2].max() > rig.ANKLE_HEIGHT + 0.04
    # the feet land at the person's step width either side of the path
    width = _style(seed, style)["width"]
    left = np.array([-np.sin(d), np.cos(d)])
    for b, sgn in ((lb, 1.0), (rb, -1.0)):
        planted = b[:, 2] < ball + 1e-9
        np.testing.assert_allclose((b[planted, :2] - clip.root_translation[planted, :2]) @ left, sgn * width, atol=1e-9)
    # the pelvis bobs a few centimetres
    assert 0.03 < np.ptp(clip.root_translation[:, 2]) < 0.08
    # the left arm swings with the right leg
    lw = (fk.positions[:, clip.index("LeftHand"), :2] - clip.root_translation[:, :2]) @ fwd
    assert np.corrcoef(lw, xr)[0, 1] > 0.8
    head = ends[clip.index("Head")][:, 2]
    assert 1.6 < head.min() and head.max() < 1.76


def test_walk_params_stride_and_arm_swing():
    a = walk(duration=4.0, speed=1.2, stride_length=1.2, arm_swing=0.0, style=0.0)
    b = walk(duration=4.0, speed=1.2, stride_length=1.2, arm_swing=2.0, style=0.0)

    def swing(c):
        fk = c.forward_kinematics()
        w = fk.positions[:, c.index("LeftHand"), 0] - fk.positions[:, c.index("LeftArm"), 0]
        return w.max() - w.min()

    assert swing(a) < 0.01 < 0.3 < swing(b)
    fk = a.forward_kinematics()
    lb = fk.positions[:, a.index("LeftToeBase")]
    lifted = lb[:, 2] > lb[:, 2].min() + 1e-6
    steps = np.count_nonzero(np.diff(lifted.astype(int)) == 1)  # swing phases of the left foot in 4 s
    assert steps == pytest.approx(4.0 * 1.2 / 1.2, abs=1)
    with pytest.raises(ValueError, match="speed"):
        walk(speed=0)


def test_run_has_flight_and_speed():
    clip = MOTIONS["run"](seed=0, duration=2.0, fps=60.0, speed=3.5)
    vel = np.diff(clip.root_translation[:, 0]) * clip.fps
    np.testing.assert_allclose(vel, 3.5, atol=1e-9)
    fk, _ = _fk(clip)
    la, ra = _ankles(clip, fk)
    lb, rb = fk.positions[:, clip.index("LeftToeBase")], fk.positions[:, clip.index("RightToeBase")]
    ground = lb[:, 2].min()
    flight = (lb[:, 2] > ground + 0.005) & (rb[:, 2] > ground + 0.005)
    assert 0.1 < flight.mean() < 0.4  # duty factor 0.38: both feet off the ground ~24% of the time
    assert max(la[:, 2].max(), ra[:, 2].max()) > rig.ANKLE_HEIGHT + 0.15


@pytest.mark.parametrize(("name", "sign"), [("walk_circle_ccw", 1.0), ("walk_circle_cw", -1.0)])
def test_circle_radius_uniform_speed_and_tangent_heading(name, sign):
    clip = MOTIONS[name](seed=1, duration=6.0, fps=30.0, radius=2.5, speed=1.25)
    xy = clip.root_translation[:, :2]
    np.testing.assert_allclose(np.linalg.norm(xy, axis=1), 2.5, atol=1e-9)
    theta = np.unwrap(np.arctan2(xy[:, 1], xy[:, 0]))
    omega = np.diff(theta) * clip.fps
    np.testing.assert_allclose(omega, sign * 1.25 / 2.5, atol=1e-9)  # uniform, signed (ccw > 0 seen from +z)
    np.testing.assert_allclose(_wrap(_root_yaw(clip) - (theta + sign * np.pi / 2)), 0.0, atol=1e-9)
    vel = np.gradient(xy, axis=0)
    vel_yaw = np.arctan2(vel[1:-1, 1], vel[1:-1, 0])
    np.testing.assert_allclose(_wrap(vel_yaw - _root_yaw(clip)[1:-1]), 0.0, atol=1e-3)
    assert clip.action == "walk_circle" and clip.meta["clockwise"] == (sign < 0)


def test_turn_in_place():
    clip = MOTIONS["turn_in_place"](duration=3.0, fps=30.0, rate_deg=-60.0)
    np.testing.assert_allclose(clip.root_translation[:, :2], 0.0)
    yaw = np.unwrap(_root_yaw(clip))
    np.testing.assert_allclose(np.diff(yaw) * clip.fps, np.deg2rad(-60.0), atol=1e-9)
    fk, _ = _fk(clip)
    la, ra = _ankles(clip, fk)
    assert la[:, 2].max() > rig.ANKLE_HEIGHT + 0.03 and ra[:, 2].max() > rig.ANKLE_HEIGHT + 0.03
    assert np.all((la[:, 2] < rig.ANKLE_HEIGHT + 1e-6) | (ra[:, 2] < rig.ANKLE_HEIGHT + 1e-6))


def test_stand_keeps_feet_and_root_in_place():
    clip = MOTIONS["stand"](seed=5, duration=6.0, fps=30.0)
    assert clip.action == "stand"
    assert np.abs(clip.root_translation[:, :2]).max() < 0.02
    fk, _ = _fk(clip)
    la, ra = _ankles(clip, fk)
    np.testing.assert_allclose(np.c_[la[:, 2], ra[:, 2]], rig.ANKLE_HEIGHT, atol=1e-6)
    np.testing.assert_allclose(np.diff(la, axis=0), 0.0, atol=1e-9)  # planted feet
    y, p = _head_yaw_pitch(clip)
    assert np.abs(y).max() < 15 and np.abs(p).max() < 15 and np.ptp(y) > 2


def _head_yaw_pitch(clip):
    fk = clip.forward_kinematics()
    f = fk.rotations[:, clip.index("Head")] @ [1.0, 0.0, 0.0]
    return np.degrees(np.arctan2(f[:, 1], f[:, 0])), np.degrees(np.arcsin(np.clip(f[:, 2], -1, 1)))


@pytest.mark.parametrize(("yaw", "down", "up"), [(70.0, 45.0, 30.0), (50.0, 30.0, 20.0)])
def test_look_around_head_ranges(yaw, down, up):
    clip = MOTIONS["look_around"](seed=4, duration=8.0, fps=30.0, yaw_range_deg=yaw, pitch_down_deg=down,
                                  pitch_up_deg=up)  # fmt: skip
    y, p = _head_yaw_pitch(clip)
    assert y.max() == pytest.approx(yaw, abs=0.5) and y.min() == pytest.approx(-yaw, abs=0.5)
    assert p.min() == pytest.approx(-down, abs=0.5) and p.max() == pytest.approx(up, abs=0.5)
    # looking down at the phone raises the right hand in front of the body
    fk = clip.forward_kinematics()
    hand = fk.positions[:, clip.index("RightHand")]
    assert hand[np.argmin(p), 0] > 0.25 and hand[np.argmin(p), 2] > 0.95
    assert hand[np.argmax(np.abs(y)), 0] < 0.1


def test_look_around_seed_picks_the_side_checked_first():
    firsts = set()
    for seed in range(6):
        y, _ = _head_yaw_pitch(MOTIONS["look_around"](seed=seed))
        firsts.add(np.sign(y[np.argmax(np.abs(y) > 30)]))
    assert firsts == {-1.0, 1.0}


@pytest.mark.parametrize("side", ["right", "left"])
def test_wave_raises_the_hand_above_the_head(side):
    clip = MOTIONS["wave"](seed=0, duration=4.0, fps=30.0, side=side, wave_hz=1.5)
    fk, ends = _fk(clip)
    cap = "Right" if side == "right" else "Left"
    wrist = fk.positions[:, clip.index(f"{cap}Hand")]
    crown = ends[clip.index("Head")][:, 2]
    late = clip.times > 1.0
    assert np.all(wrist[late, 2] > crown[late])
    assert (wrist[late, 1].mean() < 0) == (side == "right")
    y = wrist[late, 1] - wrist[late, 1].mean()
    crossings = np.count_nonzero(np.diff(np.sign(y)) != 0)
    assert crossings == pytest.approx(2 * 1.5 * late.sum() / clip.fps, abs=1.5)


def test_hitchhike_arm_out_thumb_up_looking_at_traffic():
    clip = MOTIONS["hitchhike"](seed=0, duration=3.0, fps=30.0)
    fk, ends = _fk(clip)
    late = clip.times > 1.0
    shoulder = fk.positions[late, clip.index("RightArm")]
    wrist = fk.positions[late, clip.index("RightHand")]
    assert np.all(wrist[:, 1] < shoulder[:, 1] - 0.45)  # out to the right side
    assert np.all(np.abs(wrist[:, 2] - shoulder[:, 2]) < 0.2)  # about shoulder height
    k = clip.index("RightThumb")
    assert np.all(ends[k][late, 2] - fk.positions[late, k, 2] > 0.03)  # thumb points up
    y, _ = _head_yaw_pitch(clip)
    assert y[late].max() < -30  # looking right, toward the traffic
    other = fk.positions[late, clip.index("LeftHand")]
    assert np.all(other[:, 2] < 1.0)


def test_rom_sweeps_reach_every_limit_exactly():
    clip = rom(fps=30.0, seconds_per_sweep=0.8)
    segs = clip.meta["segments"]
    covered = set()
    for s in segs:
        n = s["last"] - s["first"] + 1
        assert (n - 1) % 4 == 0
        for j in s["joints"]:
            lo, hi = rig.LIMITS[j][s["axis"]]
            k = clip.index(j)
            q = clip.rotations[s["first"] : s["last"] + 1, k]
            ax = "xyz".index(s["axis"])
            ang = np.degrees(2 * np.arctan2(q[:, 1 + ax], q[:, 0]))
            np.testing.assert_allclose(np.delete(q[:, 1:], ax, axis=1), 0.0, atol=1e-12)  # a single-axis sweep
            assert ang[(n - 1) // 4] == pytest.approx(lo, abs=1e-6)
            assert ang[3 * (n - 1) // 4] == pytest.approx(hi, abs=1e-6)
            assert ang.min() == pytest.approx(lo, abs=1e-6) and ang.max() == pytest.approx(hi, abs=1e-6)
            assert ang[0] == pytest.approx(0.0, abs=1e-9) and ang[-1] == pytest.approx(0.0, abs=1e-9)
            covered.add((j, s["axis"]))
    assert covered == {(j, a) for j, lim in rig.LIMITS.items() for a in lim}
    assert rom(duration=11.0, groups=["knees", "head"]).num_frames == 5 * (4 * round(11.0 / 5 * 30 / 4) + 1)
    with pytest.raises(ValueError, match="unknown ROM group"):
        rom(groups=["tail"])


@pytest.mark.parametrize("name", list(MOTIONS))
def test_committed_bvh_files_match_the_generators(name):
    """mocap/<name>.bvh is `python -m simgen.mocap.procedural --out mocap/` output (cm, Y-up)."""
    path = REPO / "mocap" / f"{name}.bvh"
    back = read_bvh(path)
    assert back.source_unit == "cm"
    back = back.to_z_up()
    clip = MOTIONS[name](seed=0, fps=30.0)
    assert back.joint_names == clip.joint_names and back.num_frames == clip.num_frames
    assert 1.0 < clip.duration <= 32.0 and path.stat().st_size < 300_000
    err = np.abs(back.forward_kinematics().positions - clip.forward_kinematics().positions).max()
    assert err < 1e-4


def test_cli_writes_every_motion(tmp_path):
    assert main(["--out", str(tmp_path), "--fps", "10"]) == 0
    assert sorted(p.stem for p in tmp_path.glob("*.bvh")) == sorted(MOTIONS)
    assert read_bvh(tmp_path / "wave.bvh").fps == pytest.approx(10.0)


def test_trip_and_fall_walks_then_lies_prone_on_the_ground():
    clip = MOTIONS["trip_and_fall"](seed=2, duration=4.0, fps=30.0, speed=1.2, trip_time=1.5, fall_time=0.9)
    assert clip.action == "trip"
    t = clip.times
    vel = np.diff(clip.root_translation[:, 0]) * clip.fps
    np.testing.assert_allclose(vel[t[1:] <= 1.5], 1.2, atol=1e-9)  # walking before the trip
    fk, ends = _fk(clip)
    low = np.minimum(fk.positions[..., 2].min(1), np.min([e[:, 2] for e in ends.values()], axis=0))
    assert low.min() > -1e-9  # nothing goes below the ground
    down = t >= 2.4
    np.testing.assert_allclose(low[down], 0.0, atol=1e-9)  # resting on the ground
    np.testing.assert_allclose(np.diff(clip.root_translation[down], axis=0), 0.0, atol=1e-12)
    up = quat.to_matrix(clip.rotations[:, 0]) @ [0.0, 0.0, 1.0]
    assert up[-1] @ [1.0, 0.0, 0.0] > 0.99  # the body axis points forward: prone
    assert np.all(fk.positions[down][..., 2] < 0.5)
    assert ends[clip.index("Head")][-1, 0] > clip.root_translation[-1, 0] + 0.5


@pytest.mark.parametrize("name", ["walk_circle_cw", "trip_and_fall"])
def test_procedural_clip_bvh_round_trip(tmp_path, name):
    from simgen.mocap.bvh import write_bvh

    clip = MOTIONS[name](seed=7, duration=2.0)
    back = read_bvh(write_bvh(clip, tmp_path / "c.bvh")).to_z_up()
    err = np.abs(back.forward_kinematics().positions - clip.forward_kinematics().positions).max()
    assert err < 1e-6
    assert back.end_sites.keys() == clip.end_sites.keys()
    for k, v in clip.end_sites.items():
        np.testing.assert_allclose(back.end_sites[k], v, atol=1e-9)
