"""`pedrec predict`: person boxes -> PedRecNet predictions, per-image JSON and annotated images or video.

Boxes come from a JSON file (COCO detection results, a COCO dataset file or a persons.json; read and checked
by :mod:`pedrec.boxes`) or a detector hook: ``--detector module:function``, a Python callable
``function(image) -> boxes`` taking an HxWx3 uint8 RGB image and returning ``[[x, y, w, h], ...]`` or
``[[x, y, w, h, score], ...]``. Nothing is downloaded; there is no default detector.

Outputs are written into a temporary folder that becomes the output folder only when every input is done
(:func:`pedrec.atomic.atomic_dir`); summary.json comes last. A failure (an undecodable image, say) leaves the
output folder as it was.
"""

from __future__ import annotations

import contextlib
import importlib
import os
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from pedrec.atomic import atomic_dir, atomic_path, atomic_write_json, check_output_dir, check_output_file
from pedrec.boxes import BoxTable, check_box, load_boxes
from pedrec.errors import InputError
from pedrec.eval.decode import Predictions, hip_rays
from pedrec.eval.inference import Predictor, predict_image_boxes, predictor_frame
from pedrec.geometry import change_phi_frame, intrinsics_from_fovy
from pedrec.skeleton import JOINT_NAMES

IMAGE_SUFFIXES: tuple[str, ...] = (".jpg", ".jpeg", ".png", ".bmp", ".webp")
VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".avi", ".mov", ".mkv", ".webm")
#: Vertical field of view assumed for a non-camera-frame checkpoint's camera-frame phi when none is given.
DEFAULT_FOVY_DEG = 55.0

Detector = Callable[[np.ndarray], Any]


class _Hook:
    """A detector hook that names itself in errors: its exceptions and malformed outputs become InputErrors."""

    def __init__(self, spec: str, fn: Detector) -> None:
        self.spec, self.fn = spec, fn

    def __call__(self, image: np.ndarray) -> Any:
        try:
            return self.fn(image)
        except Exception as exc:  # noqa: BLE001 - the user's hook failed; say which and how
            first = str(exc).strip().splitlines()[0][:120] if str(exc).strip() else ""
            raise InputError(f"{self.spec}: the detector failed ({type(exc).__name__}: {first})",
                             detail=str(exc)) from None


def load_detector(spec: str) -> Detector:
    """Import a detector hook given as 'module:function'."""
    module, sep, name = spec.partition(":")
    if not sep or not module or not name:
        raise ValueError(f"{spec}: detector must be 'module:function'")
    try:
        fn = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"{spec}: cannot load detector ({exc})") from None
    if not callable(fn):
        raise ValueError(f"{spec}: detector is not callable")
    return _Hook(spec, fn)


def _detect(detector: Detector, image: np.ndarray, where: str) -> list[list[float]]:
    name = getattr(detector, "spec", "detector")
    boxes = detector(image)
    if boxes is None:
        return []
    try:
        items = list(boxes)
    except TypeError:
        raise InputError(f"{name}: the detector returned {type(boxes).__name__}, not a list of boxes") from None
    if isinstance(boxes, (str, bytes)):
        raise InputError(f"{name}: the detector returned {type(boxes).__name__}, not a list of boxes")
    return [check_box(list(b) if isinstance(b, (list, tuple, np.ndarray)) else b, name, f"output for {where}")
            for b in items]


def crop_phi(pred: Predictions, frame: str, K: np.ndarray | None) -> np.ndarray:
    """(N, 2) [body, head] phi relative to each person's viewing ray (the allocentric frame: what a crop shows),
    from predictions whose body/head phi are camera-frame (`K`: the image's intrinsics) and the model's own phi
    in ``model_phi`` (from a model of `frame`)."""
    if frame == "allocentric" and pred.model_phi is not None:
        return np.asarray(pred.model_phi, np.float64)
    phi = np.stack([pred.body[:, 1], pred.head[:, 1]], axis=-1).astype(np.float64)
    if K is None or not len(pred):
        return phi
    rays = hip_rays(pred, K)
    return np.stack([change_phi_frame(phi[:, k], rays, "camera", "allocentric") for k in (0, 1)], axis=-1)


