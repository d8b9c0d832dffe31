"""COCO keypoint AP through pycocotools, evaluated on ground-truth person boxes.

Each prediction belongs to one ground-truth annotation (top-down evaluation on GT boxes): it is
submitted with that annotation's image id and an instance score equal to the mean predicted keypoint
confidence. pycocotools then matches predictions to ground truth by OKS as usual.
"""

from __future__ import annotations

import contextlib
import copy
import io
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pedrec.errors import InputError, describe

#: Keys of :func:`coco_keypoint_eval`, in pycocotools' ``stats`` order.
COCO_KEYPOINT_STATS: tuple[str, ...] = ("ap", "ap50", "ap75", "ap_m", "ap_l", "ar", "ar50", "ar75", "ar_m", "ar_l")


def load_coco_gt(gt: str | Path | dict) -> dict:
    """A COCO keypoints ground-truth dict from a JSON path or a dict (deep-copied, validated: what pycocotools
    reads is there and of the right type; errors name the file, the entry and the field)."""
    from pedrec.dataset.files import integer_field, load_json, number_list

    if isinstance(gt, (str, Path)):
        data = load_json(gt, "COCO annotation file")
        where = str(gt)
    elif isinstance(gt, dict):
        data = copy.deepcopy(gt)
        where = "COCO ground truth"
    else:
        raise TypeError(f"expected a COCO JSON path or dict, got {type(gt).__name__}")
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a JSON object with images, annotations and categories", path=where)
    for key in ("images", "annotations", "categories"):
        if key not in data:
            raise InputError(f"{where}: missing top-level key {key!r}", path=where)
        if not isinstance(data[key], list):
            raise InputError(f"{where}: {key} must be a list (got {describe(data[key])})", path=where)
        for i, entry in enumerate(data[key]):
            if not isinstance(entry, dict):
                raise InputError(f"{where}: {key}[{i}] must be an object (got {describe(entry)})", path=where)
            integer_field(entry, "id", where, f"{key}[{i}]")
    person = next((c["id"] for c in data["categories"] if c.get("name") == "person"), 1)
    for i, ann in enumerate(data["annotations"]):
        at = f"annotations[{i}]"
        for key in ("id", "image_id", "keypoints", "bbox", "area"):
            if key not in ann:
                raise InputError(f"{where}: {at} has no {key!r}", path=where)
        integer_field(ann, "image_id", where, at)
        at = f"{at} (id {ann['id']})"
        if not isinstance(ann["keypoints"], list) or len(ann["keypoints"]) != 51:
            n = len(ann["keypoints"]) if isinstance(ann["keypoints"], list) else describe(ann["keypoints"])
            raise InputError(f"{where}: {at} has {n} keypoint values, not 51", path=where)
        number_list(ann["keypoints"], 51, where, at, "keypoints")
        number_list(ann["bbox"], 4, where, at, "bbox")
        number_list([ann["area"]], 1, where, at, "area", limit=1e13)
        ann.setdefault("iscrowd", 0)
        ann.setdefault("category_id", person)
        ann.setdefault("num_keypoints", int(np.count_nonzero(np.asarray(ann["keypoints"])[2::3] > 0)))
    return data


def evaluable_annotation_ids(gt: str | Path | dict, require_keypoints: bool = True) -> list[int]:
    """Ids of the annotations that get a prediction, in file order: non-crowd, with keypoints if required."""
    data = load_coco_gt(gt)
    return [
        int(a["id"])
        for a in data["annotations"]
        if not a.get("iscrowd", 0) and (a["num_keypoints"] > 0 or not require_keypoints)
    ]


def coco_results(gt: str | Path | dict, keypoints: np.ndarray, ann_ids: Sequence[int] | None = None) -> list[dict]:
    """COCO result entries for predictions (N, 17, 3) = x, y, confidence, one per annotation id.

    `ann_ids` defaults to :func:`evaluable_annotation_ids`. Score = mean of the 17 confidences.
    """
    data = load_coco_gt(gt)
    ids = evaluable_annotation_ids(data) if ann_ids is None else [int(i) for i in ann_ids]
    kp = np.asarray(keypoints, dtype=np.float64)
    if kp.ndim != 3 or kp.shape[1:] != (17, 3):
        raise ValueError(f"expected predictions of shape (N, 17, 3), got {kp.shape}")
    if kp.shape[0] != len(ids):
        raise ValueError(f"got {kp.shape[0]} predictions for {len(ids)} annotations")
    if not np.all(np.isfinite(kp)):
        raise ValueError("predictions contain NaN or infinite values")
    by_id = {int(a["id"]): a for a in data["annotations"]}
    results = []
    for ann_id, k in zip(ids, kp, strict=True):
        if ann_id not in by_id:
            raise KeyError(f"annotation id {ann_id} is not in the ground truth")
        results.append(
            {
                "image_id": by_id[ann_id]["image_id"],
                "category_id": by_id[ann_id].get("category_id", 1),
                "keypoints": [float(v) for v in k.reshape(-1)],
                "score": float(k[:, 2].mean()),
            }
        )
    return results


def coco_keypoint_eval(
    gt: str | Path | dict, keypoints: np.ndarray, ann_ids: Sequence[int] | None = None
) -> dict[str, float]:
    """pycocotools keypoint evaluation of predictions (N, 17, 3) on GT boxes: AP, AP50, ..., AR_l in [0, 1]."""
    from pycocotools.coco import COCO
    from pycocotools.cocoeval import COCOeval

    data = load_coco_gt(gt)
    results = coco_results(data, keypoints, ann_ids)
    if not results:
        raise ValueError("no predictions to evaluate (no annotation with keypoints)")
    with contextlib.redirect_stdout(io.StringIO()):
        coco_gt = COCO()
        coco_gt.dataset = data
        coco_gt.createIndex()
        coco_dt = coco_gt.loadRes(results)
        ev = COCOeval(coco_gt, coco_dt, "keypoints")
        ev.evaluate()
        ev.accumulate()
        ev.summarize()
    return {k: float(v) for k, v in zip(COCO_KEYPOINT_STATS, ev.stats, strict=True)}


def coco_ap(gt: str | Path | dict, keypoints: np.ndarray, ann_ids: Sequence[int] | None = None) -> float:
    """COCO keypoint AP (OKS 0.50:0.95) in [0, 1] of predictions (N, 17, 3) on GT boxes."""
    return coco_keypoint_eval(gt, keypoints, ann_ids)["ap"]
