"""Reading torch files safely: ``torch.load(weights_only=True)`` with one-line errors naming the file.

Nothing in a file is ever executed: a pickle that names code is refused, and the error says which global it
named (found with pickletools, without unpickling).
"""

from __future__ import annotations

import re
import warnings
import zipfile
from pathlib import Path
from typing import Any

import torch

from pedrec.errors import InputError


def _pickle_globals(data: bytes) -> list[str]:
    """The module.name globals a raw pickle would import, found without unpickling (pickletools only)."""
    import pickletools

    names: list[str] = []
    strings: list[str] = []
    try:
        for op, arg, _ in pickletools.genops(data):
            if op.name == "GLOBAL" and isinstance(arg, str):
                names.append(arg.replace(" ", "."))
            elif op.name == "STACK_GLOBAL" and len(strings) >= 2:
                names.append(f"{strings[-2]}.{strings[-1]}")
            elif isinstance(arg, str):
                strings.append(arg)
    except Exception:  # noqa: BLE001 - garbage after the part that parsed; what was found is enough
        pass
    return names


def _load_problem(path: Path, exc: BaseException) -> str:
    """One short line saying why torch.load(weights_only=True) refused or failed on `path`."""
    text = str(exc)
    found = re.search(r"(?:unsupported GLOBAL|Unsupported global: GLOBAL) ([\w.]+)", text)
    if found:
        return f"refused: the file holds code, not only weights ({found.group(1)})"
    if not zipfile.is_zipfile(path):
        try:
            globals_ = _pickle_globals(path.read_bytes()[: 1 << 20])
        except OSError:
            globals_ = []
        if globals_:
            return f"refused: the file holds code, not only weights ({globals_[0]})"
    operand = re.search(r"Unsupported operand (\d+)", text)
    if operand:
        return f"not a readable checkpoint: corrupt or not a torch file (pickle opcode {operand.group(1)})"
    if isinstance(exc, EOFError) or path.stat().st_size == 0:
        return "not a readable checkpoint: the file is empty or truncated"
    if "PytorchStreamReader" in text or "zip archive" in text:
        reason = re.search(r"zip archive: ([^.]+)", text)
        return f"not a readable checkpoint: truncated or corrupt ({reason.group(1) if reason else 'torch archive'})"
    first = text.strip().splitlines()[0][:100] if text.strip() else ""
    return f"not a readable checkpoint: not a torch file ({type(exc).__name__}{': ' + first if first else ''})"


def torch_load(path: str | Path, map_location: str | torch.device = "cpu", what: str = "checkpoint") -> Any:
    """``torch.load(path, weights_only=True)``, with one-line errors naming the file (the library's own text
    goes in the error's ``detail``, shown under ``--verbose``). Nothing in the file is ever executed."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path}: is a directory, expected a {what} file", path=path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: {what} not found")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # e.g. torch's note on a pickle protocol it does not expect
            return torch.load(path, map_location=map_location, weights_only=True)
    except OSError:
        raise
    except Exception as exc:  # noqa: BLE001 - any failure of the weights-only unpickler is bad input
        raise InputError(f"{path}: {_load_problem(path, exc)}", detail=str(exc), path=path) from None


def read_state_dict(path: str | Path) -> dict[str, torch.Tensor]:
    """Read a state dict with ``torch.load(weights_only=True)``; unwraps {"state_dict": ...} and "module."."""
    path = Path(path)
    data = torch_load(path, what="pretrained weights")
    for key in ("state_dict", "model_state", "model"):
        if isinstance(data, dict) and isinstance(data.get(key), dict):
            data = data[key]
            break
    if not isinstance(data, dict) or not all(isinstance(v, torch.Tensor) for v in data.values()):
        raise InputError(f"{path}: not a state dict (a mapping of names to tensors)", path=path)
    out: dict[str, torch.Tensor] = {}
    for k, v in data.items():
        out[k[len("module.") :] if k.startswith("module.") else k] = v
    return out
