"""The flat metrics dict and the per-distance / per-action breakdown tables."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pedrec.eval.breakdown import action_breakdown, distance_bands, distance_breakdown
from pedrec.eval.decode import Predictions
from pedrec.eval.labels import GroundTruth
from pedrec.eval.summary import metrics_dict, per_sample_errors
from pedrec.eval.tables import markdown_table
from pedrec.skeleton import NUM_JOINTS, ROOT_JOINT

REQUIRED_KEYS = (
    "mpjpe_mm",
    "pmpjpe_mm",
    "body_phi_acc22_5",
    "body_phi_acc45",
    "body_phi_mae",
    "head_phi_acc22_5",
    "head_phi_acc45",
    "head_phi_mae",
    "coco_ap",
)


def _case(n: int = 6):
    gt3 = np.zeros((n, NUM_JOINTS, 3))
    gt3[:, :, 1] = np.arange(NUM_JOINTS) * 50.0
    gt3[:, :, 0] = np.arange(NUM_JOINTS) ** 1.5 * 7.0
    gt3[:, :, 2] = np.sin(np.arange(NUM_JOINTS)) * 80.0
    gt3 -= gt3[:, [ROOT_JOINT]]
    pred3 = gt3.copy()
    offset = np.arange(n, dtype=np.float64) * 10.0  # sample i off by 10 i mm on every non-root joint
    non_root = [j for j in range(NUM_JOINTS) if j != ROOT_JOINT]
    pred3[:, non_root, 2] += offset[:, None]
    body_gt = np.stack([np.full(n, 90.0), np.linspace(0, 300, n)], axis=1)
    body_pred = body_gt.copy()
    body_pred[:, 1] += np.array([10, 30, 50, 0, 20, 40.0])[:n]
    head_gt = body_gt.copy()
    head_pred = head_gt + np.array([5.0, 0.0])
    return gt3, pred3, body_gt, body_pred, head_gt, head_pred


def _pair(pred3, gt3, body_pred, body_gt, head_pred, head_gt, **flags):
    """Predictions and labels with 3D and orientation labels (flags: has_* / valid overrides), no 2D labels."""
    n = len(gt3)
    no_2d = np.zeros((n, NUM_JOINTS), bool)
    pred = Predictions(np.zeros((n, NUM_JOINTS, 2)), pred3, np.zeros((n, NUM_JOINTS)), body_pred, head_pred)
    labels = {"joints_2d": np.zeros((n, NUM_JOINTS, 2)), "joints_2d_valid": no_2d, "joints_3d": gt3,
              "joints_3d_valid": np.ones((n, NUM_JOINTS), bool), "visibility": no_2d, "visibility_supported": no_2d,
              "body": body_gt, "head": head_gt}
    labels |= {f"has_{part}_{angle}": np.ones(n, bool) for part in ("body", "head") for angle in ("theta", "phi")}
    return pred, GroundTruth(**(labels | flags))


def test_metrics_dict_values_and_nulls():
    gt3, pred3, body_gt, body_pred, head_gt, head_pred = _case()
    phi_valid = np.array([True, True, True, True, True, False])
    pred, gt = _pair(pred3, gt3, body_pred, body_gt, head_pred, head_gt, has_body_phi=phi_valid)
    out = metrics_dict(pred, gt, actions=["a", "a", "a", "b", "b", "b"])
    for key in REQUIRED_KEYS:
        assert key in out
    json.dumps(out)  # plain JSON types only
    per_sample = np.arange(6) * 10.0 * 16 / 17
    assert out["mpjpe_mm"] == pytest.approx(per_sample.mean())
    assert out["mpjpe_action_mean_mm"] == pytest.approx((per_sample[:3].mean() + per_sample[3:].mean()) / 2)
    assert out["n_3d"] == 6
    # body phi errors 10, 30, 50, 0, 20 (the 40 is unlabelled)
    assert out["body_phi_n"] == 5
    assert out["body_phi_acc22_5"] == pytest.approx(3 / 5)
    assert out["body_phi_acc45"] == pytest.approx(4 / 5)
    assert out["body_phi_mae"] == pytest.approx(22.0)
    assert out["body_theta_mae"] == pytest.approx(0.0)
    assert out["head_phi_mae"] == pytest.approx(0.0)
    assert out["head_theta_mae"] == pytest.approx(5.0)
    assert out["head_theta_acc5"] == pytest.approx(1.0)
    # no 2D data -> nulls
    assert out["coco_ap"] is None and out["pck_0_2"] is None and out["visibility_acc"] is None


def test_metrics_dict_without_anything_is_all_null():
    z = np.zeros((0, NUM_JOINTS, 3))
    out = metrics_dict(*_pair(z, z, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))))
    assert out["mpjpe_mm"] is None and out["body_phi_mae"] is None and out["head_phi_acc45"] is None
    assert out["body_phi_n"] == 0 and out["pck_0_2"] is None and out["visibility_acc"] is None
    with pytest.raises(ValueError, match="2 predictions but 0 labels"):
        n2 = np.zeros((2, NUM_JOINTS, 3))
        metrics_dict(_pair(n2, n2, *[np.zeros((2, 2))] * 4)[0], _pair(z, z, *[np.zeros((0, 2))] * 4)[1])


def test_metrics_dict_with_coco(shared_data):
    from pedrec.eval.coco_eval import evaluable_annotation_ids, load_coco_gt

    gt = load_coco_gt(shared_data / "coco_sample" / "test_coco.json")
    by_id = {a["id"]: a for a in gt["annotations"]}
    kp = np.stack([np.asarray(by_id[i]["keypoints"], float).reshape(17, 3) for i in evaluable_annotation_ids(gt)])
    kp[:, :, 2] = 0.9
    n, z3, o = len(kp), np.zeros((len(kp), NUM_JOINTS, 3)), np.zeros((len(kp), 2))
    pred, labels = _pair(z3, z3, o, o, o, o, joints_3d_valid=np.zeros((n, NUM_JOINTS), bool))
    pred.joints_2d, labels.joints_2d, labels.joints_2d_valid = kp[..., :2], kp[..., :2], np.ones((n, 17), bool)
    pred.visibility = labels.visibility = labels.visibility_supported = np.zeros((n, 17))
    out = metrics_dict(pred, labels, coco_gt=gt, coco_keypoints=kp)
    assert out["coco_ap"] == pytest.approx(1.0)
    assert out["pck_0_05"] == pytest.approx(1.0)


def test_distance_bands():
    labels, order = distance_bands(np.array([0.0, 4999.0, 5000.0, 12000.0, 19999.0, 26000.0, -1.0, np.nan]))
    assert order == ["0-5 m", "5-10 m", "10-15 m", "15-20 m", "20+ m", "n/a"]
    assert labels.tolist() == ["0-5 m", "0-5 m", "5-10 m", "10-15 m", "15-20 m", "20+ m", "n/a", "n/a"]
    with pytest.raises(ValueError, match="increasing"):
        distance_bands(np.zeros(1), edges_m=(0, 5, 5))


def test_breakdown_tables():
    gt3, pred3, body_gt, body_pred, head_gt, head_pred = _case()
    no = np.zeros(6, bool)
    per = per_sample_errors(*_pair(pred3, gt3, body_pred, body_gt, head_pred, head_gt, has_head_theta=no,
                                   has_head_phi=no), joint_set="h36m17")
    np.testing.assert_allclose(per["mpjpe_mm"], np.arange(6) * 10.0 * 16 / 17)
    assert np.isnan(per["head_phi_err"]).all()
    positions = np.array([[0, 0, 3000], [0, 0, 4000], [0, 0, 7000], [0, 0, 8000], [0, 0, 30000], [0, 0, 31000.0]])
    rows = distance_breakdown(per, positions, mode="z")
    by_band = {r["distance"]: r for r in rows}
    assert [r["distance"] for r in rows] == ["0-5 m", "5-10 m", "10-15 m", "15-20 m", "20+ m", "all"]
    assert by_band["0-5 m"]["n"] == 2
    assert by_band["0-5 m"]["mpjpe_mm"] == pytest.approx(5.0 * 16 / 17)
    assert by_band["0-5 m"]["body_phi_mae"] == pytest.approx(20.0)  # errors 10, 30
    assert by_band["0-5 m"]["body_phi_acc22_5"] == pytest.approx(0.5)
    assert by_band["10-15 m"]["n"] == 0 and by_band["10-15 m"]["mpjpe_mm"] is None
    assert by_band["all"]["n"] == 6
    assert by_band["all"]["head_phi_mae"] is None
    actions = action_breakdown(per, ["walk", "walk", "run", "run", "run", "walk"])
    assert [r["action"] for r in actions] == ["run", "walk", "all"]
    assert actions[0]["body_phi_mae"] == pytest.approx((50 + 0 + 20) / 3)
    text = markdown_table(actions, columns=["action", "n", "body_phi_mae"])
    assert text.splitlines()[0] == "| action | n | body_phi_mae |"
    assert "| run | 3 | 23.3 |" in text


def test_eval_modules_import_neither_torch_nor_mujoco():
    import subprocess
    import sys

    code = (
        "import sys\n"
        "import pedrec.eval.metrics, pedrec.eval.coco_eval, pedrec.eval.summary, pedrec.eval.breakdown\n"
        "import pedrec.eval.tables\n"
        "bad = [m for m in ('torch', 'mujoco') if m in sys.modules]\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)
