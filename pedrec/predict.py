"""`pedrec predict`: person boxes -> PedRecNet predictions, per-image JSON and annotated images or video.

Boxes come from a JSON file or a detector hook:

- COCO detection results: a list of ``{"image_id", "bbox": [x, y, w, h], "score"?, "category_id"?}``; the
  image id matches an input file by file name, stem or the stem's integer value (``000000000785.jpg`` is
  image 785); for a video it is the frame index.
- A COCO dataset file (``images`` + ``annotations``): the labelled boxes, matched by ``file_name``.
- A persons.json list (``image``, ``bbox``), as in shared/data/real_persons.
- A detector: ``--detector module:function``, a Python callable ``function(image) -> boxes`` taking an
  HxWx3 uint8 RGB image and returning ``[[x, y, w, h], ...]`` or ``[[x, y, w, h, score], ...]``. Nothing is
  downloaded; there is no default detector.
"""

from __future__ import annotations

import contextlib
import importlib
import json
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.atomic import atomic_path, atomic_write_json
from pedrec.eval.decode import Predictions
from pedrec.eval.inference import Predictor, predict_image_boxes, predictor_frame
from pedrec.geometry import intrinsics_from_fovy
from pedrec.skeleton import JOINT_NAMES

IMAGE_SUFFIXES: tuple[str, ...] = (".jpg", ".jpeg", ".png", ".bmp", ".webp")
VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".avi", ".mov", ".mkv", ".webm")
PERSON_CATEGORY = 1
#: Vertical field of view assumed for a non-camera-frame checkpoint's camera-frame phi when none is given.
DEFAULT_FOVY_DEG = 55.0

Detector = Callable[[np.ndarray], Any]


class BoxTable:
    """Person boxes per image key (file name, path, stem, integer image id or frame index)."""

    def __init__(self, boxes: dict[str, list[list[float]]], source: str = "") -> None:
        self.boxes = boxes
        self.source = source

    def lookup(self, *names: str) -> list[list[float]] | None:
        for name in names:
            if name in self.boxes:
                return self.boxes[name]
        return None

    def for_file(self, path: Path, root: Path | None = None) -> list[list[float]]:
        """Boxes of an image file; an image the table does not know has no persons."""
        names = [path.name, path.stem, str(path)]
        if root is not None:
            names.append(path.relative_to(root).as_posix() if path.is_relative_to(root) else path.name)
        if path.stem.isdigit():
            names.append(str(int(path.stem)))
        return self.lookup(*names) or []


def _box(values: Any, where: str) -> list[float]:
    if not isinstance(values, (list, tuple)) or len(values) not in (4, 5):
        raise ValueError(f"{where}: a box must be [x, y, w, h] or [x, y, w, h, score], got {values!r}")
    b = [float(v) for v in values]
    if not (b[2] > 0 and b[3] > 0):
        raise ValueError(f"{where}: box {values!r} has no extent")
    return b


