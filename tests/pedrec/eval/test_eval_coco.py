"""COCO keypoint AP on GT boxes against pycocotools run directly on the real COCO sample."""

from __future__ import annotations

import contextlib
import io
import json

import numpy as np
import pytest

from pedrec.eval.coco_eval import coco_ap, coco_keypoint_eval, coco_results, evaluable_annotation_ids, load_coco_gt


@pytest.fixture(scope="module")
def coco_json(shared_data):
    return shared_data / "coco_sample" / "test_coco.json"


def _perturbed_predictions(gt: dict, ids: list[int], sigma: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    by_id = {a["id"]: a for a in gt["annotations"]}
    preds = []
    for ann_id in ids:
        kp = np.asarray(by_id[ann_id]["keypoints"], dtype=np.float64).reshape(17, 3)
        xy = kp[:, :2] + rng.normal(0.0, sigma, size=(17, 2))
        conf = rng.uniform(0.2, 1.0, size=(17, 1))
        preds.append(np.concatenate([xy, conf], axis=1))
    return np.stack(preds)


def _pycocotools_reference(path, results: list[dict]) -> np.ndarray:
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    with contextlib.redirect_stdout(io.StringIO()):
        gt = COCO(str(path))
        dt = gt.loadRes(json.loads(json.dumps(results)))
        ev = COCOeval(gt, dt, "keypoints")
        ev.evaluate()
        ev.accumulate()
        ev.summarize()
    return ev.stats


def test_evaluable_ids_skip_annotations_without_keypoints(coco_json):
    ids = evaluable_annotation_ids(coco_json)
    assert len(ids) == 12  # 14 annotations, two with num_keypoints == 0
    assert len(evaluable_annotation_ids(coco_json, require_keypoints=False)) == 14
    assert ids[0] == 442619


def test_perfect_predictions_give_ap_one(coco_json):
    gt = load_coco_gt(coco_json)
    ids = evaluable_annotation_ids(gt)
    preds = _perturbed_predictions(gt, ids, sigma=0.0, seed=0)
    assert coco_ap(coco_json, preds) == pytest.approx(1.0)


@pytest.mark.parametrize("sigma", [3.0, 8.0])
def test_ap_equals_pycocotools_on_perturbed_keypoints(coco_json, sigma):
    gt = load_coco_gt(coco_json)
    ids = evaluable_annotation_ids(gt)
    preds = _perturbed_predictions(gt, ids, sigma=sigma, seed=1)
    results = coco_results(gt, preds)
    assert results[0]["score"] == pytest.approx(preds[0, :, 2].mean())
    ours = coco_keypoint_eval(coco_json, preds)
    ref = _pycocotools_reference(coco_json, results)
    assert ours["ap"] == pytest.approx(ref[0], abs=1e-12)
    assert ours["ap50"] == pytest.approx(ref[1], abs=1e-12)
    assert ours["ar"] == pytest.approx(ref[5], abs=1e-12)
    assert 0.0 < ours["ap"] < 1.0
    # in-memory dict input gives the same number
    assert coco_ap(gt, preds) == pytest.approx(ours["ap"])


def test_more_noise_lowers_ap(coco_json):
    gt = load_coco_gt(coco_json)
    ids = evaluable_annotation_ids(gt)
    aps = [coco_ap(gt, _perturbed_predictions(gt, ids, sigma=s, seed=2)) for s in (2.0, 10.0, 30.0)]
    assert aps[0] > aps[1] > aps[2]


def test_bad_input_raises(coco_json, tmp_path):
    gt = load_coco_gt(coco_json)
    with pytest.raises(ValueError, match="12 annotations"):
        coco_ap(gt, np.zeros((3, 17, 3)))
    with pytest.raises(ValueError, match=r"\(N, 17, 3\)"):
        coco_ap(gt, np.zeros((12, 26, 3)))
    broken = tmp_path / "broken.json"
    broken.write_text('{"images": [}')
    with pytest.raises(ValueError, match="broken.json"):
        load_coco_gt(broken)
    with pytest.raises(ValueError, match="annotations"):
        load_coco_gt({"images": [], "categories": []})
