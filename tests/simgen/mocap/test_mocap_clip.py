"""Clip model: forward kinematics, time operations, axis conversion, unit detection."""

from __future__ import annotations

import numpy as np
import pytest

from simgen.mocap import quaternion as quat
from simgen.mocap.clip import UNIT_SCALES, Z_UP_FROM_Y_UP, Clip, detect_unit


def _chain(rot_deg: list[float], fps: float = 10.0) -> Clip:
    """Root -> a (1 m along +x) -> b (0.5 m along +x), a rotating about z by rot_deg per frame."""
    t = len(rot_deg)
    rot = np.tile(quat.IDENTITY, (t, 3, 1))
    rot[:, 1] = quat.from_axis_angle([0, 0, 1], np.deg2rad(rot_deg))
    return Clip(
        joint_names=["root", "a", "b"],
        parents=[-1, 0, 1],
        offsets=[[0, 0, 0], [1, 0, 0], [0.5, 0, 0]],
        rotations=rot,
        root_translation=np.column_stack([np.arange(t, dtype=float), np.zeros(t), np.zeros(t)]),
        fps=fps,
        up_axis="z",
        end_sites={2: [0.25, 0, 0]},
    )


def test_forward_kinematics_of_a_known_chain():
    clip = _chain([0.0, 90.0])
    fk = clip.forward_kinematics()
    np.testing.assert_allclose(fk.positions[0], [[0, 0, 0], [1, 0, 0], [1.5, 0, 0]], atol=1e-12)
    # frame 1: root at x=1, joint a rotated 90 deg about z swings b to +y
    np.testing.assert_allclose(fk.positions[1], [[1, 0, 0], [2, 0, 0], [2, 0.5, 0]], atol=1e-12)
    np.testing.assert_allclose(clip.end_site_positions(fk)[2][1], [2, 0.75, 0], atol=1e-12)
    np.testing.assert_allclose(fk.quaternions()[1, 2], quat.from_axis_angle([0, 0, 1], np.pi / 2), atol=1e-12)


def test_resample_slerps_rotations_and_lerps_translation():
    clip = _chain([0.0, 90.0], fps=1.0)
    up = clip.resample(4.0)
    assert up.num_frames == 5 and up.fps == 4.0
    np.testing.assert_allclose(up.root_translation[:, 0], [0, 0.25, 0.5, 0.75, 1.0], atol=1e-12)
    angles = 2 * np.degrees(np.arctan2(up.rotations[:, 1, 3], up.rotations[:, 1, 0]))
    np.testing.assert_allclose(angles, [0, 22.5, 45, 67.5, 90], atol=1e-9)
    back = up.resample(1.0)
    np.testing.assert_allclose(back.rotations, clip.rotations, atol=1e-12)


def test_slicing_and_time_slices():
    clip = _chain(list(np.linspace(0, 90, 10)))
    part = clip[2:8:2]
    assert part.num_frames == 3 and part.fps == 5.0
    np.testing.assert_allclose(part.root_translation[:, 0], [2, 4, 6])
    ts = clip.slice_time(0.3, 0.6)
    np.testing.assert_allclose(ts.root_translation[:, 0], [3, 4, 5])
    with pytest.raises(TypeError):
        clip[3]
    with pytest.raises(ValueError, match="no frames"):
        clip.slice_time(5.0, 6.0)


def test_z_up_axis_map_is_a_proper_rotation_and_commutes_with_fk():
    assert np.isclose(np.linalg.det(Z_UP_FROM_Y_UP), 1.0)
    np.testing.assert_allclose(Z_UP_FROM_Y_UP @ [0, 1, 0], [0, 0, 1])  # Y up -> Z up
    np.testing.assert_allclose(Z_UP_FROM_Y_UP @ [0, 0, 1], [1, 0, 0])  # BVH forward (+z) -> MuJoCo +x
    np.testing.assert_allclose(Z_UP_FROM_Y_UP @ [1, 0, 0], [0, 1, 0])  # subject's left (+x) -> +y
    rng = np.random.default_rng(0)
    rot = quat.normalize(rng.normal(size=(4, 3, 4)))
    clip = Clip(["r", "a", "b"], [-1, 0, 1], rng.normal(size=(3, 3)), rot, rng.normal(size=(4, 3)), 30.0, up_axis="y")
    z = clip.to_z_up()
    assert z.up_axis == "z" and z.to_z_up() is z
    np.testing.assert_allclose(
        z.forward_kinematics().positions, clip.forward_kinematics().positions @ Z_UP_FROM_Y_UP.T, atol=1e-12
    )
    back = z.to_y_up().forward_kinematics().positions
    np.testing.assert_allclose(back, clip.forward_kinematics().positions, atol=1e-12)


def test_rest_height_and_scaling():
    clip = _chain([0.0])
    clip.up_axis = "y"
    assert clip.rest_height() == pytest.approx(0.0)
    assert clip.scaled(2.0).forward_kinematics().positions[0, 2, 0] == pytest.approx(3.0)


@pytest.mark.parametrize(
    ("extent", "unit"), [(1.75, "m"), (175.0, "cm"), (1750.0, "mm"), (68.0, "inch"), (31.0, "cmu"), (26.0, "cmu")]
)
def test_detect_unit(extent, unit):
    assert detect_unit(extent) == unit
    assert 1.2 < extent * UNIT_SCALES[unit] < 2.3


def test_clip_validation_errors():
    good = _chain([0.0, 1.0])
    with pytest.raises(ValueError, match="topologically"):
        Clip(["a", "b"], [1, -1], np.zeros((2, 3)), good.rotations[:, :2], good.root_translation, 30)
    with pytest.raises(ValueError, match="unique"):
        Clip(["a", "a"], [-1, 0], np.zeros((2, 3)), good.rotations[:, :2], good.root_translation, 30)
    with pytest.raises(ValueError, match="rotations"):
        Clip(["a"], [-1], np.zeros((1, 3)), good.rotations, good.root_translation, 30)
    with pytest.raises(ValueError, match="fps"):
        Clip(["a"], [-1], np.zeros((1, 3)), good.rotations[:, :1], good.root_translation, 0)
    with pytest.raises(KeyError, match="nope"):
        good.index("nope")
