import dataclasses
import math

import mujoco
import numpy as np
import pytest

from pedrec.skeleton import JOINT_INDEX, JOINT_NAMES
from simgen.humanoid.bodies.lofted.params import BodyParams, dimensions, sample_body
from simgen.humanoid.frames import actor_geom_ids, pedrec_joints_world
from simgen.humanoid.joints import ACTOR_NQ, HINGE_NAMES, NUM_HINGES, actor_qpos_slice, hinge_qpos_addresses
from simgen.humanoid.mjcf import COLLISION_GROUP, VISUAL_GROUP, add_actor, build_model, humanoid_xml, scene_spec

P = "person/"


def _rest(model):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    return data


def _lowest_collision_point(model, data, actor):
    zs = []
    for g in actor_geom_ids(model, actor, COLLISION_GROUP):
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            corners = (
                np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * model.geom_size[g]
            )
            zs.append((data.geom_xpos[g] + corners @ data.geom_xmat[g].reshape(3, 3).T)[:, 2].min())
    return min(zs)


@pytest.mark.parametrize("height", [1.0, 1.45, 1.75, 2.1])
def test_bodies_over_the_height_range_stand_on_the_floor(height):
    body = BodyParams(
        height=height, head_ratio=0.18 if height < 1.2 else 0.13, leg_ratio=0.46 if height < 1.2 else 0.52
    )
    model = build_model(body)
    data = _rest(model)
    assert model.nq == ACTOR_NQ
    assert _lowest_collision_point(model, data, P) == pytest.approx(0.0, abs=1e-6)
    # the visual shoe soles touch the floor too (4 mm inside it, so no gap shows)
    vis = actor_geom_ids(model, P, VISUAL_GROUP)
    lowest = min(data.geom_xpos[g][2] - model.geom_rbound[g] for g in vis)
    assert lowest < 0.0
    joints = pedrec_joints_world(model, data, P)
    assert joints[JOINT_INDEX["head_upper"], 2] == pytest.approx(height, abs=0.02 * height)
    assert joints[JOINT_INDEX["hip_center"], 2] == pytest.approx(body.leg_ratio * height)
    assert 0.0 < joints[JOINT_INDEX["left_ankle"], 2] < 0.1 * height


def test_all_26_pedrec_sites_exist_and_are_anatomical():
    model = build_model()
    data = _rest(model)
    for name in JOINT_NAMES:
        assert model.site(f"{P}pedrec_{name}").id >= 0
    j = pedrec_joints_world(model, data, P)
    z = {n: j[JOINT_INDEX[n], 2] for n in JOINT_NAMES}
    order = [
        "left_foot_end",
        "left_ankle",
        "left_knee",
        "left_hip",
        "spine_center",
        "neck",
        "head_lower",
        "nose",
        "left_eye",
        "head_upper",
    ]
    assert all(z[a] < z[b] for a, b in zip(order, order[1:], strict=False)), z
    assert z["left_hand_end"] < z["left_wrist"] < z["left_elbow"] < z["left_shoulder"]
    # facing +x: face joints and toes in front, ears at the sides; left is +y
    x = {n: j[JOINT_INDEX[n], 0] for n in JOINT_NAMES}
    assert x["nose"] > x["left_eye"] > x["left_ear"] and x["left_foot_end"] > x["left_ankle"] + 0.1
    for name in JOINT_NAMES:
        if name.startswith("left_"):
            left, right = j[JOINT_INDEX[name]], j[JOINT_INDEX["right_" + name[5:]]]
            assert left[1] > 0.0
            np.testing.assert_allclose(left * [1, -1, 1], right, atol=1e-9)
    hip_center = j[JOINT_INDEX["hip_center"]]
    np.testing.assert_allclose(hip_center, 0.5 * (j[JOINT_INDEX["left_hip"]] + j[JOINT_INDEX["right_hip"]]), atol=1e-9)


def test_sites_scale_with_height():
    small = BodyParams(height=1.2)
    tall = dataclasses.replace(small, height=2.0)
    js = pedrec_joints_world(m := build_model(small), _rest(m), P)
    jt = pedrec_joints_world(m := build_model(tall), _rest(m), P)
    np.testing.assert_allclose(jt, js * (2.0 / 1.2), atol=1e-9)


def test_joint_layout_and_limits():
    body = sample_body(3)
    model = build_model(body)
    assert NUM_HINGES == 40
    assert actor_qpos_slice(model, P) == slice(0, ACTOR_NQ)
    np.testing.assert_array_equal(hinge_qpos_addresses(model, P), np.arange(7, 7 + NUM_HINGES))
    assert model.jnt_type[model.joint(f"{P}root").id] == mujoco.mjtJoint.mjJNT_FREE
    for name in HINGE_NAMES:
        j = model.joint(f"{P}{name}")
        assert model.jnt_type[j.id] == mujoco.mjtJoint.mjJNT_HINGE
        assert model.jnt_limited[j.id]
        key = name.removeprefix("left_").removeprefix("right_")
        np.testing.assert_allclose(model.jnt_range[j.id], np.radians(body.joint_limits[key]))


