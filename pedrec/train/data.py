"""Training data: dataset sources -> torch Dataset/DataLoader with weighted, deterministic mixing.

Every random choice is a pure function of the run seed:
  * the epoch plan (which source and sample fills each of the ``epoch_size`` slots) of (seed, epoch);
  * the augmentation of the slot at position p of epoch e of ``numpy.random.default_rng([seed, e, p])``,
so the batches are identical for any number of workers and after a resume, independent of worker seeding.

Mixing: each epoch draws ``round(epoch_size * w_i / sum w)`` samples from source i (largest remainder), taken
from a per-source stream of seeded permutations, so a source is used evenly before any of its samples repeats;
the slots are then shuffled. Under DDP rank r takes slots r, r + world, ... of the same plan.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, Sampler

from pedrec.dataset.files import check_image_files
from pedrec.dataset.kinds import open_kind
from pedrec.dataset.sample import Sample
from pedrec.train.config import AugmentSettings, DataConfig, DatasetConfig
from pedrec.transforms.augment import (
    NO_AUGMENTATION,
    AugmentConfig,
    augment_sample,
    encode_sample,
    to_model_frame,
)
from pedrec.transforms.crops import BOX_PADDING, box_to_center_size, transform_points, warp_image
from pedrec.transforms.photometric import apply_photometric

#: Batch keys carrying the label flags of each task (cleared when the task is off in a stage).
TASK_FLAGS: dict[str, tuple[str, ...]] = {
    "joints_2d": ("joints_2d_valid",),
    "joints_3d": ("joints_3d_valid",),
    "visibility": ("visibility_supported",),
    "orientation": ("has_body_theta", "has_body_phi", "has_head_theta", "has_head_phi"),
}


class IndexedView(Sequence):
    """A subset of a sample sequence by index (subsampling, caps)."""

    def __init__(self, base: Sequence[Sample], indices: np.ndarray, name: str) -> None:
        self.base, self.indices, self.name = base, np.asarray(indices, dtype=np.int64), name

    def __len__(self) -> int:
        return len(self.indices)

    def __getitem__(self, i: int) -> Sample:  # type: ignore[override]
        return self.base[int(self.indices[i])]


def open_source(cfg: DatasetConfig) -> IndexedView:
    """Open one configured dataset through :mod:`pedrec.dataset.kinds`; apply ``subsample`` / ``max_samples``."""
    base = open_kind(cfg.kind, cfg.path, cfg.images or None, cfg.options())
    check_image_files(base, repr(cfg.label))  # a missing image fails before the run starts, not in an epoch
    idx = np.arange(0, len(base), cfg.subsample)
    if cfg.max_samples:
        idx = idx[: cfg.max_samples]
    if len(idx) == 0:
        raise ValueError(f"dataset {cfg.label!r} ({cfg.path}) has no samples")
    return IndexedView(base, idx, cfg.label)


def source_counts(sizes: Sequence[int], weights: Sequence[float], epoch_size: int) -> np.ndarray:
    """Samples per source in one epoch: proportional to the weights, rounded by largest remainder."""
    w = np.asarray(weights, dtype=np.float64) * (np.asarray(sizes) > 0)
    if w.sum() <= 0:
        raise ValueError("no dataset with a positive weight and at least one sample")
    exact = epoch_size * w / w.sum()
    counts = np.floor(exact).astype(np.int64)
    rest = epoch_size - counts.sum()
    order = np.argsort(-(exact - counts), kind="stable")
    counts[order[:rest]] += 1
    return counts


def _stream(size: int, start: int, count: int, seed: int, source: int) -> np.ndarray:
    """Items [start, start + count) of the concatenation of seeded permutations of range(size)."""
    out = []
    k, end = start // size, start + count
    while k * size < end:
        perm = np.random.default_rng([seed, 7919, source, k]).permutation(size)
        lo, hi = max(start - k * size, 0), min(end - k * size, size)
        out.append(perm[lo:hi])
        k += 1
    return np.concatenate(out) if out else np.zeros(0, np.int64)


def plan_epoch(
    sizes: Sequence[int], weights: Sequence[float], epoch_size: int, seed: int, epoch: int
) -> np.ndarray:
    """(epoch_size, 2) [source, sample index] slots of one epoch (see the module doc)."""
    counts = source_counts(sizes, weights, epoch_size)
    parts = []
    for s, (n, c) in enumerate(zip(sizes, counts, strict=True)):
        if c:
            idx = _stream(int(n), epoch * int(c), int(c), seed, s)
            parts.append(np.stack([np.full(c, s, np.int64), idx], axis=1))
    plan = np.concatenate(parts)
    return plan[np.random.default_rng([seed, 104729, epoch]).permutation(len(plan))]


class MixSampler(Sampler):
    """Yields (epoch, slot, source, index) tuples of this rank's share of the epoch plan."""

    def __init__(self, sizes: Sequence[int], epoch_size: int, seed: int, rank: int = 0, world: int = 1) -> None:
        self.sizes = [int(s) for s in sizes]
        self.epoch_size, self.seed, self.rank, self.world = int(epoch_size), int(seed), rank, world
        self.epoch = 0
        self.weights: list[float] = [1.0] * len(sizes)

    def set_epoch(self, epoch: int, weights: Sequence[float]) -> None:
        self.epoch, self.weights = int(epoch), [float(w) for w in weights]

    def __len__(self) -> int:
        return self.epoch_size // self.world

    def __iter__(self) -> Iterator[tuple[int, int, int, int]]:
        plan = plan_epoch(self.sizes, self.weights, self.epoch_size, self.seed, self.epoch)
        n = len(self)
        slots = np.arange(self.rank, n * self.world, self.world)
        for slot in slots:
            yield self.epoch, int(slot), int(plan[slot, 0]), int(plan[slot, 1])


