"""The sim-to-real check: 2D accuracy on real persons and orientation contact sheets for a person to judge.

Real 2D numbers (``real_2d_ap``, ``real_pck02``) pool the persons with COCO-17 keypoints of
``coco_sample/test_coco.json`` (COCO areas) and ``real_persons/persons.json`` (box areas, since that file has
no segment area) into one COCO ground truth: OKS AP through pycocotools on ground-truth boxes and PCK@0.2
(torso-normalised). The contact sheet shows every real person (104) with the predicted body (yellow) and
head (magenta) phi arrow, drawn as in :mod:`pedrec.draw`. The arrows are the network's own phi (``model_phi``): for
an allocentric checkpoint that is the angle relative to the crop's viewing ray, which is what a crop shows (these
photos have no intrinsics to go back to the camera frame with). Both files open through
:mod:`pedrec.dataset.kinds`.

Where body-phi labels exist for some of the persons (``real_persons/body_phi_dev.json``: labelled by eye,
crop-relative, the development half), the predicted body phi is scored against them: Acc(22.5), Acc(45), MAE and
the count of errors > 90 deg, beside the same figures of constant guesses (the labels are skewed toward people
facing the camera, so a constant scores well on Acc(45)); each labelled person's label and error go under its crop.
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
from pedrec.eval.metrics import constant_guess_scores, orientation_scores, pck

CONTACT_CELL: tuple[int, int] = (128, 96)
#: Constant phi guesses reported beside a model's real-photo orientation figures ("faces the camera" and 225).
CONSTANT_GUESSES: tuple[float, ...] = (270.0, 225.0)
GROSS_ERROR_DEG = 90.0
_GROSS_RGB, _OK_RGB = (200, 0, 0), (0, 110, 0)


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


def real_orientation(
    predictor: Predictor,
    persons_file: str | os.PathLike,
    labels: dict[str, float] | None = None,
    flip_test: bool = False,
    batch_size: int = 32,
) -> dict[str, Any]:
    """Predict every person of a persons.json; score body phi against `labels` (person id -> degrees) where given.

    Returns ``persons`` (one row per person: id, image, body_phi, head_phi, body_phi_confidence and, when
    labelled, label and error), ``metrics`` (:func:`pedrec.eval.metrics.orientation_scores` of the labelled
    persons) and ``constant_guesses`` (the same figures of :data:`CONSTANT_GUESSES` and of the best constant
    in steps of 5 deg, which is tuned on these labels and only a reference), plus the samples and predictions.
    """
    real = open_kind("real_persons", persons_file)
    samples = [real[i] for i in range(len(real))]
    pred, gt = _predict(predictor, samples, flip_test, batch_size)
    body_phi = pred.model_phi[:, 0] if pred.model_phi is not None else pred.body[:, 1]
    head_phi = pred.model_phi[:, 1] if pred.model_phi is not None else pred.head[:, 1]
    conf = pred.phi_confidence if pred.phi_confidence is not None else np.full((len(pred), 2), np.nan)
    labels = labels or {}
    keys = [str(k) for k in gt.keys]
    unknown = sorted(set(labels) - set(keys))
    if unknown:
        raise ValueError(f"{persons_file}: the orientation labels name persons it does not hold (first: {unknown[0]})")
    rows = []
    for i, (k, s) in enumerate(zip(keys, samples, strict=True)):
        row = {"id": k, "image": str(s.meta.get("image", "")), "body_phi": float(body_phi[i]),
               "head_phi": float(head_phi[i]), "body_phi_confidence": float(conf[i, 0])}
        if k in labels:
            err = float(orientation_scores([body_phi[i]], [labels[k]])["mae"])
            row.update(label=labels[k], error=err)
        rows.append(row)
    lab = [r for r in rows if "label" in r]
    out: dict[str, Any] = {"persons": rows, "samples": samples, "frame": predictor_frame(predictor)}
    if lab:
        y = np.array([r["label"] for r in lab])
        p = np.array([r["body_phi"] for r in lab])
        out["metrics"] = orientation_scores(p, y, GROSS_ERROR_DEG)
        guesses = constant_guess_scores(y, CONSTANT_GUESSES, GROSS_ERROR_DEG)
        grid = constant_guess_scores(y, np.arange(0.0, 360.0, 5.0), GROSS_ERROR_DEG)
        best = min(grid, key=lambda c: grid[c]["mae"])
        guesses[f"best_{best}"] = grid[best]
        out["constant_guesses"] = guesses
    return out


def orientation_contact_sheet(
    result: dict[str, Any],
    out_png: str | os.PathLike,
    columns: int = 13,
) -> str:
    """Grid PNG of every person of :func:`real_orientation`'s result: crop, predicted body/head phi arrows and,
    under each labelled person, its label and error (red above :data:`GROSS_ERROR_DEG`)."""
    from pedrec.draw import contact_sheet, write_image
    from pedrec.transforms.crops import crop_person

    crops = []
    image_cache: dict[str, np.ndarray] = {}
    for s in result["samples"]:
        name = str(s.meta.get("image", s.key))
        if name not in image_cache:
            image_cache.clear()
            image_cache[name] = s.load_image()
        crops.append(crop_person(image_cache[name], s.bbox, CONTACT_CELL)[0])
    rows = result["persons"]
    body = np.array([[90.0, r["body_phi"]] for r in rows])
    head = np.array([[90.0, r["head_phi"]] for r in rows])
    notes = [f"L{r['label']:.0f} e{r['error']:.0f}" if "label" in r else "" for r in rows]
    colors = [_GROSS_RGB if r.get("error", 0.0) > GROSS_ERROR_DEG else _OK_RGB for r in rows]
    sheet = contact_sheet(crops, body, head, labels=[r["id"] for r in rows], columns=columns,
                          cell_size=CONTACT_CELL, notes=notes, note_colors=colors)
    write_image(str(out_png), sheet)
    return str(out_png)


def persons_table(result: dict[str, Any]) -> str:
    """Markdown: the figures beside the constant guesses, then one row per labelled person."""
    def fmt(m: dict) -> str:
        return (f"| {100 * m['acc22_5']:.1f} | {100 * m['acc45']:.1f} | {m['mae']:.1f} | {m['median']:.1f} "
                f"| {m['gross']} | {m['n']} |")

    lines = ["| | body phi Acc(22.5) % | Acc(45) % | MAE deg | median deg | errors > 90 deg | n |",
             "|---|---|---|---|---|---|---|"]
    if "metrics" not in result:
        return "No orientation labels were given.\n"
    lines.append("| model " + fmt(result["metrics"]))
    for c, m in result["constant_guesses"].items():
        name = f"best constant ({c[5:]} deg, tuned on these labels)" if c.startswith("best_") else f"constant {c} deg"
        lines.append(f"| {name} " + fmt(m))
    lines += ["", "| person | image | label deg | predicted deg | error deg | confidence |",
              "|---|---|---|---|---|---|"]
    for r in result["persons"]:
        if "label" in r:
            lines.append(f"| {r['id']} | {r['image']} | {r['label']:.0f} | {r['body_phi']:.1f} | {r['error']:.1f} "
                         f"| {r['body_phi_confidence']:.2f} |")
    return "\n".join(lines) + "\n"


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
    labels_file: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """The sim-to-real check on ``data_dir`` (the shared/data folder).

    Writes sim2real.json (2D figures; ``real_body_phi_*`` where orientation labels exist; every person's
    prediction), real_persons_orientation.png (the contact sheet) and real_persons_orientation.md (the per-person
    table). `labels_file` defaults to ``real_persons/body_phi_dev.json`` when that file exists.
    """
    from pedrec.atomic import atomic_write
    from pedrec.dataset.real_persons import read_phi_labels

    out = Path(out_dir)
    coco_json, persons = sim2real_files(data_dir)
    if labels_file is None and (persons.parent / "body_phi_dev.json").is_file():
        labels_file = persons.parent / "body_phi_dev.json"
    labels = read_phi_labels(labels_file) if labels_file is not None else None
    result = real_2d_metrics(predictor, coco_json, coco_json.parent, persons, flip_test, batch_size)
    orient = real_orientation(predictor, persons, labels, flip_test, batch_size)
    out.mkdir(parents=True, exist_ok=True)
    result["contact_sheet"] = orientation_contact_sheet(orient, out / "real_persons_orientation.png")
    result["contact_sheet_persons"] = len(orient["persons"])
    result["orientation_frame"] = orient["frame"]
    if "metrics" in orient:
        m = orient["metrics"]
        result.update(real_body_phi_acc22_5=m["acc22_5"], real_body_phi_acc45=m["acc45"], real_body_phi_mae=m["mae"],
                      real_body_phi_median=m["median"], real_body_phi_gross90=m["gross"], real_body_phi_n=m["n"])
        result["labels_file"] = str(labels_file)
        result["constant_guesses"] = orient["constant_guesses"]
    atomic_write(out / "real_persons_orientation.md", persons_table(orient))
    atomic_write_json(out / "sim2real.json", {**result, "persons": orient["persons"]}, nan_as_null=True)
    return result
