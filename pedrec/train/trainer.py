"""The staged trainer: mixing loader, AdamW + per-group 1cycle, freeze/unfreeze, validation, checkpoints, resume.

A run folder holds config.yaml (the resolved config), last.pt (resumable), optionally epoch_NNN.pt, best.pt
(lowest validation loss proxy: body phi MAE when there is one, else MPJPE, else train loss), metrics.jsonl,
protocol.md and tensorboard/ (event files).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from pedrec.atomic import atomic_write, check_output_dir
from pedrec.codecs import decode_joints_2d, decode_joints_3d, decode_orientation
from pedrec.config import dump_yaml, to_dict
from pedrec.errors import InputError, one_line
from pedrec.eval.decode import Predictions
from pedrec.eval.labels import GroundTruth
from pedrec.eval.summary import metrics_dict
from pedrec.nn import PedRecLoss, build_model
from pedrec.nn import checkpoint as model_checkpoint
from pedrec.nn.losses import BATCH_SHAPES
from pedrec.train import distributed as dist_utils
from pedrec.train.checkpoint import read_train_state, save_train_state, set_rng_state
from pedrec.train.config import TrainConfig
from pedrec.train.data import TrainData, build_train_data, build_val_loader, mask_tasks
from pedrec.train.eta import RunClock, format_duration
from pedrec.train.optim import OneCycle, build_optimizer, set_backbone_frozen, set_train_mode
from pedrec.train.precision import PrecisionChoice, choose_precision
from pedrec.train.protocol import render_protocol
from pedrec.train.schedule import EpochPlan, epoch_plans


class TrainModule(nn.Module):
    """Model and loss in one module, so DDP also all-reduces the loss's learnable sigmas."""

    def __init__(self, model: nn.Module, loss: PedRecLoss) -> None:
        super().__init__()
        self.model, self.loss = model, loss

    def forward(self, images: torch.Tensor, targets: dict[str, torch.Tensor], autocast: Callable):
        with autocast():
            outputs = self.model(images)
        return self.loss(outputs, targets)


def resolve_device(name: str, local_rank: int = 0) -> torch.device:
    if name == "auto":
        return torch.device(f"cuda:{local_rank}") if torch.cuda.is_available() else torch.device("cpu")
    if name.startswith("cuda") and not torch.cuda.is_available():
        raise ValueError(f"device: {name!r} requested but CUDA is not available")
    return torch.device(f"cuda:{local_rank}" if name == "cuda" else name)


def autocast_factory(precision: str, device: torch.device) -> Callable[[], contextlib.AbstractContextManager]:
    """fp32: no autocast; bf16: bf16 autocast (CPU and GPU); amp: fp16 autocast on CUDA (bf16 on CPU)."""
    if precision == "fp32":
        return contextlib.nullcontext
    dtype = torch.float16 if precision == "amp" and device.type == "cuda" else torch.bfloat16
    return lambda: torch.autocast(device.type, dtype=dtype)


def to_device(batch: dict[str, torch.Tensor], device: torch.device, channels_last: bool) -> dict[str, torch.Tensor]:
    out = {k: v.to(device, non_blocking=True) for k, v in batch.items()}
    if channels_last:
        out["image"] = out["image"].contiguous(memory_format=torch.channels_last)
    return out