def _tensors(item: Mapping[str, np.ndarray], hip: np.ndarray | None, source: int) -> dict[str, torch.Tensor]:
    out = {k: torch.from_numpy(np.array(v, copy=True)) for k, v in item.items()}
    out["hip_position"] = torch.from_numpy(np.zeros(3, np.float32) if hip is None else hip.astype(np.float32))
    out["has_hip_position"] = torch.tensor(hip is not None)
    out["source"] = torch.tensor(source, dtype=torch.int64)
    return out


@dataclass
class _Common:
    sources: Sequence[Sequence[Sample]]
    output_size: tuple[int, int]
    orientation_frame: str


def precrop(sample: Sample, output_size: tuple[int, int], margin: float, min_scale: float) -> tuple[Sample, np.ndarray]:
    """Cut the region around the person that any augmented crop can reach -> (sample in its pixels, region image).

    The region is `margin` x the unaugmented crop box, resampled so that a crop zoomed in to `min_scale` still
    has at least one source pixel per output pixel (never upsampled beyond the source resolution).
    """
    out_h, out_w = output_size
    center, size = box_to_center_size(sample.bbox, out_w / out_h, BOX_PADDING)
    region = size * margin
    k = min(1.0, (out_w / min_scale * margin) / region[0])
    res = (max(int(np.ceil(region[1] * k)), 1), max(int(np.ceil(region[0] * k)), 1))  # (h, w)
    origin = center - region / 2.0
    affine = np.array([[k, 0.0, -k * origin[0]], [0.0, k, -k * origin[1]]])
    image = warp_image(sample.load_image(), affine, res)
    bbox = np.asarray(sample.bbox, np.float64)
    moved = dataclasses.replace(
        sample,
        bbox=np.array([k * (bbox[0] - origin[0]), k * (bbox[1] - origin[1]), k * bbox[2], k * bbox[3]], np.float32),
        joints_2d=transform_points(sample.joints_2d, affine),
        image_loader=None,
    )
    return moved, image


