"""Model checkpoints: the model config, its weights and a generic ``extra`` dict, saved atomically.

The file is a plain dict readable by ``torch.load(weights_only=True)``: only tensors, state dicts and plain
containers (dict, list, tuple, str, int, float, bool, None) may go into ``extra`` (e.g. optimizer,
scheduler and RNG states). Files written before ``orientation_frame`` was a model setting are read through
:func:`upgrade_legacy`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch
from torch import nn

from pedrec.atomic import atomic_open
from pedrec.nn.config import ModelConfig

FORMAT = "pedrec-checkpoint"
VERSION = 1


_PLAIN = (str, int, float, bool, type(None), torch.Tensor, torch.Size, torch.dtype, torch.device)


def _check_plain(value: Any, where: str) -> None:
    """Raise TypeError naming the key path of anything torch.load(weights_only=True) would refuse."""
    if isinstance(value, dict):
        for k, v in value.items():
            if not isinstance(k, (str, int, float, bool, type(None))):
                raise TypeError(f"checkpoint {where}: key {k!r} of type {type(k).__name__} is not allowed")
            _check_plain(v, f"{where}[{k!r}]")
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_plain(v, f"{where}[{i}]")
    elif not isinstance(value, _PLAIN) or type(value).__module__ == "numpy":  # np.float64 subclasses float
        raise TypeError(
            f"checkpoint {where}: {type(value).__name__} is not allowed (only tensors, state dicts and plain "
            "containers; convert numpy arrays with torch.from_numpy or .tolist())"
        )


def save(path: str | Path, model: nn.Module, model_config: ModelConfig, extra: dict[str, Any] | None = None) -> Path:
    """Write the checkpoint to ``path`` atomically (pedrec.atomic)."""
    path = Path(path)
    extra = dict(extra or {})
    _check_plain(extra, "extra")
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "model_config": model_config.to_dict(),
        "model_state": {k: v.detach().cpu() for k, v in model.state_dict().items()},
        "extra": extra,
    }
    with atomic_open(path, "wb") as f:
        torch.save(payload, f)
    return path


def legacy_orientation_frame(extra: dict[str, Any]) -> str:
    """Where checkpoints written before ``model_config.orientation_frame`` kept the frame: the trainer's config
    (extra["config"]), an older extra["train_config"], or extra itself; "camera" when none says."""
    frame = None
    for key in ("config", "train_config"):
        cfg = extra.get(key)
        if frame is None and isinstance(cfg, dict):
            frame = cfg.get("orientation_frame")
    return str(frame or extra.get("orientation_frame") or "camera")


def upgrade_legacy(data: dict[str, Any]) -> dict[str, Any]:
    """The compatibility read: a checkpoint whose model_config lacks orientation_frame gets the frame its extra
    recorded (:func:`legacy_orientation_frame`), also in the trainer config it holds (for --resume)."""
    if "orientation_frame" in data["model_config"]:
        return data
    frame = legacy_orientation_frame(data["extra"])
    data["model_config"] = {**data["model_config"], "orientation_frame": frame}
    cfg = data["extra"].get("config")
    if isinstance(cfg, dict) and "orientation_frame" in cfg and isinstance(cfg.get("model"), dict):
        model = {**cfg["model"], "orientation_frame": frame}
        data["extra"]["config"] = {k: v for k, v in cfg.items() if k != "orientation_frame"} | {"model": model}
    return data


def read(path: str | Path, map_location: str | torch.device = "cpu") -> dict[str, Any]:
    """Read and check a checkpoint file (weights only); raises ValueError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint not found: {path}")
    try:
        data = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:
        raise ValueError(f"{path}: not a readable weights-only checkpoint ({exc})") from exc
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ValueError(f"{path}: not a {FORMAT} file")
    if data.get("version") != VERSION:
        raise ValueError(f"{path}: unsupported checkpoint version {data.get('version')!r} (expected {VERSION})")
    for key in ("model_config", "model_state", "extra"):
        if not isinstance(data.get(key), dict):
            raise ValueError(f"{path}: checkpoint key {key!r} is missing or not a dict")
    return upgrade_legacy(data)


def load(path: str | Path, map_location: str | torch.device = "cpu") -> tuple[nn.Module, dict[str, Any]]:
    """-> (PedRecNet with the saved weights, in eval mode, extra). Pretrained files are not re-read."""
    from pedrec.nn.model import PedRecNet

    data = read(path, map_location)
    try:
        config = ModelConfig.from_dict(data["model_config"])
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{path}: bad model_config: {exc}") from exc
    model = PedRecNet(config)
    try:
        model.load_state_dict(data["model_state"])
    except RuntimeError as exc:
        raise ValueError(f"{path}: weights do not fit the model config: {exc}") from exc
    model.to(map_location).eval()
    return model, data["extra"]
