"""Exact statistics of a constructed PedRec dataset, the COCO sample and a circle-walk dataset."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from pedrec.skeleton import JOINT_INDEX
from simgen.stats.compute import compare, dataset_stats, histogram_overlap, normalized_entropy, phi_histogram
from simgen.stats.labels import OpenOptions, from_pedrec, open_labels


@pytest.fixture
def constructed(constructed_dataset):
    return constructed_dataset


@pytest.fixture
def circle(circle_dataset):
    return circle_dataset


def test_constructed_dataset_exact_numbers(constructed):
    s = dataset_stats(from_pedrec(constructed))
    assert s["n"] == 4
    assert s["b2d_mean"] == pytest.approx(125.0)
    assert s["b2d_std"] == pytest.approx(math.sqrt(3125.0))
    assert (s["b2d_min"], s["b2d_max"]) == (pytest.approx(50.0), pytest.approx(200.0))
    # box heights 40, 80, 120, 160 px: mean 100, percentiles by linear interpolation
    assert s["box_h_mean"] == pytest.approx(100.0) and s["box_h_min"] == pytest.approx(40.0)
    assert (s["box_h_p10"], s["box_h_p50"], s["box_h_p90"]) == (pytest.approx(52.0), pytest.approx(100.0),
                                                               pytest.approx(148.0))
    # the unsupported far joint of record 3 does not widen its box
    assert s["b3d_mean"] == pytest.approx(1400.0)
    assert s["b3d_std"] == pytest.approx(math.sqrt(135000.0))
    assert (s["b3d_min"], s["b3d_max"]) == (pytest.approx(1000.0), pytest.approx(2000.0))
    assert s["d_mean"] == pytest.approx(5000.0)
    assert s["d_std"] == pytest.approx(math.sqrt(9.5e6))
    assert (s["d_min"], s["d_max"]) == (pytest.approx(2000.0), pytest.approx(10000.0))
    assert s["body_phi_entropy"] == pytest.approx(math.log(4) / math.log(36))
    assert s["head_phi_entropy"] == pytest.approx(0.0)
    assert s["histograms"]["body_phi"]["counts"][0] == 1 and sum(s["histograms"]["body_phi"]["counts"]) == 4
    assert s["head_theta_mean"] == pytest.approx(95.0)
    assert s["actions"] == {"stand": 2, "walk": 2}
    assert s["body_height_mean"] == pytest.approx(1750.0)
    assert s["body_height_min"] == pytest.approx(1600.0)
    j = s["joints"]
    assert j["supported"][0] == 4 and j["supported"][JOINT_INDEX["left_shoulder"]] == 3
    assert j["visible_rate"][0] == pytest.approx(0.25)
    assert j["occluded_rate"][0] == pytest.approx(0.25)
    assert j["self_occluded_rate"][0] == pytest.approx(0.25)
    assert j["out_of_frame_rate"][0] == pytest.approx(0.25)
    assert j["visible_rate"][1] == pytest.approx(1.0)
    json.dumps(s)


def test_entropy_and_overlap_helpers():
    assert normalized_entropy(np.ones(36)) == pytest.approx(1.0)
    assert normalized_entropy(np.r_[5, np.zeros(35)]) == pytest.approx(0.0)
    assert normalized_entropy(np.zeros(36)) is None
    counts = phi_histogram(np.array([0.0, 9.99, 10.0, 359.99, 360.0, -5.0, np.nan]))
    assert counts[0] == 3 and counts[1] == 1 and counts[35] == 2 and counts.sum() == 6
    assert histogram_overlap(np.array([1, 1, 0]), np.array([0, 1, 1])) == pytest.approx(0.5)
    assert histogram_overlap(np.array([2, 0]), np.array([4, 0])) == pytest.approx(1.0)
    assert histogram_overlap(np.zeros(2), np.ones(2)) is None


def test_circle_dataset_is_uniform_in_body_phi(circle):
    labels = from_pedrec(circle)
    # the labelled orientation is the walking direction, i.e. the tangent of the hip track
    from pedrec.dataset.reader import DatasetReader

    reader = DatasetReader(circle)
    pos = reader.read_field("persons/env_position").reshape(120, 3, 3)
    step = np.roll(pos, -1, axis=0) - np.roll(pos, 1, axis=0)
    walk_phi = np.degrees(np.arctan2(step[..., 2], step[..., 0])) % 360
    err = np.abs((labels.body_phi.reshape(120, 3) - walk_phi + 180) % 360 - 180)
    assert err.max() < 1.0
    s = dataset_stats(labels)
    assert s["n"] == 360
    assert s["body_phi_entropy"] >= 0.99
    assert s["head_phi_entropy"] >= 0.95


def test_coco_sample_stats(shared_data):
    path = shared_data / "coco_sample" / "test_coco.json"
    s = dataset_stats(open_labels(str(path)))
    data = json.loads(path.read_text())
    size = {im["id"]: (im["width"], im["height"]) for im in data["images"]}
    diags = []
    for a in data["annotations"]:
        if a["iscrowd"] or sum(v > 0 for v in a["keypoints"][2::3]) == 0:
            continue
        x, y, w, h = a["bbox"]
        width, height = size[a["image_id"]]
        x1, y1 = min(x + w, width), min(y + h, height)
        x0, y0 = max(x, 0), max(y, 0)
        diags.append(math.hypot(x1 - x0, y1 - y0))
    assert s["kind"] == "coco"
    assert s["n"] == len(diags) == 12
    assert s["b2d_mean"] == pytest.approx(np.mean(diags), rel=1e-6)
    assert s["b2d_std"] == pytest.approx(np.std(diags), rel=1e-5)
    assert s["b2d_min"] == pytest.approx(min(diags), rel=1e-6)
    assert s["b2d_max"] == pytest.approx(max(diags), rel=1e-6)
    assert s["b3d_mean"] is None and s["d_mean"] is None and s["b3d_n"] == 0
    assert s["body_phi_entropy"] is None and s["head_phi_entropy"] is None
    # visibility labels: share of labelled keypoints with v == 2, per joint
    kps = np.array([a["keypoints"] for a in data["annotations"] if a["num_keypoints"] > 0]).reshape(-1, 17, 3)
    nose = kps[:, 0, 2]
    assert s["joints"]["supported"][0] == int((nose > 0).sum())
    assert s["joints"]["visible_rate"][0] == pytest.approx((nose == 2).sum() / (nose > 0).sum())
    assert s["joints"]["supported"][JOINT_INDEX["hip_center"]] == 0


def test_mebow_orientation_file(tmp_path, shared_data):
    coco = shared_data / "coco_sample" / "test_coco.json"
    mebow = tmp_path / "val_hoe.json"
    mebow.write_text(json.dumps({"785_442619": 0, "40083_198196": 90, "40083_230195": 185, "999_1": 270}))
    alone = dataset_stats(open_labels(str(mebow)))
    assert alone["kind"] == "mebow" and alone["n"] == 4 and alone["b2d_n"] == 0
    assert alone["body_phi_entropy"] == pytest.approx(math.log(4) / math.log(36))
    # MEBOW 0 deg (facing away) is PedRec phi 90
    assert alone["histograms"]["body_phi"]["counts"][9] == 1
    joined = dataset_stats(open_labels(str(mebow), OpenOptions(mebow_coco=coco)))
    assert joined["n"] == 3 and joined["b2d_n"] == 3 and joined["body_phi_n"] == 3
    # the spec grammar of pedrec eval: the COCO file as a spec option
    assert dataset_stats(open_labels(f"hoe=mebow:{mebow},coco={coco}")) == {**joined, "name": "hoe"}


def test_compare_identical_and_different(constructed, circle):
    a, b = from_pedrec(constructed, "known"), from_pedrec(circle, "circle")
    same = compare([a, from_pedrec(constructed, "again")])
    assert same["body_phi"]["overlap"]["known vs again"] == pytest.approx(1.0)
    assert same["b2d"]["overlap"]["known vs again"] == pytest.approx(1.0)
    diff = compare([a, b])
    assert 0.0 <= diff["body_phi"]["overlap"]["known vs circle"] < 0.5
    assert set(diff) >= {"b2d", "b3d", "d", "body_phi", "head_phi", "body_theta", "head_theta", "body_height"}
    assert sum(diff["body_phi"]["counts"]["circle"]) == 360
    assert sum(diff["body_phi"]["counts"]["known"]) == 4


def test_spec_parsing_and_errors(tmp_path, constructed):
    assert open_labels(f"sim=pedrec:{constructed}").name == "sim"
    with pytest.raises(ValueError, match="unknown dataset kind 'pedrek'; known kinds: pedrec, coco, mebow"):
        open_labels(f"pedrek:{constructed}")
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['fps'\] for kind 'tud'"):
        open_labels(f"tud:{tmp_path},fps=3")
    with pytest.raises(FileNotFoundError, match="dataset not found"):
        open_labels(str(tmp_path / "missing"))
    with pytest.raises(ValueError, match="manifest.json"):
        open_labels(str(tmp_path))
    bad = tmp_path / "x.json"
    bad.write_text('{"foo": 1}')
    with pytest.raises(ValueError, match="not a COCO"):
        open_labels(str(bad))
