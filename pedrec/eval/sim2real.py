"""The sim-to-real check: 2D accuracy on real persons and orientation contact sheets for a person to judge.

Real 2D numbers (``real_2d_ap``, ``real_pck02``) pool the persons with COCO-17 keypoints of
``coco_sample/test_coco.json`` (COCO areas) and ``real_persons/persons.json`` (box areas, since that file has
no segment area) into one COCO ground truth: OKS AP through pycocotools on ground-truth boxes and PCK@0.2
(torso-normalised). The contact sheet shows every real person (104) with the predicted body (yellow) and
head (magenta) phi arrow, drawn as in :mod:`pedrec.draw`. The arrows are the network's own phi (``model_phi``): for
an allocentric checkpoint that is the angle relative to the crop's viewing ray, which is what a crop shows (these
photos have no intrinsics to go back to the camera frame with). Both files open through
:mod:`pedrec.dataset.kinds`.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.atomic import atomic_write_json
from pedrec.dataset.kinds import open_kind
from pedrec.eval.evaluate import coco_gt_from_samples, coco_keypoints, restrict_coco_gt
from pedrec.eval.inference import Predictor, predict_samples, predictor_frame
from pedrec.eval.labels import LabelCollector
from pedrec.eval.metrics import pck

CONTACT_CELL: tuple[int, int] = (128, 96)


def _predict(predictor: Predictor, samples: Any, flip_test: bool, batch_size: int):
    collector = LabelCollector(predictor_frame(predictor))
    pred, _ = predict_samples(predictor, list(samples), flip_test, batch_size, on_sample=collector,
                              keep_model_phi=True)
    return pred, collector.result()


def real_2d_metrics(
    predictor: Predictor,
    coco_json: str | os.PathLike,
    coco_images: str | os.PathLike,
    persons_file: str | os.PathLike,
    flip_test: bool = False,
    batch_size: int = 32,
) -> dict[str, Any]:
    """real_2d_ap (OKS AP, [0, 1]) and real_pck02 on the pooled real persons with keypoints, plus per-set values."""
    from pedrec.eval.coco_eval import coco_keypoint_eval

    coco = open_kind("coco", coco_json, coco_images)
    real = open_kind("real_persons", persons_file)
    real_kp = [real[i] for i in range(len(real)) if real[i].has_2d]
    pc, gc = _predict(predictor, [coco[i] for i in range(len(coco))], flip_test, batch_size)
    pr, gr = _predict(predictor, real_kp, flip_test, batch_size)

    coco_ids = [int(a) for a in gc.annotation_ids]
    coco_gt = restrict_coco_gt(coco_json, coco_ids)
    real_gt, real_rows = coco_gt_from_samples(gr)
    # Merge into one ground truth with disjoint image and annotation ids.
    img_off = max([int(im["id"]) for im in coco_gt["images"]] + [0]) + 1
    ann_off = max([int(a["id"]) for a in coco_gt["annotations"]] + [0]) + 1
    merged = {"images": list(coco_gt["images"]), "annotations": list(coco_gt["annotations"]),
              "categories": coco_gt["categories"]}
    for im in real_gt["images"]:
        merged["images"].append({**im, "id": im["id"] + img_off})
    for a in real_gt["annotations"]:
        merged["annotations"].append({**a, "id": a["id"] + ann_off, "image_id": a["image_id"] + img_off})
    kp = np.concatenate([coco_keypoints(pc, range(len(pc))), coco_keypoints(pr, real_rows)])
    ids = coco_ids + [r + 1 + ann_off for r in real_rows]
    pooled = coco_keypoint_eval(merged, kp, ids)
    return {
        "real_2d_ap": pooled["ap"],
        "real_2d_ap50": pooled["ap50"],
        "real_pck02": pck(np.concatenate([pc.joints_2d, pr.joints_2d]), np.concatenate([gc.joints_2d, gr.joints_2d]),
                          np.concatenate([gc.joints_2d_valid, gr.joints_2d_valid]), 0.2),
        "coco_sample_ap": coco_keypoint_eval(coco_gt, coco_keypoints(pc, range(len(pc))), coco_ids)["ap"],
        "coco_sample_pck02": pck(pc.joints_2d, gc.joints_2d, gc.joints_2d_valid, 0.2),
        "real_persons_ap": coco_keypoint_eval(real_gt, coco_keypoints(pr, real_rows), [r + 1 for r in real_rows])["ap"],
        "real_persons_pck02": pck(pr.joints_2d, gr.joints_2d, gr.joints_2d_valid, 0.2),
        "n_coco_sample": len(pc),
        "n_real_persons": len(pr),
    }


def orientation_contact_sheet(
    predictor: Predictor,
    persons_file: str | os.PathLike,
    out_png: str | os.PathLike,
    flip_test: bool = False,
    batch_size: int = 32,
    columns: int = 13,
) -> dict[str, Any]:
    """Predict all persons of a persons.json and write a grid PNG of crops with body/head phi arrows."""
    from pedrec.draw import contact_sheet, write_image
    from pedrec.transforms.crops import crop_person

    real = open_kind("real_persons", persons_file)
    samples = [real[i] for i in range(len(real))]
    pred, gt = _predict(predictor, samples, flip_test, batch_size)
    crops = []
    image_cache: dict[str, np.ndarray] = {}
    for s in samples:
        name = str(s.meta.get("image", s.key))
        if name not in image_cache:
            image_cache.clear()
            image_cache[name] = s.load_image()
        crops.append(crop_person(image_cache[name], s.bbox, CONTACT_CELL)[0])
    body = np.stack([pred.body[:, 0], pred.model_phi[:, 0]], axis=-1)
    head = np.stack([pred.head[:, 0], pred.model_phi[:, 1]], axis=-1)
    sheet = contact_sheet(crops, body, head, labels=[str(k) for k in gt.keys], columns=columns,
                          cell_size=CONTACT_CELL)
    write_image(str(out_png), sheet)
    return {"path": str(out_png), "persons": len(samples), "body_phi": body[:, 1].tolist(),
            "head_phi": head[:, 1].tolist(), "keys": [str(k) for k in gt.keys]}


def sim2real_files(data_dir: str | os.PathLike) -> tuple[Path, Path]:
    """(coco_sample/test_coco.json, real_persons/persons.json) of the shared data folder; FileNotFoundError naming
    the first one missing."""
    data = Path(data_dir)
    if not data.is_dir():
        raise FileNotFoundError(f"{data}: sim-to-real data folder not found")
    coco_json, persons = data / "coco_sample" / "test_coco.json", data / "real_persons" / "persons.json"
    for p in (coco_json, persons):
        if not p.is_file():
            raise FileNotFoundError(f"{p}: sim-to-real data not found")
    return coco_json, persons


def sim2real_check(
    predictor: Predictor,
    data_dir: str | os.PathLike,
    out_dir: str | os.PathLike,
    flip_test: bool = False,
    batch_size: int = 32,
) -> dict[str, Any]:
    """Both checks on ``data_dir`` (the shared/data folder): writes sim2real.json and real_persons_orientation.png."""
    out = Path(out_dir)
    coco_json, persons = sim2real_files(data_dir)
    result = real_2d_metrics(predictor, coco_json, coco_json.parent, persons, flip_test, batch_size)
    sheet = orientation_contact_sheet(predictor, persons, out / "real_persons_orientation.png", flip_test, batch_size)
    result["contact_sheet"] = sheet["path"]
    result["contact_sheet_persons"] = sheet["persons"]
    orientation = {k: sheet[k] for k in ("keys", "body_phi", "head_phi")}
    atomic_write_json(out / "sim2real.json", {**result, "orientation": orientation}, nan_as_null=True)
    return result