def test_masses_are_anthropometric():
    body = sample_body(5)
    model = build_model(body)
    root = model.body(f"{P}pelvis").id
    assert model.body_subtreemass[root] == pytest.approx(body.mass, rel=1e-6)
    assert model.body_mass[model.body(f"{P}left_thigh").id] == pytest.approx(0.1 * body.mass)
    assert np.all(model.body_inertia[1:] > 0)


def test_hinge_signs_follow_the_documented_convention():
    model = build_model()
    data = mujoco.MjData(model)
    i = {n: int(a) for n, a in zip(HINGE_NAMES, hinge_qpos_addresses(model, P), strict=True)}
    data.qpos[i["left_hip_flex"]] = data.qpos[i["right_hip_flex"]] = math.radians(60)
    data.qpos[i["left_elbow_flex"]] = math.radians(90)
    data.qpos[i["right_shoulder_abd"]] = math.radians(90)
    mujoco.mj_forward(model, data)
    j = pedrec_joints_world(model, data, P)
    assert j[JOINT_INDEX["left_knee"], 0] > 0.2 and j[JOINT_INDEX["right_knee"], 0] > 0.2  # thighs forward
    assert j[JOINT_INDEX["left_wrist"], 0] > j[JOINT_INDEX["left_elbow"], 0] + 0.15  # forearm forward
    assert j[JOINT_INDEX["right_wrist"], 1] < j[JOINT_INDEX["right_shoulder"], 1] - 0.3  # arm out to the right


def test_passive_humanoid_falls_and_lands_on_the_floor():
    model = build_model(sample_body(11))
    data = mujoco.MjData(model)
    data.qpos[2] += 0.05
    mujoco.mj_forward(model, data)
    z0 = data.xpos[model.body(f"{P}pelvis").id][2]
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    z1 = data.xpos[model.body(f"{P}pelvis").id][2]
    assert np.all(np.isfinite(data.qpos))
    assert 0.03 < z1 < z0 - 0.05  # collapsed, but resting on the floor, not through it
    assert _lowest_collision_point(model, data, P) > -0.03


def test_several_actors_share_a_scene_with_prefixes():
    scene = scene_spec()
    add_actor(scene, sample_body(1), prefix="p0/", pos=(0.0, -1.0))
    add_actor(scene, sample_body(2), prefix="p1/", pos=(0.0, 1.0), yaw_deg=90.0)
    model = scene.compile()
    data = _rest(model)
    assert model.nq == 2 * ACTOR_NQ
    assert actor_qpos_slice(model, "p1/") == slice(ACTOR_NQ, 2 * ACTOR_NQ)
    assert pedrec_joints_world(model, data, "p0/")[JOINT_INDEX["hip_center"], 1] == pytest.approx(-1.0)
    assert pedrec_joints_world(model, data, "p1/")[JOINT_INDEX["hip_center"], 1] == pytest.approx(1.0)
    assert not set(actor_geom_ids(model, "p0/")) & set(actor_geom_ids(model, "p1/"))
    with pytest.raises(ValueError, match="prefix"):
        add_actor(scene, prefix="p2")


def test_mjcf_text_round_trips():
    xml = humanoid_xml(sample_body(4))
    assert "<freejoint" in xml or 'type="free"' in xml
    model = mujoco.MjModel.from_xml_string(xml)
    assert model.nq == ACTOR_NQ
    assert model.nsite == 26
    assert model.nmeshvert < 5000  # modest meshes: rendering cost grows with them
    assert dimensions(sample_body(4)).height == sample_body(4).height


def test_limits_stay_in_radians_when_attached_to_a_degree_spec():
    scene = mujoco.MjSpec()  # MjSpec defaults to degrees; the actor's own compiler setting must win
    assert scene.compiler.degree
    add_actor(scene, prefix="a/")
    model = scene.compile()
    np.testing.assert_allclose(model.jnt_range[model.joint("a/left_knee_flex").id], np.radians([-5.0, 150.0]))


def test_importing_the_package_does_not_import_mujoco():
    import subprocess
    import sys

    code = "import sys, simgen.humanoid, simgen.render.backend; print('mujoco' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


@pytest.mark.parametrize(
    "kw",
    [
        {"height": 1.0, "bmi": 45.0, "shoulder_width": 0.17, "hip_width": 0.15},
        {"height": 2.1, "bmi": 13.0, "shoulder_width": 0.28, "hip_width": 0.07},
        {"height": 1.0, "bmi": 13.0, "shoulder_width": 0.28, "hip_width": 0.15},
        {"height": 2.1, "bmi": 45.0, "shoulder_width": 0.17, "hip_width": 0.07},
    ],
)
def test_extreme_bodies_compile_with_the_right_mass(kw):
    body = BodyParams(**kw)
    model = build_model(body)
    assert model.body_subtreemass[model.body(f"{P}pelvis").id] == pytest.approx(body.bmi * body.height**2)
    assert _lowest_collision_point(model, _rest(model), P) == pytest.approx(0.0, abs=1e-6)
