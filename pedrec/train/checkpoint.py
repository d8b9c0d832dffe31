"""Training checkpoints: the model file of :mod:`pedrec.nn.checkpoint` plus the full training state.

``extra`` holds the optimizer, the 1cycle scheduler, the loss (its learnable sigmas), the AMP grad scaler,
every RNG state (torch CPU/CUDA, numpy, Python), the resolved config, the next epoch, the metric history and the
precision choice with its measured figures:
all plain containers and tensors, so ``torch.load(weights_only=True)`` reads it back.
"""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import numpy as np
import torch

from pedrec.nn import checkpoint as model_checkpoint

TRAIN_STATE_VERSION = 1


def rng_state() -> dict[str, Any]:
    """Every global RNG state as tensors/ints (weights-only loadable)."""
    kind, keys, pos, has_gauss, cached = np.random.get_state()  # noqa: NPY002 (third-party code may use it)
    version, internal, gauss = random.getstate()
    state: dict[str, Any] = {
        "torch": torch.get_rng_state(),
        "numpy": {"kind": kind, "keys": torch.from_numpy(keys.astype(np.int64)), "pos": int(pos),
                  "has_gauss": int(has_gauss), "cached": float(cached)},
        "python": {"version": version, "internal": list(internal), "gauss": gauss},
    }
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    n = state["numpy"]
    np.random.set_state((n["kind"], n["keys"].numpy().astype(np.uint32), n["pos"], n["has_gauss"], n["cached"]))  # noqa: NPY002
    p = state["python"]
    random.setstate((p["version"], tuple(p["internal"]), p["gauss"]))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


def save_train_state(
    path: str | Path,
    model: torch.nn.Module,
    model_config,
    *,
    epoch: int,
    optimizer: torch.optim.Optimizer,
    scheduler: Any,
    loss: torch.nn.Module,
    config: dict,
    history: list[dict],
    scaler: Any = None,
    precision: dict | None = None,
) -> Path:
    """Write a resumable checkpoint atomically; `epoch` is the next epoch to train."""
    extra = {
        "train_state_version": TRAIN_STATE_VERSION,
        "epoch": int(epoch),
        "optimizer": optimizer.state_dict(),
        "scheduler": scheduler.state_dict() if scheduler is not None else None,
        "loss": loss.state_dict(),
        "sigmas": dict(getattr(loss, "sigmas", {})),
        "scaler": scaler.state_dict() if scaler is not None else None,
        "rng": rng_state(),
        "config": config,
        "history": history,
        "precision": precision,  # pedrec.train.precision.PrecisionChoice.as_dict(): the choice and its figures
    }
    return model_checkpoint.save(path, model, model_config, extra)


def read_train_state(path: str | Path) -> dict[str, Any]:
    """Read a training checkpoint (weights only); raises ValueError naming the file when it has no train state."""
    data = model_checkpoint.read(path)
    extra = data["extra"]
    if extra.get("train_state_version") != TRAIN_STATE_VERSION:
        raise ValueError(f"{path}: not a resumable training checkpoint (no train state version {TRAIN_STATE_VERSION})")
    return data
