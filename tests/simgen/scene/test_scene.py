"""Scene pieces: scenario configs, world sampling, trajectory placement, physics falls, scenario plans."""

import mujoco
import numpy as np
import pytest

from pedrec.config import ConfigError
from simgen.generate.plan import ACTIONS, plan_episode
from simgen.humanoid.bodies.anny import sample_anny_body
from simgen.humanoid.bodies.lofted.params import sample_body
from simgen.humanoid.frames import body_forward
from simgen.humanoid.joints import actor_qpos_slice
from simgen.humanoid.mjcf import COLLISION_GROUP, build_model
from simgen.mocap.procedural import MOTIONS
from simgen.retarget.ik import lowest_point_z
from simgen.scene.actors import place, retarget_frames
from simgen.scene.physics import fall_model, simulate_fall
from simgen.scene.scenario_config import load_scenario
from simgen.scene.world import SIDEWALK_HEIGHT, EnvironmentParams, sample_environment, sample_props


@pytest.mark.parametrize("name", ["rom", "circle", "c01"])
def test_builtin_scenarios_load(name):
    cfg = load_scenario(name)
    assert cfg.name == name and cfg.kind == name and cfg.shards >= 1


def test_scenario_errors_name_the_key(tmp_path):
    with pytest.raises(ConfigError, match="camera.distance_m: low 9.0 is above high 3.0"):
        load_scenario("circle", ["camera.distance_m=[9, 3]"])
    with pytest.raises(ConfigError, match="render.width: 8 is below the minimum 32"):
        load_scenario("circle", ["render.width=8"])
    bad = tmp_path / "s.yaml"
    bad.write_text("name: x\nkind: rocket\n")
    with pytest.raises(ConfigError, match=r"s.yaml: kind: must be one of"):
        load_scenario(bad)
    with pytest.raises(FileNotFoundError, match="unknown scenario 'nope'; known: c01, circle, rom"):
        load_scenario("nope")


def test_environment_sampling_is_deterministic_and_keeps_clear():
    a = sample_environment(np.random.default_rng(4), "street", props={"car": 6, "pole": 4})
    b = sample_environment(np.random.default_rng(4), "street", props={"car": 6, "pole": 4})
    assert a == b
    assert {p.kind for p in a.props} == {"car", "pole"}
    clear = [(0.0, -2.5, 4.0)]
    props = sample_props(np.random.default_rng(1), a, {"car": 8, "pole": 8, "bin": 4}, 30.0, clear)
    assert props and all(np.hypot(p.x, p.y + 2.5) > 4.0 for p in props)
    assert a.ground_height(0.0, a.road_width / 2 + 0.5) == SIDEWALK_HEIGHT and a.ground_height(0.0, 0.0) == 0.0
    with pytest.raises(ValueError, match="unknown layout 'moon'"):
        sample_environment(np.random.default_rng(0), "moon")
    with pytest.raises(ValueError, match=r"unknown prop kind\(s\) \['ufo'\]"):
        sample_props(np.random.default_rng(0), EnvironmentParams(), {"ufo": 1}, 10.0, [])


def test_place_rotates_and_translates_trajectories():
    body = sample_body(2)
    model = build_model(body)
    data = mujoco.MjData(model)
    sl = actor_qpos_slice(model, "person/")
    q = np.tile(model.qpos0[sl], (2, 1))
    q[1, 0] += 1.0  # walks 1 m along +x
    moved = place(q, 90.0, np.array([5.0, 2.0, 0.0]))
    np.testing.assert_allclose(moved[:, :2], [[5.0 - q[0, 1], 2.0 + q[0, 0]], [5.0 - q[1, 1], 2.0 + q[1, 0]]])
    data.qpos[sl] = moved[0]
    mujoco.mj_kinematics(model, data)
    np.testing.assert_allclose(body_forward(model, data, "person/"), [0.0, 1.0, 0.0], atol=1e-9)


@pytest.mark.parametrize("sampler", [sample_body, sample_anny_body], ids=["lofted", "anny"])
def test_trip_and_fall_comes_to_rest_on_the_ground(sampler):
    body = sampler(5)
    clip = MOTIONS["walk"](seed=2, duration=2.0, fps=30.0)
    walk = retarget_frames(clip, body, np.arange(0, 24, 4))
    fall = simulate_fall(body, walk, 4 / 30, 4 / 30, 24, np.random.default_rng(0))
    again = simulate_fall(body, walk, 4 / 30, 4 / 30, 24, np.random.default_rng(0))
    np.testing.assert_array_equal(fall, again)
    standing = walk[:, 2].mean()
    assert fall[-1, 2] < 0.45 * standing, "the pelvis ends near the ground"
    assert np.linalg.norm(fall[-1, :2] - walk[-1, :2]) > 0.2, "momentum carries the body forward"
    model = fall_model(body)
    data = mujoco.MjData(model)
    data.qpos[:] = fall[-1]
    mujoco.mj_kinematics(model, data)
    lowest = lowest_point_z(model, data, np.flatnonzero(model.geom_group == COLLISION_GROUP))
    assert lowest > -0.03, "no body part sinks into the floor"
    assert np.abs(np.diff(fall[-4:, :3], axis=0)).max() < 0.02, "at rest at the end"


def test_c01_plans_label_actions_and_fall():
    cfg = load_scenario("c01", ["actors.motions=[trip_fall, hitchhike]", "actors.count=[3, 3]", "frames_per_episode=8"])
    plan = plan_episode(cfg, 0, 0, 0)
    labels = {a for actor in plan.actors for a in actor.actions}
    assert labels <= set(ACTIONS) and len(plan.actors) == 3 and plan.num_frames == 8
    assert all(len(a.qpos) == 8 and len(a.actions) == 8 for a in plan.actors)
    again = plan_episode(cfg, 0, 0, 0)
    assert all(np.array_equal(a.qpos, b.qpos) for a, b in zip(plan.actors, again.actors, strict=True))
    # the camera drives along the street (x) at car height
    xs = [c.position[0] for c in plan.cameras]
    assert abs(xs[-1] - xs[0]) > 0.5 and all(1.0 <= c.position[2] <= 1.7 for c in plan.cameras)


def test_retarget_frames_accepts_repeated_frames_of_short_clips():
    body = sample_body(1)
    clip = MOTIONS["wave"](seed=0, duration=1.0, fps=30.0)
    n = clip.num_frames
    frames = np.minimum(np.arange(0, 3 * n, n // 2), n - 1)  # runs past the end: the last frame repeats
    q = retarget_frames(clip, body, frames)
    assert q.shape == (len(frames), 47)
    last = np.flatnonzero(frames == n - 1)
    assert len(last) > 1 and all(np.array_equal(q[last[0]], q[i]) for i in last)


def test_rom_plans_falls_seen_from_all_around():
    cfg = load_scenario("rom", ["actors.motions=[trip_fall]", "frames_per_episode=12", "frame_stride=4"])
    plan = plan_episode(cfg, 3, 0, 0)
    (actor,) = plan.actors
    assert actor.actions[0] == "walk" and actor.actions[-1] == "trip_fall" and len(actor.qpos) == 12
    assert actor.qpos[-1, 2] < 0.5 * actor.qpos[0, 2], "the pelvis ends near the ground"
    # the orbit cameras follow the falling hip
    for cam, q in zip(plan.cameras, actor.qpos, strict=True):
        assert np.linalg.norm(cam.position[:2] - q[:2]) <= cfg.camera.distance_m[1] + 1e-6
    again = plan_episode(cfg, 3, 0, 0)
    np.testing.assert_array_equal(again.actors[0].qpos, actor.qpos)
