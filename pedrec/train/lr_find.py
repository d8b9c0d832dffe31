"""Learning-rate range test: exponentially growing lr, smoothed loss, a PNG of loss vs lr and a JSON record.

The test trains the first phase of the first stage (backbone frozen if that phase is frozen) with one lr for
all trainable groups, from ``lr_find.min_lr`` to ``lr_find.max_lr`` over ``lr_find.steps`` steps, and stops
early when the smoothed loss exceeds ``diverge_factor`` x its best. The suggestion is the lr of the steepest
descent of the smoothed loss (per log-lr), the usual reading of such a plot.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_path, atomic_write
from pedrec.nn.losses import BATCH_SHAPES
from pedrec.train.config import TrainConfig
from pedrec.train.data import mask_tasks
from pedrec.train.optim import set_backbone_frozen, set_train_mode
from pedrec.train.trainer import Trainer, to_device


@dataclass
class LrFindResult:
    lrs: list[float]
    losses: list[float]  # raw per-step losses
    smoothed: list[float]
    suggestion: float | None
    png: Path
    json: Path


def lr_schedule(min_lr: float, max_lr: float, steps: int) -> np.ndarray:
    """Geometric lrs from min_lr to max_lr (inclusive)."""
    if not 0 < min_lr < max_lr:
        raise ValueError(f"lr_find: need 0 < min_lr < max_lr, got {min_lr} and {max_lr}")
    return min_lr * (max_lr / min_lr) ** (np.arange(steps) / (steps - 1))


def suggest_lr(lrs: list[float], smoothed: list[float]) -> float | None:
    """The lr where the smoothed loss falls fastest per unit of log lr (None with fewer than 3 points)."""
    if len(smoothed) < 3:
        return None
    grad = np.gradient(np.asarray(smoothed), np.log(np.asarray(lrs)))
    return float(lrs[int(np.argmin(grad))])


def plot_lr_find(path: Path, lrs: list[float], losses: list[float], smoothed: list[float],
                 suggestion: float | None) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(lrs, losses, color="0.75", lw=1, label="loss")
    ax.plot(lrs, smoothed, color="C0", lw=2, label="smoothed loss")
    if suggestion is not None:
        ax.axvline(suggestion, color="C3", ls="--", label=f"steepest descent {suggestion:.2e}")
    ax.set_xscale("log")
    ax.set_xlabel("learning rate")
    ax.set_ylabel("training loss")
    ax.set_title("lr range test")
    ax.legend()
    fig.tight_layout()
    try:
        with atomic_path(path, suffix=".tmp.png") as tmp:
            fig.savefig(tmp, dpi=100)
    finally:
        plt.close(fig)
    return path


def lr_find(cfg: TrainConfig, out_dir: str | Path | None = None, log: Callable[[str], None] = print) -> LrFindResult:
    """Run the range test on `cfg` and write lr_find.png and lr_find.json into the output folder."""
    lf = cfg.lr_find
    lrs = lr_schedule(lf.min_lr, lf.max_lr, lf.steps)
    cfg.tensorboard = False
    trainer = Trainer(cfg, out_dir, log=log)
    try:
        plan = trainer.plans[0]
        set_backbone_frozen(trainer.model, plan.frozen)
        set_train_mode(trainer.model, plan.frozen, cfg.optim.freeze_bn)
        module, opt = trainer.module, trainer.optimizer
        out_lrs, losses, smoothed = [], [], []
        avg, best, epoch, step = 0.0, math.inf, 0, 0
        while step < lf.steps:
            trainer.train_data.sampler.set_epoch(epoch, trainer.train_data.stage_weights(plan.datasets))
            for batch in trainer.train_data.loader:
                if step >= lf.steps:
                    break
                lr = float(lrs[step])
                for g in opt.param_groups:
                    g["lr"] = 0.0 if plan.frozen and g["name"].startswith("backbone") else lr
                batch = mask_tasks(to_device(batch, trainer.device, trainer.channels_last), plan.tasks)
                total, _ = module(batch["image"], {k: batch[k] for k in BATCH_SHAPES}, trainer.autocast)
                opt.zero_grad(set_to_none=True)
                total.backward()
                opt.step()
                loss = float(total.detach())
                beta = 1.0 - lf.smoothing  # bias-corrected exponential moving average
                avg = beta * avg + (1.0 - beta) * loss
                s = avg / (1.0 - beta ** (step + 1)) if beta < 1.0 else loss
                out_lrs.append(lr)
                losses.append(loss)
                smoothed.append(s)
                step += 1
                if not math.isfinite(loss) or s > lf.diverge_factor * best:
                    log(f"lr_find: loss diverged at lr {lr:.3g}, stopping")
                    step = lf.steps
                    break
                best = min(best, s)
            epoch += 1
        suggestion = suggest_lr(out_lrs, smoothed)
        png = plot_lr_find(trainer.out / "lr_find.png", out_lrs, losses, smoothed, suggestion)
        record = {"lrs": out_lrs, "losses": losses, "smoothed": smoothed, "suggestion": suggestion}
        js = atomic_write(trainer.out / "lr_find.json", json.dumps(record, indent=1) + "\n")
        log(f"lr_find: {len(out_lrs)} steps, suggested lr {suggestion}; wrote {png}")
        return LrFindResult(out_lrs, losses, smoothed, suggestion, png, js)
    except BaseException:
        trainer.discard_unfinished()  # a failed range test leaves no folder behind
        raise
    finally:
        trainer.close()
