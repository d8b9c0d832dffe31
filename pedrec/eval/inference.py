"""Batched person-crop inference shared by `pedrec eval` and `pedrec predict`.

A *predictor* is any object with ``input_size`` (H, W) and ``__call__(images) -> raw`` where images are
(B, 3, H, W) float32 ImageNet-normalised crops and raw is a dict of numpy arrays in the network's
normalised units (``joints_2d``, ``joints_3d``, ``visibility``, ``orientation``), and optionally
``orientation_frame`` (the frame its phi is in; "camera" when absent). :class:`ModelPredictor` wraps a
PedRecNet (its frame is the model config's); tests plug in exact "oracle" predictors. Torch is imported only
by ModelPredictor.

:func:`predict_image_boxes` and :func:`predict_samples` return camera-frame angles always
(:func:`pedrec.eval.decode.to_camera_frame`), plus the model's own phi in ``model_phi`` when asked.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import Any, Protocol

import numpy as np

from pedrec.eval.decode import Predictions, decode_outputs, hip_rays, merge_flip, to_camera_frame, viewing_rays
from pedrec.transforms.augment import normalize_image
from pedrec.transforms.crops import BOX_PADDING, box_to_center_size, crop_affine, warp_image


class Predictor(Protocol):
    input_size: tuple[int, int]

    def __call__(self, images: np.ndarray) -> dict[str, np.ndarray]: ...


def predictor_frame(predictor: Predictor) -> str:
    """The orientation frame of a predictor's phi ("camera" unless it says otherwise)."""
    return str(getattr(predictor, "orientation_frame", "camera"))


class ModelPredictor:
    """A PedRecNet as a predictor: torch.no_grad, eval mode, optional bf16 autocast (CPU or CUDA)."""

    def __init__(self, model: Any, device: str = "cpu", bf16: bool = False) -> None:
        import torch

        self.torch = torch
        self.device = torch.device(device)
        self.model = model.to(self.device).eval()
        self.input_size = tuple(model.config.input_size)
        self.orientation_frame = str(model.config.orientation_frame)
        self.bf16 = bool(bf16)

    def __call__(self, images: np.ndarray) -> dict[str, np.ndarray]:
        from pedrec.nn.softargmax import circular_resultant

        torch = self.torch
        x = torch.from_numpy(np.ascontiguousarray(images, dtype=np.float32)).to(self.device)
        with torch.no_grad(), torch.autocast(self.device.type, dtype=torch.bfloat16, enabled=self.bf16):
            out = self.model(x)
        return {
            "joints_2d": out.joints_2d.float().cpu().numpy(),
            "joints_3d": out.joints_3d.float().cpu().numpy(),
            "visibility": out.visibility.float().cpu().numpy(),
            "orientation": out.orientation.float().cpu().numpy(),
            "phi_confidence": torch.stack(
                [circular_resultant(out.body_phi_logits), circular_resultant(out.head_phi_logits)], dim=-1
            ).cpu().numpy(),
        }


def set_threads(n: int) -> None:
    """Set torch's CPU thread count (on a busy machine 1 thread can be far faster than spinning several)."""
    if n < 1:
        raise ValueError(f"--threads must be >= 1, got {n}")
    import torch

    torch.set_num_threads(int(n))


def load_predictor(checkpoint: str, device: str = "cpu", bf16: bool = False) -> tuple[Predictor, dict]:
    """Load a checkpoint written by pedrec.nn.checkpoint.save -> (predictor, checkpoint extra).

    ``builtin:blazepose`` is off-the-shelf BlazePose instead (:mod:`pedrec.eval.blazepose_readout`; extra is {}).
    """
    from pedrec.eval.blazepose_readout import NAME as BLAZEPOSE
    from pedrec.nn import checkpoint as ckpt

    if str(checkpoint) == BLAZEPOSE:
        from pedrec.eval.blazepose_readout import BlazePosePredictor

        return BlazePosePredictor(device=device), {}

    model, extra = ckpt.load(checkpoint, map_location=device)
    return ModelPredictor(model, device=device, bf16=bf16), extra


def crop_box(
    image: np.ndarray, bbox: np.ndarray, input_size: tuple[int, int], flip: bool = False, padding: float = BOX_PADDING
) -> tuple[np.ndarray, np.ndarray]:
    """The normalised (3, H, W) crop of a person box and its image->crop affine (mirrored when `flip`)."""
    h, w = input_size
    center, size = box_to_center_size(bbox, w / h, padding)
    affine = crop_affine(center, size, input_size, flip=flip)
    return normalize_image(warp_image(image, affine, input_size)), affine


def predict_crops(
    predictor: Predictor, images: np.ndarray, affines: np.ndarray, flip_test: bool = False,
    flipped: tuple[np.ndarray, np.ndarray] | None = None,
) -> Predictions:
    """Run one batch of crops; with `flip_test` the flipped crops (images, affines) run in the same call."""
    n = images.shape[0]
    if flip_test:
        if flipped is None:
            raise ValueError("flip test needs the flipped crops")
        raw = predictor(np.concatenate([images, flipped[0]]))
        both = decode_outputs(raw, np.concatenate([affines, flipped[1]]), predictor.input_size)
        return merge_flip(both.take(slice(0, n)), both.take(slice(n, 2 * n)))
    return decode_outputs(predictor(images), affines, predictor.input_size)