class TrainDataset(Dataset):
    """Indexed by :class:`MixSampler` tuples; crops and augments in the DataLoader workers.

    With ``cache_crops`` > 0 each worker keeps up to that many samples with their pre-cropped person region
    (:func:`precrop`), so that a cached sample costs one small affine warp instead of an HDF5 read and a full
    image decode. The region is resampled once more than without the cache, which blurs slightly.
    """

    def __init__(
        self,
        sources: Sequence[Sequence[Sample]],
        output_size: tuple[int, int],
        augment: AugmentSettings,
        seed: int,
        orientation_frame: str = "camera",
        cache_crops: int = 0,
    ) -> None:
        self.c = _Common(sources, output_size, orientation_frame)
        self.augment = augment
        self.aug_config = AugmentConfig(augment.scale, augment.rotation_deg, augment.rotation_prob, augment.flip_prob)
        self.seed = int(seed)
        self.cache_crops = int(cache_crops)
        rot = augment.rotation_prob > 0 and augment.rotation_deg > 0
        self.margin = (1.0 + augment.scale) * (1.45 if rot else 1.05)
        self.min_scale = max(1.0 - augment.scale, 0.1)
        self._crops: dict[tuple[int, int], tuple[Sample, np.ndarray | None, np.ndarray]] = {}

    def __len__(self) -> int:
        return sum(len(s) for s in self.c.sources)

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_crops"] = {}
        return state

    def _sample(self, source: int, index: int) -> tuple[Sample, np.ndarray | None, np.ndarray | None]:
        """-> (sample, hip, image or None). With caching on, every sample goes through :func:`precrop`, cached or
        not, so the output does not depend on what a worker has cached (exact resume, any worker count)."""
        if not self.cache_crops:
            sample, hip = to_model_frame(self.c.sources[source][index], self.c.orientation_frame)
            return sample, hip, None
        key = (source, index)
        if key in self._crops:
            sample, hip, image = self._crops[key]
            return sample, hip, image
        sample, hip = to_model_frame(self.c.sources[source][index], self.c.orientation_frame)
        moved, image = precrop(sample, self.c.output_size, self.margin, self.min_scale)
        if len(self._crops) < self.cache_crops:
            self._crops[key] = (moved, hip, image)
        return moved, hip, image

    def __getitem__(self, key: tuple[int, int, int, int]) -> dict[str, torch.Tensor]:
        epoch, slot, source, index = key
        sample, hip, image = self._sample(source, index)
        if self.augment.enabled:
            rng = np.random.default_rng([self.seed, epoch, slot])
            photometric = None
            if self.augment.photometric.prob > 0:  # its own stream: turning it on leaves the crops' draws alone
                prng = np.random.default_rng([self.seed, epoch, slot, 1])

                def photometric(crop: np.ndarray) -> np.ndarray:
                    return apply_photometric(crop, prng, self.augment.photometric)

            item = augment_sample(sample, rng, self.aug_config, self.c.output_size, image, photometric=photometric)
        else:
            item = encode_sample(sample, NO_AUGMENTATION, self.c.output_size, image)
        return _tensors(item, hip, source)


class EvalDataset(Dataset):
    """All samples of the validation sources in order, without augmentation."""

    def __init__(
        self,
        sources: Sequence[Sequence[Sample]],
        output_size: tuple[int, int],
        orientation_frame: str = "camera",
        max_per_source: int = 0,
    ) -> None:
        self.c = _Common(sources, output_size, orientation_frame)
        self.items = [
            (s, i) for s, src in enumerate(sources) for i in range(min(len(src), max_per_source or len(src)))
        ]

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        source, index = self.items[i]
        sample, hip = to_model_frame(self.c.sources[source][index], self.c.orientation_frame)
        return _tensors(encode_sample(sample, NO_AUGMENTATION, self.c.output_size), hip, source)


def mask_tasks(batch: dict[str, torch.Tensor], tasks: Sequence[str]) -> dict[str, torch.Tensor]:
    """Clear the label flags of the tasks not in `tasks` (a stage trains only its tasks)."""
    out = dict(batch)
    for task, keys in TASK_FLAGS.items():
        if task not in tasks:
            for k in keys:
                out[k] = torch.zeros_like(out[k])
    return out


