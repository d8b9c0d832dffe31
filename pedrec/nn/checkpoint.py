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
from pedrec.errors import InputError
from pedrec.nn.config import ModelConfig
from pedrec.nn.model import PedRecNet
from pedrec.nn.torchfile import torch_load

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
    """Read and check a checkpoint file (weights only); raises InputError naming the file."""
    path = Path(path)
    data = torch_load(path, map_location)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        plain = isinstance(data, dict) and bool(data) and all(isinstance(v, torch.Tensor) for v in data.values())
        hint = " (a plain state dict: give such weights as model.pretrained)" if plain else ""
        raise InputError(f"{path}: not a {FORMAT} file{hint}", path=path)
    if data.get("version") != VERSION:
        raise InputError(f"{path}: unsupported checkpoint version {data.get('version')!r} (expected {VERSION})",
                         path=path)
    for key in ("model_config", "model_state", "extra"):
        if not isinstance(data.get(key), dict):
            raise InputError(f"{path}: checkpoint key {key!r} is missing or not a dict", path=path)
    return upgrade_legacy(data)


def config_differences(a: dict[str, Any], b: dict[str, Any]) -> list[str]:
    """``"key a vs b"`` for each model-config key whose values differ (a: the checkpoint's, b: this one)."""
    keys = [k for k in dict.fromkeys([*a, *b]) if a.get(k) != b.get(k)]
    return [f"{k} {a.get(k)!r} vs {b.get(k)!r}" for k in keys]


def load_weights(model: nn.Module, state: Any, path: str | Path, saved_config: dict[str, Any] | None = None) -> None:
    """``model.load_state_dict(state)`` (strict), or an InputError in one line: how many keys are missing,
    unexpected or of another shape, the first of them and, when `saved_config` (the file's model config)
    differs from the model's, how. The full key lists go in the error's detail."""
    path = Path(path)
    if not isinstance(state, dict):
        raise InputError(f"{path}: weights must be a mapping of names to tensors (got {type(state).__name__})",
                         path=path)
    own = model.state_dict()
    not_tensors = [k for k, v in state.items() if not isinstance(v, torch.Tensor)]
    if not_tensors:
        raise InputError(f"{path}: {len(not_tensors)} weights are not tensors (first: {not_tensors[0]!r})",
                         path=path)
    missing = [k for k in own if k not in state]
    unexpected = [k for k in state if k not in own]
    reshaped = [k for k in own if k in state and tuple(state[k].shape) != tuple(own[k].shape)]
    if missing or unexpected or reshaped:
        counts = f"{len(missing)} missing, {len(unexpected)} unexpected keys"
        if reshaped:
            counts += f", {len(reshaped)} of another shape"
        if missing:
            first = f"first missing: {missing[0]}"
        elif reshaped:
            k = reshaped[0]
            first = f"first of another shape: {k} {tuple(state[k].shape)} vs {tuple(own[k].shape)}"
        else:
            first = f"first unexpected: {unexpected[0]}"
        msg = f"{path}: weights do not fit the config: {counts} ({first})"
        mine = getattr(getattr(model, "config", None), "to_dict", dict)()
        diffs = config_differences(saved_config, mine) if saved_config is not None and mine else []
        if diffs:
            msg += f"; the checkpoint's config says {diffs[0].replace(' vs ', ', this one ')}"
            if len(diffs) > 1:
                msg += f" (+{len(diffs) - 1} more differences)"
        detail = "\n".join([f"missing ({len(missing)}): {', '.join(missing)}",
                             f"unexpected ({len(unexpected)}): {', '.join(unexpected)}",
                             f"other shape ({len(reshaped)}): {', '.join(reshaped)}",
                             *(f"config differs: {d}" for d in diffs)])
        raise InputError(msg, detail=detail, path=path)
    try:
        model.load_state_dict(state)
    except RuntimeError as exc:
        raise InputError(f"{path}: weights do not fit the config ({str(exc).strip().splitlines()[-1][:120]})",
                         detail=str(exc), path=path) from None


def load(path: str | Path, map_location: str | torch.device = "cpu") -> tuple[nn.Module, dict[str, Any]]:
    """-> (PedRecNet with the saved weights, in eval mode, extra). Pretrained files are not re-read."""
    data = read(path, map_location)
    try:
        config = ModelConfig.from_dict(data["model_config"])
    except (TypeError, ValueError) as exc:
        raise InputError(f"{path}: bad model_config: {exc}", path=path) from None
    model = PedRecNet(config)
    load_weights(model, data["model_state"], path)
    model.to(map_location).eval()
    return model, data["extra"]