def person_records(pred: Predictions, boxes: list[list[float]], ids: list[str | None] | None = None,
                   phi_crop: np.ndarray | None = None) -> list[dict[str, Any]]:
    """Per-person JSON entries: box, 2D (x, y, visibility), 3D mm, visibility and body/head angles.

    ``phi_confidence`` (0 to 1; NaN if unknown, null once written to JSON) is how sharp the network's phi
    distribution was; ``phi_crop`` (when given) the phi relative to the viewing ray (:func:`crop_phi`); ``id`` the
    box's id when the boxes file gives one.
    """
    out = []
    for i, box in enumerate(boxes):
        rec = {
            "bbox": [float(v) for v in box[:4]],
            "score": float(box[4]) if len(box) > 4 else None,
            "joints_2d": np.concatenate([pred.joints_2d[i], pred.visibility[i, :, None]], axis=1).round(2).tolist(),
            "joints_3d_mm": pred.joints_3d[i].round(1).tolist(),
            "visibility": pred.visibility[i].round(4).tolist(),
            "body": {"theta": float(pred.body[i, 0]), "phi": float(pred.body[i, 1]),
                     "phi_confidence": round(float(pred.phi_confidence[i, 0]), 4)},
            "head": {"theta": float(pred.head[i, 0]), "phi": float(pred.head[i, 1]),
                     "phi_confidence": round(float(pred.phi_confidence[i, 1]), 4)},
        }
        if phi_crop is not None:
            rec["body"]["phi_crop"] = float(phi_crop[i, 0])
            rec["head"]["phi_crop"] = float(phi_crop[i, 1])
        if ids is not None and ids[i] is not None:
            rec = {"id": ids[i], **rec}
        out.append(rec)
    return out