def load_boxes(path: str | os.PathLike) -> BoxTable:
    """Read a boxes file in one of the formats of the module doc."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: boxes file not found")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON (line {exc.lineno}): {exc.msg}") from None
    table: dict[str, list[list[float]]] = {}
    if isinstance(data, dict) and "annotations" in data:
        if "images" not in data:
            raise ValueError(f"{path}: a COCO file needs 'images' to match boxes to files")
        names = {}
        for i, im in enumerate(data["images"]):
            if "id" not in im or "file_name" not in im:
                raise ValueError(f"{path}: images[{i}] needs 'id' and 'file_name'")
            names[im["id"]] = str(im["file_name"])
        for i, ann in enumerate(data["annotations"]):
            where = f"{path}: annotations[{i}]"
            if ann.get("iscrowd", 0) or ann.get("category_id", PERSON_CATEGORY) != PERSON_CATEGORY:
                continue
            if "bbox" not in ann or "image_id" not in ann:
                raise ValueError(f"{where} needs 'bbox' and 'image_id'")
            if ann["image_id"] not in names:
                raise ValueError(f"{where}: image_id {ann['image_id']} is not in 'images'")
            table.setdefault(names[ann["image_id"]], []).append(_box(ann["bbox"], where))
    elif isinstance(data, list):
        for i, entry in enumerate(data):
            where = f"{path}: entry {i}"
            if not isinstance(entry, dict) or "bbox" not in entry:
                raise ValueError(f"{where} must be an object with 'bbox'")
            if entry.get("category_id", PERSON_CATEGORY) != PERSON_CATEGORY:
                continue
            box = _box(entry["bbox"], where)
            if "score" in entry:
                box = box[:4] + [float(entry["score"])]
            if "image_id" in entry:
                key = str(entry["image_id"])
            elif "image" in entry:
                key = str(entry["image"])
                if Path(key).name != key:  # also findable by file name alone
                    table.setdefault(Path(key).name, []).append(box)
            else:
                raise ValueError(f"{where} needs 'image_id' (COCO results) or 'image' (persons.json)")
            table.setdefault(key, []).append(box)
    else:
        raise ValueError(f"{path}: expected a list of detections/persons or a COCO file with 'annotations'")
    return BoxTable(table, str(path))


def load_detector(spec: str) -> Detector:
    """Import a detector hook given as 'module:function'."""
    module, sep, name = spec.partition(":")
    if not sep or not module or not name:
        raise ValueError(f"detector must be 'module:function', got {spec!r}")
    try:
        fn = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"cannot load detector {spec!r}: {exc}") from None
    if not callable(fn):
        raise ValueError(f"detector {spec!r} is not callable")
    return fn


def _detect(detector: Detector, image: np.ndarray, where: str) -> list[list[float]]:
    boxes = detector(image)
    return [_box(list(b), f"detector output for {where}") for b in (boxes if boxes is not None else [])]


def person_records(pred: Predictions, boxes: list[list[float]]) -> list[dict[str, Any]]:
    """Per-person JSON entries: box, 2D (x, y, visibility), 3D mm, visibility and body/head angles.

    ``phi_confidence`` (0 to 1; NaN if unknown, null once written to JSON) is how sharp the network's phi
    distribution was.
    """
    out = []
    for i, box in enumerate(boxes):
        out.append({
            "bbox": [float(v) for v in box[:4]],
            "score": float(box[4]) if len(box) > 4 else None,
            "joints_2d": np.concatenate([pred.joints_2d[i], pred.visibility[i, :, None]], axis=1).round(2).tolist(),
            "joints_3d_mm": pred.joints_3d[i].round(1).tolist(),
            "visibility": pred.visibility[i].round(4).tolist(),
            "body": {"theta": float(pred.body[i, 0]), "phi": float(pred.body[i, 1]),
                     "phi_confidence": round(float(pred.phi_confidence[i, 0]), 4)},
            "head": {"theta": float(pred.head[i, 0]), "phi": float(pred.head[i, 1]),
                     "phi_confidence": round(float(pred.phi_confidence[i, 1]), 4)},
        })
    return out


def _input_files(path: Path) -> list[Path]:
    if path.is_dir():
        files = sorted(p for p in path.rglob("*") if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
        if not files:
            raise ValueError(f"{path}: no image files ({', '.join(IMAGE_SUFFIXES)})")
        return files
    if path.is_file():
        if path.suffix.lower() not in IMAGE_SUFFIXES + VIDEO_SUFFIXES:
            raise ValueError(f"{path}: not an image or video file ({', '.join(IMAGE_SUFFIXES + VIDEO_SUFFIXES)})")
        return [path]
    raise FileNotFoundError(f"{path}: input not found")


def _video_frames(path: Path) -> Iterator[tuple[int, np.ndarray, float]]:
    import cv2

    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise ValueError(f"{path}: cannot open video")
    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0) or 25.0
    try:
        index = 0
        while True:
            ok, bgr = cap.read()
            if not ok:
                break
            yield index, np.ascontiguousarray(bgr[:, :, ::-1]), fps
            index += 1
    finally:
        cap.release()


def run_predict(
    predictor: Predictor,
    input_path: str | os.PathLike,
    out_dir: str | os.PathLike,
    *,
    boxes: BoxTable | None = None,
    detector: Detector | None = None,
    flip_test: bool = False,
    batch_size: int = 32,
    draw: bool = True,
    threshold: float = 0.5,
    fovy_deg: float = DEFAULT_FOVY_DEG,
) -> dict[str, Any]:
    """Predict every person of an image, a folder of images or a video; returns the summary (also summary.json).

    Writes ``<stem>.json`` (+ ``<stem>.png`` annotated) per image, or ``<stem>.json`` with one entry per frame
    (+ ``<stem>_annotated.mp4``) for a video. persons_per_second counts crop + model time only;
    wall_persons_per_second includes decoding, drawing and writing. Phi is in the camera frame: the predictor
    turns an allocentric checkpoint's phi there through the predicted hip pixel and a centred pinhole with
    vertical field of view `fovy_deg` (the camera's, when known).
    """
    from pedrec.draw import annotate_image, write_image

    if boxes is None and detector is None:
        raise ValueError("predict needs person boxes: give a boxes JSON or a detector hook")
    src, out = Path(input_path), Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files = _input_files(src)
    root = src if src.is_dir() else src.parent
    frame = predictor_frame(predictor)
    n_persons, n_images, model_seconds = 0, 0, 0.0
    t_start = time.perf_counter()

    def infer(image: np.ndarray, bxs: list[list[float]]) -> Predictions:
        nonlocal model_seconds, n_persons
        t0 = time.perf_counter()
        h, w = image.shape[:2]
        pred = predict_image_boxes(predictor, image, [b[:4] for b in bxs], flip_test, batch_size,
                                   K=intrinsics_from_fovy(w, h, fovy_deg)) if bxs else Predictions.concatenate([])
        model_seconds += time.perf_counter() - t0
        n_persons += len(bxs)
        return pred

    def annotated(image: np.ndarray, bxs: list[list[float]], pred: Predictions) -> np.ndarray:
        return annotate_image(image, bxs, pred.joints_2d, pred.visibility, pred.joints_3d, pred.body, pred.head,
                              threshold)

    outputs = []
    for path in files:
        rel = path.relative_to(root) if path.is_relative_to(root) else Path(path.name)
        stem = rel.with_suffix("").as_posix().replace("/", "__")
        if path.suffix.lower() in VIDEO_SUFFIXES:
            import cv2

            frames, writer, video_out = [], None, out / f"{stem}_annotated.mp4"
            with contextlib.ExitStack() as stack:  # the video appears under its name only once complete
                for index, image, fps in _video_frames(path):
                    if boxes is not None:
                        bxs = boxes.lookup(str(index)) or []
                    else:
                        bxs = _detect(detector, image, f"frame {index}")
                    pred = infer(image, bxs)
                    n_images += 1
                    frames.append({"frame": index, "persons": person_records(pred, bxs)})
                    if draw:
                        if writer is None:
                            tmp_video = stack.enter_context(atomic_path(video_out, suffix=".tmp.mp4"))
                            h, w = image.shape[:2]
                            writer = cv2.VideoWriter(str(tmp_video), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
                            stack.callback(writer.release)  # runs before atomic_path renames
                            if not writer.isOpened():
                                raise ValueError(f"cannot write video {video_out} (no mp4v encoder)")
                        writer.write(np.ascontiguousarray(annotated(image, bxs, pred)[:, :, ::-1]))
            if writer is not None:
                outputs.append(str(video_out))
            atomic_write_json(out / f"{stem}.json", {"video": str(path), "joint_names": list(JOINT_NAMES),
                                                     "frames": frames}, nan_as_null=True)
            continue
        from pedrec.dataset.files import ImageFile

        image = ImageFile(path)()
        bxs = boxes.for_file(path, root) if boxes is not None else _detect(detector, image, str(path))
        pred = infer(image, bxs)
        n_images += 1
        h, w = image.shape[:2]
        atomic_write_json(out / f"{stem}.json", {"image": str(path), "width": w, "height": h,
                                                 "joint_names": list(JOINT_NAMES),
                                                 "persons": person_records(pred, bxs)}, nan_as_null=True)
        if draw:
            png = out / f"{stem}.png"
            write_image(str(png), annotated(image, bxs, pred))
            outputs.append(str(png))
    wall = time.perf_counter() - t_start
    summary = {
        "input": str(src), "images": n_images, "persons": n_persons, "flip_test": bool(flip_test),
        "orientation_frame": frame, "fovy_deg": fovy_deg if frame != "camera" else None,
        "model_seconds": model_seconds, "wall_seconds": wall,
        "persons_per_second": n_persons / model_seconds if model_seconds > 0 else None,
        "wall_persons_per_second": n_persons / wall if wall > 0 else None,
        "annotated": outputs,
    }
    atomic_write_json(out / "summary.json", summary, nan_as_null=True)
    return summary
