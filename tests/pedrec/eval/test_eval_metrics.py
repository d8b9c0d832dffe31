"""Pose, orientation, PCK and visibility metrics on hand-made predictions with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from pedrec.eval import metrics as m
from pedrec.geometry import rotation_about_y
from pedrec.skeleton import H36M17_TO_PEDREC, JOINT_INDEX, NUM_JOINTS, ROOT_JOINT


def _random_poses(n: int, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    poses = rng.normal(0.0, 300.0, size=(n, NUM_JOINTS, 3))
    poses[:, ROOT_JOINT] = 0.0
    return poses


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def test_mpjpe_constant_offset_on_non_root_joints():
    gt = _random_poses(4)
    pred = gt.copy()
    pred[:, [j for j in range(NUM_JOINTS) if j != ROOT_JOINT], 0] += 10.0  # 10 mm along x, root untouched
    # H36M-17: 16 of 17 joints are off by 10 mm, the root by 0.
    assert m.mpjpe(pred, gt) == pytest.approx(10.0 * 16 / 17)
    assert m.mpjpe(pred, gt, joint_set="all") == pytest.approx(10.0 * 25 / 26)
    np.testing.assert_allclose(m.mpjpe_per_sample(pred, gt), 10.0 * 16 / 17)


def test_mpjpe_is_hip_relative():
    gt = _random_poses(3, seed=1)
    pred = gt + np.array([100.0, -50.0, 2000.0])  # a global translation only
    assert m.mpjpe(pred, gt, joint_set="all") == pytest.approx(0.0, abs=1e-9)


def test_mpjpe_matches_direct_numpy_with_mask():
    rng = np.random.default_rng(2)
    gt = _random_poses(20, seed=3)
    pred = gt + rng.normal(0, 40, size=gt.shape)
    valid = rng.random((20, NUM_JOINTS)) > 0.3
    idx = list(H36M17_TO_PEDREC)
    p = pred[:, idx] - pred[:, [ROOT_JOINT]]
    g = gt[:, idx] - gt[:, [ROOT_JOINT]]
    err = np.linalg.norm(p - g, axis=-1)
    v = valid[:, idx]
    assert m.mpjpe(pred, gt, valid) == pytest.approx(err[v].mean())
    per = m.mpjpe_per_sample(pred, gt, valid)
    for i in range(20):
        expected = err[i][v[i]].mean() if v[i].any() else np.nan
        np.testing.assert_allclose(per[i], expected)


def test_mpjpe_none_when_nothing_valid_and_bad_shapes():
    gt = _random_poses(2)
    assert m.mpjpe(gt, gt, np.zeros((2, NUM_JOINTS), bool)) is None
    with pytest.raises(ValueError, match="shape"):
        m.mpjpe(gt[:, :17], gt[:, :17])
    with pytest.raises(ValueError, match="joint set"):
        m.mpjpe(gt, gt, joint_set="coco")


def test_pmpjpe_of_similarity_transformed_copy_is_zero():
    gt = _random_poses(5, seed=4)
    rot = _rotation(np.array([0.3, 1.0, -0.2]), 1.1)
    pred = 1.7 * np.einsum("ab,njb->nja", rot, gt) + np.array([500.0, -20.0, 3000.0])
    assert m.mpjpe(pred, gt, joint_set="all") > 100.0
    assert m.pmpjpe(pred, gt, joint_set="all") == pytest.approx(0.0, abs=1e-6)
    assert m.pmpjpe(pred, gt) == pytest.approx(0.0, abs=1e-6)


def test_pmpjpe_does_not_use_reflections():
    gt = _random_poses(3, seed=5)
    mirrored = gt * np.array([-1.0, 1.0, 1.0])
    aligned, ok = m.similarity_align(mirrored, gt)
    assert ok.all()
    # A proper rotation cannot undo a mirror image of a generic 3D point set.
    assert m.pmpjpe(mirrored, gt, joint_set="all") > 10.0
    # The best *proper* similarity: check against a brute-force comparison with the reflected solution.
    for i in range(3):
        p = mirrored[i] - mirrored[i].mean(0)
        g = gt[i] - gt[i].mean(0)
        u, _, vt = np.linalg.svd(g.T @ p)
        d = np.sign(np.linalg.det(u @ vt))
        r = u @ np.diag([1, 1, d]) @ vt
        assert np.linalg.det(r) == pytest.approx(1.0)
        s = np.trace(np.diag(np.linalg.svd(g.T @ p)[1]) @ np.diag([1, 1, d])) / (p**2).sum()
        expected = s * p @ r.T + gt[i].mean(0)
        np.testing.assert_allclose(aligned[i], expected, atol=1e-6)


def test_pmpjpe_matches_direct_umeyama_with_noise():
    rng = np.random.default_rng(6)
    gt = _random_poses(10, seed=7)
    pred = gt + rng.normal(0, 30, size=gt.shape)
    expected = []
    for i in range(10):
        p, g = pred[i], gt[i]
        mp, mg = p.mean(0), g.mean(0)
        pc, gc = p - mp, g - mg
        u, d, vt = np.linalg.svd(gc.T @ pc / len(p))
        sign = np.sign(np.linalg.det(u) * np.linalg.det(vt))
        s_mat = np.diag([1.0, 1.0, sign])
        r = u @ s_mat @ vt
        c = np.trace(np.diag(d) @ s_mat) / ((pc**2).sum() / len(p))
        aligned = c * pc @ r.T + mg
        expected.append(np.linalg.norm(aligned - g, axis=1).mean())
    per = m.pmpjpe_per_sample(pred, gt, joint_set="all")
    np.testing.assert_allclose(per, expected, rtol=1e-9)
    assert m.pmpjpe(pred, gt, joint_set="all") == pytest.approx(np.mean(expected))
    assert m.pmpjpe(pred, gt, joint_set="all") < m.mpjpe(pred, gt, joint_set="all")


def test_pmpjpe_masks_and_unalignable_poses():
    gt = _random_poses(2, seed=8)
    rot = rotation_about_y(40.0)
    pred = np.einsum("ab,njb->nja", rot, gt)
    pred[:, 3] += 500.0  # a wild joint that the mask hides
    valid = np.ones((2, NUM_JOINTS), bool)
    valid[:, 3] = False
    valid[1, :] = False
    valid[1, :2] = True  # only 2 joints: cannot be aligned, so the pose is left out
    assert m.pmpjpe(pred, gt, valid, joint_set="all") == pytest.approx(0.0, abs=1e-6)
    per = m.pmpjpe_per_sample(pred, gt, valid, joint_set="all")
    assert per[0] == pytest.approx(0.0, abs=1e-6) and np.isnan(per[1])


def test_per_action_mean_is_mean_of_means():
    values = np.array([10.0, 20.0, 30.0, 100.0, np.nan])
    actions = ["walk", "walk", "walk", "sit", "sit"]
    table, mean = m.per_action_mean(values, actions)
    assert table == {"sit": 100.0, "walk": 20.0}
    assert mean == pytest.approx(60.0)  # not the sample mean 40
    with pytest.raises(ValueError, match="one action per sample"):
        m.per_action_mean(values, actions[:3])


def test_orientation_metrics_known_answers_with_wraparound():
    gt = np.array([350.0, 10.0, 0.0, 90.0, 180.0, 270.0])
    pred = np.array([10.0, 350.0, 20.0, 140.0, 180.0, 90.0])
    # errors: 20, 20, 20, 50, 0, 180; the last sample is unlabelled
    valid = np.array([True, True, True, True, True, False])
    res = m.orientation_metrics(pred, gt, valid, angle="phi")
    assert res["n"] == 5
    assert res["acc5"] == pytest.approx(1 / 5)
    assert res["acc15"] == pytest.approx(1 / 5)
    assert res["acc22_5"] == pytest.approx(4 / 5)
    assert res["acc30"] == pytest.approx(4 / 5)
    assert res["acc45"] == pytest.approx(4 / 5)
    assert res["mae"] == pytest.approx((20 + 20 + 20 + 50 + 0) / 5)


def test_orientation_theta_is_plain_abs_and_empty_is_none():
    res = m.orientation_metrics(np.array([10.0, 170.0]), np.array([170.0, 160.0]), angle="theta")
    assert res["mae"] == pytest.approx((160 + 10) / 2)
    assert res["acc15"] == pytest.approx(0.5)
    empty = m.orientation_metrics(np.array([1.0]), np.array([2.0]), np.array([False]))
    assert empty["n"] == 0 and empty["mae"] is None and empty["acc45"] is None
    with pytest.raises(ValueError, match="angle"):
        m.orientation_metrics(np.zeros(1), np.zeros(1), angle="psi")


def _torso_pose(n: int = 1) -> np.ndarray:
    j = np.zeros((n, 17, 2))
    j[:, JOINT_INDEX["left_shoulder"]] = (0.0, 0.0)
    j[:, JOINT_INDEX["right_shoulder"]] = (30.0, 0.0)
    j[:, JOINT_INDEX["left_hip"]] = (0.0, 40.0)
    j[:, JOINT_INDEX["right_hip"]] = (30.0, 40.0)
    return j


def test_torso_size_is_mean_of_diagonals():
    gt = _torso_pose(2)
    np.testing.assert_allclose(m.torso_size(gt), [50.0, 50.0])  # 30-40-50 triangle
    valid = np.ones((2, 17), bool)
    valid[1, JOINT_INDEX["left_hip"]] = False
    size = m.torso_size(gt, valid)
    assert size[0] == 50.0 and np.isnan(size[1])


def test_pck_thresholds():
    gt = _torso_pose(1)
    pred = gt.copy()
    pred[0, 0] += (2.0, 0.0)  # 2 px  <= 0.05 * 50 = 2.5
    pred[0, 1] += (0.0, 3.0)  # 3 px  > 2.5, <= 10
    pred[0, 2] += (11.0, 0.0)  # 11 px > 0.2 * 50 = 10
    valid = np.ones((1, 17), bool)
    valid[0, 16] = False
    # 16 counted joints: 13 exact + joint 0 hit at 0.05; joints 0, 1 hit at 0.2
    assert m.pck(pred, gt, valid, alpha=0.05) == pytest.approx(14 / 16)
    assert m.pck(pred, gt, valid, alpha=0.2) == pytest.approx(15 / 16)
    no_torso = valid.copy()
    no_torso[0, JOINT_INDEX["right_hip"]] = False
    assert m.pck(pred, gt, no_torso) is None


def test_visibility_accuracy():
    conf = np.array([[0.9, 0.2, 0.6, 0.4]])
    vis = np.array([[True, False, False, True]])
    assert m.visibility_accuracy(conf, vis) == pytest.approx(0.5)
    sup = np.array([[True, True, False, False]])
    assert m.visibility_accuracy(conf, vis, sup) == pytest.approx(1.0)
    assert m.visibility_accuracy(conf, vis, np.zeros_like(sup)) is None


def test_threshold_key():
    assert m.threshold_key(22.5) == "22_5"
    assert m.threshold_key(45.0) == "45"
    assert m.threshold_key(0.05) == "0_05"