def predict_image_boxes(
    predictor: Predictor, image: np.ndarray, boxes: Sequence[Sequence[float]], flip_test: bool = False,
    batch_size: int = 32, K: np.ndarray | None = None, keep_model_phi: bool = False,
) -> Predictions:
    """Predictions for person boxes (x, y, w, h) of one image.

    Camera-frame phi needs the image's intrinsics `K` (3, 3) for a model of another frame; without K its phi
    stays in the model's frame. `keep_model_phi` also returns the model's own phi (``model_phi``).
    """
    parts = []
    for start in range(0, len(boxes), batch_size):
        chunk = boxes[start : start + batch_size]
        crops = [crop_box(image, b, predictor.input_size) for b in chunk]
        flipped = None
        if flip_test:
            fc = [crop_box(image, b, predictor.input_size, flip=True) for b in chunk]
            flipped = (np.stack([c[0] for c in fc]), np.stack([c[1] for c in fc]))
        parts.append(
            predict_crops(predictor, np.stack([c[0] for c in crops]), np.stack([c[1] for c in crops]), flip_test,
                          flipped)
        )
    pred = Predictions.concatenate(parts)
    rays = hip_rays(pred, K) if K is not None else np.full((len(pred), 3), np.nan)
    return to_camera_frame(pred, predictor_frame(predictor), rays, keep_model_phi)


def _cached_image(sample: Any, cache: dict | None) -> np.ndarray:
    """Decode a sample's image, once per run of consecutive samples from the same image file."""
    key = getattr(sample.image_loader, "path", None)  # ImageFile loaders; others are decoded every time
    if cache is None or key is None:
        return sample.load_image()
    if cache.get("key") != key:
        cache.update(key=key, image=sample.load_image())
    return cache["image"]


def _prepare(sample: Any, input_size: tuple[int, int], flip_test: bool, cache: dict | None) -> tuple:
    image = _cached_image(sample, cache)
    crop = crop_box(image, sample.bbox, input_size)
    return crop + (crop_box(image, sample.bbox, input_size, flip=True) if flip_test else ())


def _batches(samples: Iterable[Any], size: int) -> Iterator[list[Any]]:
    batch: list[Any] = []
    for s in samples:
        batch.append(s)
        if len(batch) == size:
            yield batch
            batch = []
    if batch:
        yield batch


def predict_samples(
    predictor: Predictor,
    samples: Iterable[Any],
    flip_test: bool = False,
    batch_size: int = 32,
    on_sample: Callable[[Any], None] | None = None,
    progress: Any = None,
    workers: int = 0,
    keep_model_phi: bool = False,
) -> tuple[Predictions, float]:
    """Predict every Sample (its bbox on its image) in order -> (predictions, seconds spent predicting).

    Phi is in the camera frame, turned there through :func:`pedrec.eval.decode.viewing_rays` of each sample's
    intrinsics or hip position (neither: it stays in the model's frame); `keep_model_phi` also returns the
    model's own phi. The seconds cover image decoding, cropping and the model, not reading the samples' labels.
    `on_sample` sees each sample in order (to gather labels in one pass); `progress` is an optional
    tqdm-like object with ``update(n)``. With `workers` > 0, images of the next batch are decoded and
    cropped in that many threads while the model runs on the current one (OpenCV releases the GIL).
    """
    if batch_size < 1:
        raise ValueError(f"batch size must be >= 1, got {batch_size}")
    if workers < 0:
        raise ValueError(f"workers must be >= 0, got {workers}")
    parts: list[Predictions] = []
    cache: dict = {}
    seconds = 0.0
    rays_of: list[tuple[np.ndarray, np.ndarray]] = []  # (K, hip position) of each sample, NaN where unknown

    def seen(batch: list[Any]) -> None:
        for s in batch:
            if on_sample is not None:
                on_sample(s)
            K, hip = getattr(s, "K", None), getattr(s, "env_position", None)
            rays_of.append((np.full((3, 3), np.nan) if K is None else np.asarray(K, np.float64),
                            np.full(3, np.nan) if hip is None else np.asarray(hip, np.float64)))

    def finish() -> Predictions:
        pred = Predictions.concatenate(parts)
        frame = predictor_frame(predictor)
        if frame == "camera" or not rays_of:
            return to_camera_frame(pred, frame, np.full((len(pred), 3), np.nan), keep_model_phi)
        rays, _ = viewing_rays(pred, np.stack([k for k, _ in rays_of]), np.stack([h for _, h in rays_of]))
        return to_camera_frame(pred, frame, rays, keep_model_phi)

    def run(prepared: list[tuple]) -> None:
        flipped = (np.stack([c[2] for c in prepared]), np.stack([c[3] for c in prepared])) if flip_test else None
        images, affines = np.stack([c[0] for c in prepared]), np.stack([c[1] for c in prepared])
        parts.append(predict_crops(predictor, images, affines, flip_test, flipped))
        if progress is not None:
            progress.update(len(prepared))

    size = tuple(predictor.input_size)
    if workers == 0:
        for batch in _batches(samples, batch_size):
            seen(batch)
            t0 = time.perf_counter()
            run([_prepare(s, size, flip_test, cache) for s in batch])
            seconds += time.perf_counter() - t0
        return finish(), seconds

    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(max_workers=workers) as pool:
        pending: list | None = None
        for batch in _batches(samples, batch_size):
            seen(batch)
            t0 = time.perf_counter()
            futures = [pool.submit(_prepare, s, size, flip_test, None) for s in batch]
            if pending is not None:
                run([f.result() for f in pending])
            pending = futures
            seconds += time.perf_counter() - t0
        if pending is not None:
            t0 = time.perf_counter()
            run([f.result() for f in pending])
            seconds += time.perf_counter() - t0
    return finish(), seconds


__all__ = [
    "ModelPredictor",
    "Predictor",
    "crop_box",
    "load_predictor",
    "predict_crops",
    "predict_image_boxes",
    "predict_samples",
    "predictor_frame",
    "set_threads",
]
