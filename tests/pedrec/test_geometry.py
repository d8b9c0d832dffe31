import numpy as np
import pytest

from pedrec import geometry as g
from pedrec.skeleton import FLIP_PERMUTATION
from pedrec.skeleton import JOINT_INDEX as J


def test_angle_convention_cardinal_directions():
    cases = {
        (1, 0, 0): (90, 0),  # image-right
        (0, 0, 1): (90, 90),  # away from the camera
        (-1, 0, 0): (90, 180),  # image-left
        (0, 0, -1): (90, 270),  # towards the camera
        (0, 1, 0): (0, 0),  # straight up (azimuth pinned to 0)
    }
    for d, expect in cases.items():
        np.testing.assert_allclose(g.direction_to_angles(np.array(d, float)), expect, atol=1e-9)


def test_direction_round_trip():
    rng = np.random.default_rng(0)
    d = rng.normal(size=(1000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    a = g.direction_to_angles(d)
    assert np.all((a[:, 0] >= 0) & (a[:, 0] <= 180) & (a[:, 1] >= 0) & (a[:, 1] < 360))
    np.testing.assert_allclose(g.angles_to_direction(a), d, atol=1e-12)
    with pytest.raises(ValueError, match="zero-length"):
        g.direction_to_angles(np.zeros(3))


def test_flip_phi():
    phi = np.linspace(0, 359, 360)
    np.testing.assert_allclose(g.flip_phi(g.flip_phi(phi)), phi, atol=1e-9)
    assert g.flip_phi(90.0) == pytest.approx(90.0)
    assert g.flip_phi(270.0) == pytest.approx(270.0)
    assert g.flip_phi(0.0) == pytest.approx(180.0)
    assert g.flip_phi(30.0) == pytest.approx(150.0)
    # Flipping the direction vector and re-reading the angle agrees with flip_phi.
    d = g.angles_to_direction(np.array([[70.0, 33.0]]))
    np.testing.assert_allclose(g.direction_to_angles(g.flip_direction(d))[0], [70.0, 147.0], atol=1e-9)
    o = g.flip_orientation(np.array([[50.0, 10.0], [90.0, 200.0]]))
    np.testing.assert_allclose(o, [[50.0, 170.0], [90.0, 340.0]], atol=1e-9)


def test_flip_joints_twice_is_identity():
    rng = np.random.default_rng(1)
    j2 = rng.uniform(0, 100, size=(4, 26, 3))
    np.testing.assert_allclose(g.flip_joints_2d(g.flip_joints_2d(j2, 100), 100), j2)
    j3 = rng.normal(size=(26, 3))
    np.testing.assert_allclose(g.flip_joints_3d(g.flip_joints_3d(j3)), j3)
    flipped = g.flip_joints_2d(j2, 100)
    # left_eye (1) of the flip is the mirrored right_eye (2) of the original
    np.testing.assert_allclose(flipped[:, 1, 0], 100 - j2[:, 2, 0])
    np.testing.assert_allclose(flipped[:, 1, 2], j2[:, 2, 2])
    flags = np.arange(26) % 3 == 0
    assert np.array_equal(g.flip_joint_flags(flags), flags[FLIP_PERMUTATION])


def test_flip_mirror_matches_pixel_grid():
    # Pixel column j (centre j + 0.5) mirrors onto column W-1-j, i.e. x -> W - x.
    W = 10
    for j in range(W):
        x = j + 0.5
        mirrored = g.flip_joints_2d(np.full((26, 2), x), W)[0, 0]
        assert mirrored == pytest.approx((W - 1 - j) + 0.5)


def test_angular_error_wraps():
    assert g.angular_error(359.0, 1.0) == pytest.approx(2.0)
    assert g.angular_error(10.0, 190.0) == pytest.approx(180.0)
    assert g.angular_error(-5.0, 5.0) == pytest.approx(10.0)
    np.testing.assert_allclose(g.angular_error(np.array([0, 90]), np.array([720, 45])), [0, 45])


def test_projection_round_trip_and_convention():
    K = g.intrinsics_from_fovy(640, 480, 60.0)
    assert K[0, 2] == 320 and K[1, 2] == 240
    assert K[0, 0] == pytest.approx(240 / np.tan(np.radians(30)))
    p = np.array([[0.0, 0.0, 5000.0], [1000.0, 1000.0, 5000.0]])
    uv = g.project(p, K)
    np.testing.assert_allclose(uv[0], [320, 240])
    assert uv[1, 0] > 320 and uv[1, 1] < 240  # right and up in the scene -> right and up in the image
    np.testing.assert_allclose(g.unproject(uv, p[:, 2], K), p, atol=1e-9)


def test_mebow_and_tud():
    assert g.mebow_to_phi(0.0) == pytest.approx(90.0)
    assert g.mebow_to_phi(180.0) == pytest.approx(270.0)
    assert g.mebow_to_phi(300.0) == pytest.approx(30.0)
    np.testing.assert_allclose(g.phi_to_mebow(g.mebow_to_phi(np.arange(360.0))), np.arange(360.0), atol=1e-9)
    assert g.tud_to_phi(370.0) == pytest.approx(10.0)


def test_rotation_about_y_adds_to_phi():
    d = g.angles_to_direction(np.array([80.0, 40.0]))
    rotated = g.rotation_about_y(25.0) @ d
    np.testing.assert_allclose(g.direction_to_angles(rotated), [80.0, 65.0], atol=1e-9)


def test_allocentric_round_trip():
    centred = np.array([0.0, 0.0, 5000.0])
    assert g.camera_to_allocentric_phi(270.0, centred) == pytest.approx(270.0)
    right = np.array([5000.0, 0.0, 5000.0])  # ray azimuth 45
    assert g.ray_azimuth(right) == pytest.approx(45.0)
    assert g.camera_to_allocentric_phi(270.0, right) == pytest.approx(315.0)
    phis = np.arange(0, 360, 7.0)
    np.testing.assert_allclose(
        g.allocentric_to_camera_phi(g.camera_to_allocentric_phi(phis, right), right), phis, atol=1e-9
    )


def test_root_relative():
    j = np.random.default_rng(2).normal(size=(3, 26, 3))
    r = g.root_relative(j)
    np.testing.assert_allclose(r[:, 17], 0)
    np.testing.assert_allclose(r[:, 0] - r[:, 5], j[:, 0] - j[:, 5])


def test_pixel_ray_recovers_the_ray_of_the_projected_point():
    K = np.stack([g.intrinsics_from_fovy(480, 360, 60.0), g.intrinsics(300.0, 310.0, 250.0, 170.0)])
    points = np.array([[1800.0, -400.0, 6000.0], [-2500.0, 300.0, 9000.0]])
    rays = g.pixel_ray(np.stack([g.project(p, k) for p, k in zip(points, K, strict=True)]), K)
    np.testing.assert_allclose(rays, points / points[:, 2:], atol=1e-9)
    # so converting through the hip pixel equals converting through the 3D hip
    np.testing.assert_allclose(g.allocentric_to_camera_phi([200.0, 10.0], rays),
                               g.allocentric_to_camera_phi([200.0, 10.0], points), atol=1e-9)
    centre = g.pixel_ray(np.array([240.0, 180.0]), K[0])
    assert g.ray_azimuth(centre) == pytest.approx(90.0)


def _facing_camera_skeleton() -> np.ndarray:
    """A stick figure facing the camera (phi 270): its left side at image-right (+x), hips below the shoulders."""
    j = np.zeros((26, 3))
    j[J["left_hip"]], j[J["right_hip"]] = [90.0, 0.0, 0.0], [-90.0, 0.0, 0.0]
    j[J["left_shoulder"]], j[J["right_shoulder"]] = [180.0, 500.0, 10.0], [-180.0, 500.0, -10.0]
    return j


def test_body_phi_from_joints_follows_rotation_and_flip():
    j = _facing_camera_skeleton()
    # The left shoulder 20 mm further away than the right: turned a little towards image-right (phi 0 = 360).
    assert g.body_phi_from_joints(j) == pytest.approx(270.0 + np.degrees(np.arctan2(20.0, 540.0)), abs=1e-9)
    for deg in (0.0, 33.0, 90.0, 181.5, 300.0):
        rotated = j @ g.rotation_about_y(deg).T
        phi = g.body_phi_from_joints(rotated)
        assert g.angular_error(phi, g.body_phi_from_joints(j) + deg) < 1e-9
        # A mirrored image mirrors the read-out the way the labels are mirrored.
        assert g.angular_error(g.body_phi_from_joints(g.flip_joints_3d(rotated)), g.flip_phi(phi)) < 1e-9
    stacked = np.stack([j, j @ g.rotation_about_y(90.0).T])
    np.testing.assert_allclose(g.body_phi_from_joints(stacked), [272.12, 2.12], atol=0.01)


def test_body_phi_from_joints_is_nan_for_a_vertical_left_right_axis():
    j = np.zeros((26, 3))
    j[J["left_hip"]], j[J["left_shoulder"]] = [0.0, 100.0, 0.0], [0.0, 100.0, 0.0]
    assert np.isnan(g.body_phi_from_joints(j))