def by_id(records: list[dict[str, Any]]) -> dict[str, dict[str, float]]:
    """{id: {body_phi, head_phi, body_phi_confidence}} of the records that carry an id: crop-relative phi (the
    frame of the real persons' labels), degrees."""
    out = {}
    for r in records:
        if "id" in r:
            out[r["id"]] = {"body_phi": round(r["body"]["phi_crop"], 2), "head_phi": round(r["head"]["phi_crop"], 2),
                            "body_phi_confidence": r["body"]["phi_confidence"]}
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

    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # our error below says it in one line; ffmpeg is quiet
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        raise ValueError(f"{path}: cannot open video (not a video file or an unsupported codec)")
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
    by_id_file: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Predict every person of an image, a folder of images or a video; returns the summary (also summary.json).

    With `by_id_file`, also writes ``{id: {body_phi, head_phi, body_phi_confidence}}`` of every box that has an id
    in the boxes file (crop-relative phi, :func:`by_id`) to that file, once everything else is done.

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
    check_output_dir(out)
    if by_id_file is not None:
        check_output_file(by_id_file, "predictions-by-id file")
        if boxes is None or not any(i is not None for v in boxes.ids.values() for i in v):
            raise InputError(f"{boxes.source if boxes else '--boxes'}: --by-id needs boxes with an 'id' field",
                             path=boxes.source if boxes else None)
    files = _input_files(src)  # every check before any work
    root = src if src.is_dir() else src.parent
    if boxes is not None:
        boxes.check_matches(files, root, video=any(f.suffix.lower() in VIDEO_SUFFIXES for f in files))
    frame = predictor_frame(predictor)
    n_persons, n_images, model_seconds = 0, 0, 0.0
    t_start = time.perf_counter()

    def infer(image: np.ndarray, bxs: list[list[float]]) -> tuple[Predictions, np.ndarray | None]:
        nonlocal model_seconds, n_persons
        t0 = time.perf_counter()
        h, w = image.shape[:2]
        K = intrinsics_from_fovy(w, h, fovy_deg)
        if not bxs:
            return Predictions.concatenate([]), None
        pred = predict_image_boxes(predictor, image, [b[:4] for b in bxs], flip_test, batch_size, K=K,
                                   keep_model_phi=True)
        model_seconds += time.perf_counter() - t0
        n_persons += len(bxs)
        return pred, crop_phi(pred, frame, K)

    def annotated(image: np.ndarray, bxs: list[list[float]], pred: Predictions) -> np.ndarray:
        return annotate_image(image, bxs, pred.joints_2d, pred.visibility, pred.joints_3d, pred.body, pred.head,
                              threshold)

    outputs = []
    ided: dict[str, dict[str, float]] = {}
    with atomic_dir(out) as work:  # the outputs appear in `out` only once every input is done
        for path in files:
            rel = path.relative_to(root) if path.is_relative_to(root) else Path(path.name)
            stem = rel.with_suffix("").as_posix().replace("/", "__")
            if path.suffix.lower() in VIDEO_SUFFIXES:
                import cv2

                frames, writer, video_out = [], None, work / f"{stem}_annotated.mp4"
                with contextlib.ExitStack() as stack:  # the video appears under its name only once complete
                    for index, image, fps in _video_frames(path):
                        if boxes is not None:
                            bxs = boxes.lookup(str(index)) or []
                        else:
                            bxs = _detect(detector, image, f"frame {index}")
                        pred, phi = infer(image, bxs)
                        n_images += 1
                        frames.append({"frame": index, "persons": person_records(pred, bxs, phi_crop=phi)})
                        if draw:
                            if writer is None:
                                tmp_video = stack.enter_context(atomic_path(video_out, suffix=".tmp.mp4"))
                                h, w = image.shape[:2]
                                fourcc = cv2.VideoWriter_fourcc(*"mp4v")
                                writer = cv2.VideoWriter(str(tmp_video), fourcc, fps, (w, h))
                                stack.callback(writer.release)  # runs before atomic_path renames
                                if not writer.isOpened():
                                    raise ValueError(f"{out / video_out.name}: cannot write video (no mp4v encoder)")
                            writer.write(np.ascontiguousarray(annotated(image, bxs, pred)[:, :, ::-1]))
                if not frames:
                    raise InputError(f"{path}: the video has no readable frames", path=path)
                if writer is not None:
                    outputs.append(str(out / video_out.name))
                atomic_write_json(work / f"{stem}.json", {"video": str(path), "joint_names": list(JOINT_NAMES),
                                                          "frames": frames}, nan_as_null=True)
                continue
            from pedrec.dataset.files import ImageFile

            image = ImageFile(path)()
            bxs = boxes.for_file(path, root) if boxes is not None else _detect(detector, image, str(path))
            ids = boxes.ids_for_file(path, root) if boxes is not None else None
            pred, phi = infer(image, bxs)
            n_images += 1
            h, w = image.shape[:2]
            records = person_records(pred, bxs, ids, phi_crop=phi)
            ided.update(by_id(records))
            atomic_write_json(work / f"{stem}.json", {"image": str(path), "width": w, "height": h,
                                                      "joint_names": list(JOINT_NAMES),
                                                      "persons": records}, nan_as_null=True)
            if draw:
                write_image(str(work / f"{stem}.png"), annotated(image, bxs, pred))
                outputs.append(str(out / f"{stem}.png"))
    wall = time.perf_counter() - t_start
    summary = {
        "input": str(src), "images": n_images, "persons": n_persons, "flip_test": bool(flip_test),
        "orientation_frame": frame, "fovy_deg": fovy_deg if frame != "camera" else None,
        "model_seconds": model_seconds, "wall_seconds": wall,
        "persons_per_second": n_persons / model_seconds if model_seconds > 0 else None,
        "wall_persons_per_second": n_persons / wall if wall > 0 else None,
        "annotated": outputs,
    }
    if by_id_file is not None:
        summary["by_id"] = {"file": str(by_id_file), "persons": len(ided)}
        atomic_write_json(by_id_file, dict(sorted(ided.items())), nan_as_null=True)
    atomic_write_json(out / "summary.json", summary, nan_as_null=True)
    return summary


__all__ = ["BoxTable", "by_id", "crop_phi", "load_boxes", "load_detector", "person_records", "run_predict"]