def worker_init(worker_id: int) -> None:
    """One thread per worker for OpenCV and torch (the training process owns the cores)."""
    import cv2

    cv2.setNumThreads(1)
    torch.set_num_threads(1)


def make_loader(
    dataset: Dataset,
    batch_size: int,
    workers: int,
    sampler: Sampler | None = None,
    drop_last: bool = False,
    prefetch_factor: int = 4,
    pin_memory: bool = False,
    seed: int = 0,
    start_method: str = "forkserver",
) -> DataLoader:
    """A DataLoader with persistent workers (when workers > 0); it never draws from the global torch RNG.

    Workers start with `start_method`; the default "forkserver" gives them a clean process: a worker forked
    from a parent that had already used OpenCV's thread pool can hang in cv2.warpAffine.
    """
    kwargs: dict = {}
    if workers > 0:
        kwargs = {"persistent_workers": True, "prefetch_factor": prefetch_factor, "worker_init_fn": worker_init,
                  "multiprocessing_context": start_method}
    return DataLoader(
        dataset,
        batch_size=batch_size,
        sampler=sampler,
        shuffle=False,
        num_workers=workers,
        drop_last=drop_last,
        pin_memory=pin_memory,
        generator=torch.Generator().manual_seed(seed),
        **kwargs,
    )


@dataclass
class TrainData:
    """The opened training sources, their sampler, dataset and loader."""

    names: list[str]
    sizes: list[int]
    weights: list[float]
    sampler: MixSampler
    loader: DataLoader

    def stage_weights(self, datasets: Sequence[str]) -> list[float]:
        """Source weights for a stage that uses only `datasets` (empty: all)."""
        return [w if not datasets or n in datasets else 0.0 for n, w in zip(self.names, self.weights, strict=True)]


def build_train_data(
    data: DataConfig,
    output_size: tuple[int, int],
    augment: AugmentSettings,
    seed: int,
    orientation_frame: str,
    rank: int = 0,
    world: int = 1,
    pin_memory: bool = False,
) -> TrainData:
    if not data.train:
        raise ValueError("data.train: no training dataset configured")
    present = []
    for d in data.train:
        if d.optional and (gone := d.missing()):
            print(f"data.train: optional source {d.label!r} left out (missing: {', '.join(gone)})", flush=True)
        else:
            present.append(d)
    if not present:
        raise ValueError("data.train: every source is optional and missing")
    sources = [open_source(d) for d in present]
    sizes = [len(s) for s in sources]
    epoch_size = data.epoch_size or sum(sizes)
    if epoch_size // world < data.batch_size and data.drop_last:
        raise ValueError(
            f"data.epoch_size: {epoch_size} samples over {world} rank(s) is less than one batch of {data.batch_size}"
        )
    sampler = MixSampler(sizes, epoch_size, seed, rank, world)
    ds = TrainDataset(sources, output_size, augment, seed, orientation_frame, data.cache_crops)
    loader = make_loader(ds, data.batch_size, data.workers, sampler, data.drop_last, data.prefetch_factor,
                         pin_memory, seed, data.start_method)
    return TrainData([d.label for d in present], sizes, [d.weight for d in present], sampler, loader)


def build_val_loader(
    data: DataConfig, output_size: tuple[int, int], orientation_frame: str, pin_memory: bool = False
) -> tuple[list[str], list[int], DataLoader] | None:
    if not data.val:
        return None
    sources = [open_source(d) for d in data.val]
    ds = EvalDataset(sources, output_size, orientation_frame, data.val_max_samples)
    sizes = [min(len(s), data.val_max_samples or len(s)) for s in sources]
    loader = make_loader(ds, data.val_batch_size, min(data.workers, 2), None, False, data.prefetch_factor, pin_memory,
                         0, data.start_method)
    return [d.label for d in data.val], sizes, loader