class Trainer:
    """Builds everything from a :class:`TrainConfig`; :meth:`fit` trains the remaining epochs."""

    def __init__(self, cfg: TrainConfig, out_dir: str | Path | None = None, resume: bool = False,
                 stop_after: int | None = None, log: Callable[[str], None] = print) -> None:
        self.cfg = cfg
        self.out = Path(out_dir or cfg.out)
        self.resume = resume
        self._created: Path | None = None  # the topmost folder this call created for the run
        self._before: set[str] = set()  # what the run folder held before this call
        self._saved = False  # a checkpoint was written by this call
        check_output_dir(self.out, "run folder")  # before any work
        self.stop_after = stop_after  # stop after this many epochs in this call (tests, time-boxing)
        self.log = log
        if cfg.threads:
            torch.set_num_threads(cfg.threads)
        probe = resolve_device(cfg.device)
        self.dist = dist_utils.init_distributed(probe.type)
        self.device = resolve_device(cfg.device, self.dist.local_rank)
        if self.device.type == "cuda":
            torch.cuda.set_device(self.device)
        # The data opens first: a bad dataset fails before the precision probe and the model are built. Its
        # samplers have their own seeded generators, so the order leaves the initial weights as they were.
        pin = self.device.type == "cuda"
        size = cfg.model.input_size
        frame = cfg.model.orientation_frame  # the targets are in the model's orientation frame
        self.train_data: TrainData = build_train_data(cfg.data, size, cfg.augment, cfg.seed, frame,
                                                      self.dist.rank, self.dist.world, pin)
        self.val = build_val_loader(cfg.data, size, frame, pin) if self.dist.is_main else None
        self.precision = self._choose_precision()
        self.channels_last = self.precision.channels_last
        self.autocast = autocast_factory(self.precision.precision, self.device)
        torch.manual_seed(cfg.seed)  # identical initial weights on every rank
        self.model_config = cfg.model
        self.model = build_model(self.model_config)
        self.loss = PedRecLoss.from_config(self.model_config, uncertainty=cfg.optim.uncertainty_weighting)
        if cfg.init_checkpoint:
            data = model_checkpoint.read(cfg.init_checkpoint)
            model_checkpoint.load_weights(self.model, data["model_state"], cfg.init_checkpoint, data["model_config"])
            if cfg.init_loss_weights:
                self._init_loss_weights(cfg.init_checkpoint, data["extra"])
        mf = torch.channels_last if self.channels_last else torch.contiguous_format
        self.model.to(self.device, memory_format=mf)
        self.loss.to(self.device)
        self.module = TrainModule(self.model, self.loss)
        o = cfg.optim
        self.optimizer = build_optimizer(self.model, self.loss.parameters(), o.weight_decay, o.betas, o.eps)
        amp = self.precision.precision == "amp" and self.device.type == "cuda"
        self.scaler = torch.amp.GradScaler("cuda") if amp else None
        self.plans: list[EpochPlan] = epoch_plans(cfg.stages)
        bs = cfg.data.batch_size
        n = len(self.train_data.sampler)
        self.steps_per_epoch = n // bs if cfg.data.drop_last else math.ceil(n / bs)
        self.history: list[dict[str, Any]] = []
        self.start_epoch = 0
        self.scheduler: OneCycle | None = None
        self._phase_key: tuple | None = None
        self._ddp: nn.Module | None = None
        self._tb = None
        self._clock: RunClock | None = None
        self.global_step = 0
        if resume:
            self._resume()
        elif self.dist.is_main:
            self._start_run_folder()

    # --- the run folder ---------------------------------------------------------------------------
    def _start_run_folder(self) -> None:
        """Create the run folder and write config.yaml, once the inputs have opened; remember what existed, so
        that a run failing before its first checkpoint can be taken back (:meth:`discard_unfinished`)."""
        top = None
        for p in (self.out, *self.out.parents):
            if p.exists():
                break
            top = p
        self._created = top
        self._before = set(os.listdir(self.out)) if self.out.is_dir() else set()
        self.out.mkdir(parents=True, exist_ok=True)
        atomic_write(self.out / "config.yaml", dump_yaml(self.cfg))

    def discard_unfinished(self) -> None:
        """Remove what this call wrote when it fails before its first checkpoint: nothing is resumable then, and
        a folder with config.yaml alone would look like a run. A run with a checkpoint stays (resumable)."""
        if self.resume or self._saved or not self.dist.is_main:
            return
        if self._tb is not None:
            self._tb.close()
            self._tb = None
        if self._created is not None:
            shutil.rmtree(self._created, ignore_errors=True)
        elif self.out.is_dir():
            for name in set(os.listdir(self.out)) - self._before:
                p = self.out / name
                if p.is_dir() and not p.is_symlink():
                    shutil.rmtree(p, ignore_errors=True)
                else:
                    p.unlink(missing_ok=True)

    def _choose_precision(self) -> PrecisionChoice:
        """Resolve precision/channels_last (pedrec.train.precision); under DDP rank 0 decides for all ranks."""
        cfg, choice = self.cfg, None
        if self.dist.is_main:
            size = (cfg.model.input_height, cfg.model.input_width)
            choice = choose_precision(cfg.precision, cfg.channels_last, self.device, cfg.model.backbone, size)
            self.log(f"{choice.summary()}; probe: {choice.figures()}")
        if self.dist.enabled:
            import torch.distributed as dist

            box = [choice.as_dict() if choice is not None else None]
            dist.broadcast_object_list(box, src=0)
            choice = PrecisionChoice(**box[0])
        assert choice is not None
        return choice

    # --- state ------------------------------------------------------------------------------------
    def _init_loss_weights(self, path: str, extra: dict) -> None:
        """Load the loss's learnt sigmas from a training checkpoint's ``extra`` (``init_loss_weights``)."""
        state = extra.get("loss")
        if not state:
            raise InputError(f"{path}: init_loss_weights needs a training checkpoint (last.pt) holding the loss's "
                             "learnt weights; this file has none (a weights-only model file?)")
        try:
            self.loss.load_state_dict(state)
        except RuntimeError as e:
            raise InputError(f"{path}: the loss weights do not fit this loss: {e}") from None
        self.log(f"loss task weights from {path}: " + ", ".join(f"{t} {s:.3g}" for t, s in self.loss.sigmas.items()))

    def _resume(self) -> None:
        path = self.out / "last.pt"
        data = read_train_state(path)
        try:
            self._restore(path, data)
        except InputError:
            raise
        except (KeyError, TypeError, ValueError, RuntimeError, IndexError, AttributeError) as exc:
            what = f"missing {exc.args[0]!r}" if isinstance(exc, KeyError) and exc.args else one_line(exc)[:120]
            raise InputError(f"{path}: not a usable training state ({what})", detail=str(exc), path=path) from None
        self.log(f"resumed from {path} at epoch {self.start_epoch}")

    def _restore(self, path: Path, data: dict[str, Any]) -> None:
        extra = data["extra"]
        if not isinstance(extra.get("config"), dict):
            raise InputError(f"{path}: the training state holds no config", path=path)
        saved_model = extra["config"].get("model")
        if saved_model != to_dict(self.cfg.model):
            diffs = model_checkpoint.config_differences(saved_model if isinstance(saved_model, dict) else {},
                                                        to_dict(self.cfg.model))
            first = f" ({diffs[0].replace(' vs ', ' there, ')} here)" if diffs else ""
            raise InputError(f"{path}: the checkpoint's model config differs from the config given for --resume"
                             f"{first}", path=path)
        model_checkpoint.load_weights(self.model, data["model_state"], path, data["model_config"])
        self.loss.load_state_dict(extra["loss"])
        self.optimizer.load_state_dict(extra["optimizer"])
        if self.scaler is not None and extra.get("scaler"):
            self.scaler.load_state_dict(extra["scaler"])
        self.start_epoch = int(extra["epoch"])
        self.history = list(extra["history"])
        self.global_step = self.start_epoch * self.steps_per_epoch
        if self.start_epoch < len(self.plans) and extra.get("scheduler"):
            plan = self.plans[self.start_epoch]
            if plan.phase_epoch > 0:  # mid-phase: continue the saved 1cycle
                self._enter_phase(plan)
                self.scheduler.load_state_dict(extra["scheduler"])
        set_rng_state(extra["rng"])

    def _save(self, next_epoch: int, best: bool) -> None:
        if not self.dist.is_main:
            return
        kw = dict(epoch=next_epoch, optimizer=self.optimizer, scheduler=self.scheduler, loss=self.loss,
                  config=to_dict(self.cfg), history=self.history, scaler=self.scaler,
                  precision=self.precision.as_dict())
        save_train_state(self.out / "last.pt", self.model, self.model_config, **kw)
        self._saved = True
        if self.cfg.keep_epoch_checkpoints:
            save_train_state(self.out / f"epoch_{next_epoch - 1:03d}.pt", self.model, self.model_config, **kw)
        if best:
            save_train_state(self.out / "best.pt", self.model, self.model_config, **kw)

    # --- phases -----------------------------------------------------------------------------------
    def _enter_phase(self, plan: EpochPlan) -> None:
        """Freeze/unfreeze, (re)wrap DDP and start the phase's 1cycle."""
        set_backbone_frozen(self.model, plan.frozen)
        if self.dist.enabled:
            from torch.nn.parallel import DistributedDataParallel as DDP

            ids = [self.device.index] if self.device.type == "cuda" else None
            self._ddp = DDP(self.module, device_ids=ids, find_unused_parameters=True)
        else:
            self._ddp = self.module
        o = self.cfg.optim
        total = plan.phase_epochs * self.steps_per_epoch
        self.scheduler = OneCycle(self.optimizer, dict(plan.max_lrs), total, o.pct_start, o.div_factor,
                                  o.final_div_factor, step_count=plan.phase_epoch * self.steps_per_epoch)
        self._phase_key = plan.phase_key

    # --- loops ------------------------------------------------------------------------------------
    def train_epoch(self, plan: EpochPlan) -> dict[str, float]:
        if self._phase_key != plan.phase_key:
            self._enter_phase(plan)
        assert self.scheduler is not None and self._ddp is not None
        set_train_mode(self.model, plan.frozen, self.cfg.optim.freeze_bn)
        self.train_data.sampler.set_epoch(plan.epoch, self.train_data.stage_weights(plan.datasets))
        sums: dict[str, float] = {}
        counts: dict[str, int] = {}
        params = [p for g in self.optimizer.param_groups for p in g["params"]]
        for i, batch in enumerate(self.train_data.loader):
            if i >= self.steps_per_epoch:
                break
            batch = mask_tasks(to_device(batch, self.device, self.channels_last), plan.tasks)
            targets = {k: batch[k] for k in BATCH_SHAPES}
            total, logs = self._ddp(batch["image"], targets, self.autocast)
            self.optimizer.zero_grad(set_to_none=True)
            if self.scaler is not None:
                self.scaler.scale(total).backward()
                self.scaler.unscale_(self.optimizer)
            else:
                total.backward()
            if self.cfg.optim.grad_clip:
                torch.nn.utils.clip_grad_norm_([p for p in params if p.grad is not None], self.cfg.optim.grad_clip)
            if self.scaler is not None:
                self.scaler.step(self.optimizer)
                self.scaler.update()
            else:
                self.optimizer.step()
            self.scheduler.step()
            self.global_step += 1
            if self._clock is not None and (line := self._clock.step()):
                self.log(line)
            for k, v in logs.items():
                sums[k] = sums.get(k, 0.0) + v
                counts[k] = counts.get(k, 0) + 1
            if self._tb is not None and self.global_step % self.cfg.log_every == 0:
                for k, v in logs.items():
                    self._tb.add_scalar(f"train/{k}", v, self.global_step)
                for g in self.optimizer.param_groups:
                    self._tb.add_scalar(f"lr/{g['name']}", g["lr"], self.global_step)
        if self._clock is not None and (line := self._clock.pending()):
            self.log(line)
        keys = dist_utils_keys(sums, self.dist)
        flat = {f"s/{k}": sums.get(k, 0.0) for k in keys} | {f"n/{k}": float(counts.get(k, 0)) for k in keys}
        flat = dist_utils.all_reduce_mean(flat, self.dist)  # mean of sums / mean of counts = pooled mean
        return {k: flat[f"s/{k}"] / flat[f"n/{k}"] for k in keys if flat[f"n/{k}"] > 0}

    @torch.no_grad()
    def predict_val(self) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Run the model over the validation loader -> (predictions, labels) as numpy arrays."""
        assert self.val is not None
        self.model.eval()
        preds: dict[str, list] = {k: [] for k in ("joints_2d", "joints_3d", "visibility", "orientation")}
        labels: dict[str, list] = {}
        for batch in self.val[2]:
            images = to_device({"image": batch["image"]}, self.device, self.channels_last)["image"]
            with self.autocast():
                out = self.model(images)
            for k in preds:
                preds[k].append(getattr(out, k).float().cpu().numpy())
            for k, v in batch.items():
                if k != "image":
                    labels.setdefault(k, []).append(v.numpy())
        return ({k: np.concatenate(v) for k, v in preds.items()}, {k: np.concatenate(v) for k, v in labels.items()})

    def validate(self) -> dict[str, float | None]:
        if self.val is None:
            return {}
        pred, lab = self.predict_val()
        h, w = self.model_config.input_size
        return validation_metrics(pred, lab, self.val[0], (w, h))

    def fit(self) -> list[dict[str, Any]]:
        """Train from the start (or resume) epoch to the end of the schedule; returns the history."""
        if self.dist.is_main and self.cfg.tensorboard:
            from torch.utils.tensorboard import SummaryWriter

            self._tb = SummaryWriter(str(self.out / "tensorboard"))
            self._tb.add_text("run/precision", f"{self.precision.summary()}  \nprobe: {self.precision.figures()}")
            for k, v in self.precision.measured.items():
                self._tb.add_scalar(f"precision_probe/{k}_samples_per_s", v, 0)
        if self.dist.is_main:
            self._clock = RunClock((len(self.plans) - self.start_epoch) * self.steps_per_epoch,
                                   self.cfg.data.batch_size * self.dist.world)
        done = 0
        try:
            for plan in self.plans[self.start_epoch:]:
                if self.stop_after is not None and done >= self.stop_after:
                    break
                t0 = time.perf_counter()
                train = self.train_epoch(plan)
                val = self.validate() if self.dist.is_main else {}
                in_sync = dist_utils.ranks_in_sync(self.module, self.dist)
                seconds = time.perf_counter() - t0
                record = {
                    "epoch": plan.epoch, "stage": plan.stage, "cycle": plan.cycle, "phase": plan.phase,
                    "frozen": plan.frozen, "peak_lrs": dict(plan.max_lrs), "steps": self.steps_per_epoch,
                    "samples": self.steps_per_epoch * self.cfg.data.batch_size * self.dist.world,
                    "seconds": round(seconds, 3), "ranks_in_sync": in_sync, "train": train, "val": val,
                }
                self.history.append(record)
                self._after_epoch(plan, record)
                done += 1
        finally:
            if self._tb is not None:
                self._tb.close()
        return self.history

    def _after_epoch(self, plan: EpochPlan, record: dict[str, Any]) -> None:
        if self.dist.is_main:
            score = _score(record)
            best = all(_score(h) >= score for h in self.history[:-1])
            self._save(plan.epoch + 1, best)
            atomic_write(self.out / "metrics.jsonl",
                         "".join(json.dumps(r, sort_keys=True) + "\n" for r in self.history))
            self.write_protocol()
            if self._tb is not None:
                for k, v in record["val"].items():
                    if isinstance(v, (int, float)) and not isinstance(v, bool):
                        self._tb.add_scalar(f"val/{k}", v, plan.epoch)
                for k, v in record["train"].items():
                    self._tb.add_scalar(f"epoch/{k}", v, plan.epoch)
                self._tb.flush()
            brief = {k: v for k, v in record["val"].items() if k.endswith(("body_phi_mae", "mpjpe", "pck0_2"))}
            self.log(f"epoch {plan.epoch} {plan.stage}/{plan.phase}: loss {record['train'].get('total', 0):.4f} "
                     f"{json.dumps(brief)} ({record['seconds']:.1f}s{self._eta_text(plan)})")
        dist_utils.barrier(self.dist)

    def _eta_text(self, plan: EpochPlan) -> str:
        """`, ETA h:mm:ss` from the mean epoch time of this call (validation included)."""
        done = self.history[self.start_epoch:]
        left = len(self.plans) - plan.epoch - 1
        if not done or not left:
            return ""
        return f", ETA {format_duration(left * sum(h['seconds'] for h in done) / len(done))}"

    def write_protocol(self) -> Path:
        cfg = self.cfg
        td = self.train_data
        train_sets = [{"name": n, "kind": d.kind, "path": d.path, "samples": s, "weight": d.weight,
                       "subsample": d.subsample} for n, s, d in zip(td.names, td.sizes, cfg.data.train, strict=True)]
        val_sets = []
        if self.val is not None:
            val_sets = [{"name": n, "kind": d.kind, "path": d.path, "samples": s}
                        for n, s, d in zip(self.val[0], self.val[1], cfg.data.val, strict=True)]
        info = {
            "model": f"{cfg.model.backbone}, {cfg.model.input_height}x{cfg.model.input_width}, "
                     f"orientation loss {cfg.model.orientation_loss}",
            "orientation frame": cfg.model.orientation_frame, "precision": self.precision.precision,
            "channels_last": self.channels_last, "precision choice": self.precision.reason,
            "precision probe": self.precision.figures(), "device": str(self.device), "processes": self.dist.world,
            "batch size (per process)": cfg.data.batch_size, "samples per epoch": len(td.sampler) * self.dist.world,
            "steps per epoch": self.steps_per_epoch, "seed": cfg.seed, "weight decay": cfg.optim.weight_decay,
            "backbone BN frozen while frozen": cfg.optim.freeze_bn, "init checkpoint": cfg.init_checkpoint or "-",
            "init loss weights": "yes" if cfg.init_loss_weights else "no",
        }
        text = render_protocol(name=cfg.name, run_info=info, train_sets=train_sets, val_sets=val_sets,
                               plans=self.plans, history=self.history)
        return atomic_write(self.out / "protocol.md", text)

    def close(self) -> None:
        dist_utils.cleanup(self.dist)


def dist_utils_keys(means: dict[str, float], info: dist_utils.DistInfo) -> list[str]:
    """The union of the loss keys over all ranks (a task may be absent from one rank's batches)."""
    keys = set(means)
    if info.enabled:
        import torch.distributed as dist

        gathered: list[Any] = [None] * info.world
        dist.all_gather_object(gathered, sorted(keys))
        keys = set().union(*map(set, gathered))
    return sorted(keys)


def _score(record: dict[str, Any]) -> float:
    val = record.get("val", {})
    for suffix in ("body_phi_mae", "mpjpe"):
        vals = [v for k, v in val.items() if k.endswith(suffix) and v is not None]
        if vals:
            return float(np.mean(vals))
    return float(record["train"].get("total", math.inf))


def validation_metrics(
    pred: dict[str, np.ndarray], lab: dict[str, np.ndarray], names: list[str], crop_wh: tuple[int, int],
) -> dict[str, float | None]:
    """pedrec.eval's scores (:func:`pedrec.eval.summary.metrics_dict`) per validation source, in crop pixels.

    Keys ``<source>/``: {body,head}_theta_mae, {body,head}_phi_{acc22_5,acc45,mae,n}, mpjpe (all joints),
    pck0_2, visibility_acc. Orientation is scored in the model's frame, which gives the camera-frame error:
    prediction and label of a sample differ from their camera-frame angles by the same ray angle.
    """
    out: dict[str, float | None] = {}
    for s, name in enumerate(names):
        m = lab["source"] == s
        orient = decode_orientation(pred["orientation"][m])
        p = Predictions(joints_2d=decode_joints_2d(pred["joints_2d"][m], crop_wh),
                        joints_3d=decode_joints_3d(pred["joints_3d"][m]), visibility=pred["visibility"][m],
                        body=orient[:, 0], head=orient[:, 1])
        g = GroundTruth(
            joints_2d=decode_joints_2d(lab["joints_2d"][m], crop_wh), joints_2d_valid=lab["joints_2d_valid"][m],
            joints_3d=decode_joints_3d(lab["joints_3d"][m]), joints_3d_valid=lab["joints_3d_valid"][m],
            visibility=lab["visibility"][m] > 0.5, visibility_supported=lab["visibility_supported"][m],
            body=decode_orientation(lab["body_orientation"][m]), head=decode_orientation(lab["head_orientation"][m]),
            **{k: lab[k][m].astype(bool) for k in ("has_body_theta", "has_body_phi", "has_head_theta",
                                                   "has_head_phi")},
        )
        met = metrics_dict(p, g, joint_set="all")
        for part in ("body", "head"):
            out[f"{name}/{part}_theta_mae"] = met[f"{part}_theta_mae"]
            for k in ("acc22_5", "acc45", "mae", "n"):
                out[f"{name}/{part}_phi_{k}"] = met[f"{part}_phi_{k}"]
        out[f"{name}/mpjpe"] = met["mpjpe_mm"]
        out[f"{name}/pck0_2"] = met["pck_0_2"]
        out[f"{name}/visibility_acc"] = met["visibility_acc"]
    return out


def train(cfg: TrainConfig, out_dir: str | Path | None = None, resume: bool = False,
          stop_after: int | None = None, log: Callable[[str], None] = print) -> list[dict[str, Any]]:
    """Build a :class:`Trainer`, fit, clean up; -> history."""
    trainer = Trainer(cfg, out_dir, resume, stop_after, log)
    try:
        return trainer.fit()
    except BaseException:
        trainer.discard_unfinished()
        raise
    finally:
        trainer.close()
