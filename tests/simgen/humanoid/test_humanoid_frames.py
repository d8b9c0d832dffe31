import math

import mujoco
import numpy as np
import pytest

from pedrec.skeleton import JOINT_INDEX
from simgen.humanoid.bodies.lofted.params import sample_body
from simgen.humanoid.frames import body_forward, body_up, head_forward, head_up, pedrec_joints_world
from simgen.humanoid.joints import HINGE_NAMES, hinge_qpos_addresses
from simgen.humanoid.mjcf import add_actor, build_model, scene_spec

P = "person/"


@pytest.fixture(scope="module")
def model():
    return build_model(sample_body(2))


def _yaw(v):
    return math.degrees(math.atan2(v[1], v[0]))


def _set_root_yaw(data, deg):
    h = math.radians(deg) / 2
    data.qpos[3:7] = [math.cos(h), 0.0, 0.0, math.sin(h)]


def test_rest_pose_faces_plus_x(model):
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(body_forward(model, data, P), [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(head_forward(model, data, P), [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(body_up(model, data, P), [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(head_up(model, data, P), [0, 0, 1], atol=1e-12)


@pytest.mark.parametrize("deg", [-135.0, -30.0, 17.0, 90.0, 179.0])
def test_forward_rotates_exactly_with_the_root_yaw(model, deg):
    data = mujoco.MjData(model)
    _set_root_yaw(data, deg)
    mujoco.mj_forward(model, data)
    assert _yaw(body_forward(model, data, P)) == pytest.approx(deg, abs=1e-9)
    assert _yaw(head_forward(model, data, P)) == pytest.approx(deg, abs=1e-9)
    assert np.linalg.norm(body_forward(model, data, P)) == pytest.approx(1.0)


@pytest.mark.parametrize("deg", [-60.0, 25.0, 45.0])
def test_head_forward_follows_the_neck_rotation_only(model, deg):
    data = mujoco.MjData(model)
    _set_root_yaw(data, 30.0)
    adr = dict(zip(HINGE_NAMES, hinge_qpos_addresses(model, P), strict=True))
    data.qpos[adr["neck_rot"]] = math.radians(deg)
    mujoco.mj_forward(model, data)
    assert _yaw(body_forward(model, data, P)) == pytest.approx(30.0, abs=1e-9)
    assert _yaw(head_forward(model, data, P)) == pytest.approx(30.0 + deg, abs=1e-9)
    # nodding (neck flex) tilts the face down; hinges compose as R_flex R_lat R_rot (flex outermost)
    data.qpos[adr["neck_flex"]] = math.radians(40.0)
    mujoco.mj_forward(model, data)
    expected = -math.sin(math.radians(40.0)) * math.cos(math.radians(deg))
    assert head_forward(model, data, P)[2] == pytest.approx(expected, abs=1e-9)


def test_face_features_lie_in_front_of_the_head_frame(model):
    data = mujoco.MjData(model)
    _set_root_yaw(data, 70.0)
    mujoco.mj_forward(model, data)
    head = model.body(f"{P}head").id
    r, o = data.xmat[head].reshape(3, 3), data.xpos[head]
    local = (pedrec_joints_world(model, data, P) - o) @ r  # head-frame coordinates
    hh = local[JOINT_INDEX["head_upper"], 2]
    for name in ("nose", "left_eye", "right_eye"):
        assert local[JOINT_INDEX[name], 0] > 0.3 * hh
    assert local[JOINT_INDEX["left_eye"], 1] > 0 > local[JOINT_INDEX["right_eye"], 1]
    assert abs(local[JOINT_INDEX["left_ear"], 0]) < 0.05 * hh and local[JOINT_INDEX["left_ear"], 1] > 0.25 * hh
    hair = model.geom(f"{P}vis_hair").id
    assert ((data.geom_xpos[hair] - o) @ r)[0] < 0  # the hair sits at the back


def test_actor_yaw_from_add_actor_and_unknown_actor():
    scene = scene_spec(floor=False)
    add_actor(scene, prefix="a/", yaw_deg=-120.0)
    m = scene.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    assert _yaw(body_forward(m, d, "a/")) == pytest.approx(-120.0, abs=1e-9)
    with pytest.raises(KeyError, match="actor"):
        body_forward(m, d, "nobody/")
