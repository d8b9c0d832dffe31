"""Typed training configuration (loaded with :func:`pedrec.config.load_config`).

Relative dataset paths are resolved against the directory of the config file that was loaded (the
leaf file, after inheritance); if nothing exists there, against the current working directory.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pedrec.config import ConfigError, apply_overrides, deep_merge, from_dict, load_yaml_with_inheritance
from pedrec.dataset.kinds import KIND_NAMES, dataset_kind
from pedrec.nn.config import ModelConfig
from pedrec.nn.pretrained import prior_names
from pedrec.transforms.photometric import PhotometricConfig

DATASET_KINDS: tuple[str, ...] = KIND_NAMES
TASK_NAMES: tuple[str, ...] = ("joints_2d", "joints_3d", "visibility", "orientation")
#: DatasetConfig fields passed to the dataset kind as options, when set and accepted by the kind.
_KIND_OPTION_FIELDS: tuple[str, ...] = ("mebow", "coco", "cameras", "split")


@dataclass
class DatasetConfig:
    """One source of samples, opened through :mod:`pedrec.dataset.kinds` (as `pedrec eval` opens a spec).

    kind: pedrec (a PedRec-format directory, e.g. a simgen render), coco, mebow, h36m, tud or real_persons.
    path: pedrec: the dataset directory; coco: the annotation JSON; mebow: the MEBOW orientation JSON;
      h36m: the annotation npz (with images) or the mmpose root folder; tud: the dataset root;
      real_persons: the persons.json.
    images: coco/mebow/h36m image folder (coco/mebow default: the JSON's folder). cameras: h36m cameras.pkl.
    mebow: coco MEBOW orientation JSON. coco: mebow's COCO keypoints JSON.
    split: tud/h36m split. weight: relative sampling weight in the mix. subsample: keep every n-th sample.
    max_samples: keep at most this many (after subsampling; 0 = all).
    optional: leave the source out of training (with a message) when one of its files or folders is missing, e.g.
      COCO or MEBOW in a recipe meant for machines that may not have them.
    """

    kind: str = field(default="pedrec", metadata={"choices": KIND_NAMES})
    path: str = ""
    name: str = ""
    images: str = ""
    cameras: str = ""
    mebow: str = ""
    coco: str = ""
    split: str = "train"
    weight: float = field(default=1.0, metadata={"min": 0.0})
    subsample: int = field(default=1, metadata={"min": 1})
    max_samples: int = field(default=0, metadata={"min": 0})
    optional: bool = False

    def missing(self) -> list[str]:
        """The configured files and folders of this source that do not exist."""
        return [f"{k}={getattr(self, k)}" for k in ("path", "images", "cameras", "mebow", "coco")
                if getattr(self, k) and not Path(getattr(self, k)).exists()]

    def validate(self) -> None:
        if not self.path:
            raise ValueError("path: required (a dataset directory or annotation file)")
        accepted = dataset_kind(self.kind).options
        for key in _KIND_OPTION_FIELDS:
            if key != "split" and getattr(self, key) and key not in accepted:
                raise ValueError(f"{key}: not an option of kind {self.kind!r} (its options: "
                                 f"{', '.join(accepted) or 'none'})")

    def options(self) -> dict[str, str]:
        """The options of :func:`pedrec.dataset.kinds.open_kind` that this source sets."""
        accepted = dataset_kind(self.kind).options
        return {k: str(getattr(self, k)) for k in _KIND_OPTION_FIELDS if k in accepted and getattr(self, k)}

    @property
    def label(self) -> str:
        return self.name or Path(self.path).stem or self.kind


@dataclass
class DataConfig:
    """Training and validation sources, loader settings and the sampling plan."""

    train: list[DatasetConfig] = field(default_factory=list)
    val: list[DatasetConfig] = field(default_factory=list)
    epoch_size: int = field(default=0, metadata={"min": 0})  # samples per epoch; 0 = sum of source sizes
    batch_size: int = field(default=32, metadata={"min": 1})
    val_batch_size: int = field(default=64, metadata={"min": 1})
    val_max_samples: int = field(default=0, metadata={"min": 0})  # per validation source; 0 = all
    workers: int = field(default=2, metadata={"min": 0})
    prefetch_factor: int = field(default=4, metadata={"min": 1})
    cache_crops: int = field(default=0, metadata={"min": 0})  # pre-cropped person regions kept per worker
    start_method: Literal["fork", "forkserver", "spawn"] = "forkserver"  # how loader workers start
    drop_last: bool = True


@dataclass
class AugmentSettings:
    """Augmentation (pedrec.transforms.augment.AugmentConfig fields); enabled=false trains on plain crops."""

    enabled: bool = True
    scale: float = field(default=0.25, metadata={"min": 0.0, "max": 0.9})
    rotation_deg: float = field(default=30.0, metadata={"min": 0.0, "max": 180.0})
    rotation_prob: float = field(default=0.5, metadata={"min": 0.0, "max": 1.0})
    flip_prob: float = field(default=0.5, metadata={"min": 0.0, "max": 1.0})
    # colour, blur, noise, resolution, JPEG and random erasing of the crop (pedrec.transforms.photometric); off
    # unless photometric.prob > 0
    photometric: PhotometricConfig = field(default_factory=PhotometricConfig)


@dataclass
class StageConfig:
    """One curriculum stage, run `cycles` times. A cycle is a frozen phase then an unfrozen phase.

    frozen phase: `frozen_epochs` epochs, backbone frozen, 1cycle to `lr` on the other groups.
    unfrozen phase: `unfrozen_epochs` epochs, 1cycle to `backbone_lr` (backbone) and `unfrozen_lr` (rest).
    tasks: the losses trained in this stage (labels of the others are masked out).
    datasets: names of data.train sources used in this stage (empty: all).
    """

    name: str = "stage"
    tasks: list[str] = field(default_factory=lambda: list(TASK_NAMES))
    datasets: list[str] = field(default_factory=list)
    cycles: int = field(default=1, metadata={"min": 1})
    frozen_epochs: int = field(default=0, metadata={"min": 0})
    unfrozen_epochs: int = field(default=1, metadata={"min": 0})
    lr: float = field(default=4e-3, metadata={"min": 0.0})
    backbone_lr: float = field(default=2e-4, metadata={"min": 0.0})
    unfrozen_lr: float = field(default=4e-4, metadata={"min": 0.0})

    def validate(self) -> None:
        bad = [t for t in self.tasks if t not in TASK_NAMES]
        if bad:
            raise ValueError(f"tasks: unknown task {bad[0]!r} (known: {', '.join(TASK_NAMES)})")
        if not self.tasks:
            raise ValueError("tasks: at least one task is needed")
        if self.frozen_epochs + self.unfrozen_epochs < 1:
            raise ValueError("frozen_epochs + unfrozen_epochs must be at least 1")


@dataclass
class OptimConfig:
    """AdamW and the 1cycle shape (shared by all stages)."""

    weight_decay: float = field(default=1e-2, metadata={"min": 0.0})
    betas: tuple[float, float] = (0.9, 0.999)
    eps: float = field(default=1e-8, metadata={"min": 0.0})
    pct_start: float = field(default=0.3, metadata={"min": 0.0, "max": 1.0})
    div_factor: float = field(default=25.0, metadata={"min": 1.0})
    final_div_factor: float = field(default=1e4, metadata={"min": 1.0})
    grad_clip: float = field(default=0.0, metadata={"min": 0.0})  # 0 = off
    uncertainty_weighting: bool = True
    freeze_bn: bool = True  # backbone BatchNorm in eval mode (running stats frozen) while it is frozen


@dataclass
class LrFindConfig:
    """`pedrec lr-find` range test."""

    min_lr: float = field(default=1e-7, metadata={"min": 0.0})
    max_lr: float = field(default=1.0, metadata={"min": 0.0})
    steps: int = field(default=100, metadata={"min": 2})
    smoothing: float = field(default=0.05, metadata={"min": 0.01, "max": 1.0})  # EMA weight of a new loss
    diverge_factor: float = field(default=4.0, metadata={"min": 1.0})


@dataclass
class TrainConfig:
    """A whole training run."""

    name: str = "run"
    seed: int = 0
    out: str = "runs/run"
    device: str = "auto"  # auto | cpu | cuda | cuda:N
    # auto: AMP on CUDA; on a CPU bf16 where it computes bf16 natively and measured faster, else fp32
    # (pedrec.train.precision). channels_last auto: kept only where measured faster (always on CUDA).
    precision: Literal["auto", "fp32", "bf16", "amp"] = "auto"
    channels_last: bool | Literal["auto"] = "auto"
    threads: int = field(default=0, metadata={"min": 0})  # torch intra-op threads; 0 = leave torch's default
    init_checkpoint: str = ""  # start from these weights (e.g. the previous stage's last.pt)
    # also start the loss's learnt task weights (uncertainty sigmas) from init_checkpoint, a training checkpoint;
    # off: they start afresh at 1, as in the paper's stages
    init_loss_weights: bool = False
    tensorboard: bool = True
    keep_epoch_checkpoints: bool = False
    log_every: int = field(default=50, metadata={"min": 1})
    data: DataConfig = field(default_factory=DataConfig)
    model: ModelConfig = field(default_factory=ModelConfig)
    augment: AugmentSettings = field(default_factory=AugmentSettings)
    optim: OptimConfig = field(default_factory=OptimConfig)
    stage_defaults: dict[str, Any] = field(default_factory=dict)  # merged into every stage by load_train_config
    stages: list[StageConfig] = field(default_factory=lambda: [StageConfig()])
    lr_find: LrFindConfig = field(default_factory=LrFindConfig)

    def validate(self) -> None:
        if not self.stages:
            raise ValueError("stages: at least one stage is needed")
        names = [d.label for d in self.data.train]
        for i, st in enumerate(self.stages):
            for n in st.datasets:
                if n not in names:
                    raise ValueError(f"stages[{i}].datasets: no data.train source named {n!r} (have {names})")
        if self.init_loss_weights and not self.init_checkpoint:
            raise ValueError("init_loss_weights: needs init_checkpoint (the training checkpoint to take them from)")
        if self.device not in ("auto", "cpu", "cuda") and not self.device.startswith("cuda:"):
            raise ValueError(f"device: expected auto, cpu, cuda or cuda:N, got {self.device!r}")

    @property
    def total_epochs(self) -> int:
        return sum(s.cycles * (s.frozen_epochs + s.unfrozen_epochs) for s in self.stages)


def _resolve(path: str, base: Path) -> str:
    if not path or os.path.isabs(path):
        return path
    candidate = base / path
    if candidate.exists() or not Path(path).exists():
        return str(candidate)
    return str(Path(path).resolve())


def resolve_paths(cfg: TrainConfig, base: Path) -> TrainConfig:
    """Make dataset and checkpoint paths absolute (relative to `base`, else the working directory)."""
    for d in [*cfg.data.train, *cfg.data.val]:
        for key in ("path", "images", "cameras", "mebow", "coco"):
            setattr(d, key, _resolve(getattr(d, key), base))
    if cfg.init_checkpoint:
        cfg.init_checkpoint = _resolve(cfg.init_checkpoint, base)
    if cfg.model.pretrained and cfg.model.pretrained not in prior_names():  # a prior name is no path
        cfg.model.pretrained = _resolve(cfg.model.pretrained, base)
    return cfg


def load_train_config(path: str | os.PathLike, overrides: Sequence[str] = ()) -> TrainConfig:
    """Load a training config with `inherit:` and `--set` overrides; paths resolved (see module doc).

    Overrides may index lists: ``data.train.0.path=DIR`` (an index one past the end appends an item).
    """
    data = expand_stage_defaults(apply_overrides(load_yaml_with_inheritance(path), overrides), str(path))
    if "orientation_frame" in data:
        raise ConfigError(str(path), "orientation_frame", "is a model setting now: set model.orientation_frame")
    cfg = from_dict(data, TrainConfig, source=str(path))
    return resolve_paths(cfg, Path(path).resolve().parent)


def expand_stage_defaults(data: dict, source: str = "<config>") -> dict:
    """Merge ``stage_defaults`` into each entry of ``stages`` (a stage's own keys win)."""
    defaults = data.get("stage_defaults") or {}
    if not isinstance(defaults, dict):
        raise ConfigError(source, "stage_defaults", "must be a mapping")
    stages = data.get("stages")
    if defaults and isinstance(stages, list):
        data = dict(data)
        data["stages"] = [deep_merge(defaults, st) if isinstance(st, dict) else st for st in stages]
    return data


__all__ = [
    "AugmentSettings",
    "apply_overrides",
    "expand_stage_defaults",
    "ConfigError",
    "DATASET_KINDS",
    "DataConfig",
    "DatasetConfig",
    "LrFindConfig",
    "OptimConfig",
    "StageConfig",
    "TASK_NAMES",
    "TrainConfig",
    "load_train_config",
    "resolve_paths",
]
