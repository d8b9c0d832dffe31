"""File helpers shared by the real-dataset readers: lazy image loading and clear errors for missing
files or fields. Torch-free."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from pedrec.errors import InputError, describe


class ImageFile:
    """A picklable, lazy image loader: calling it decodes the file to HxWx3 uint8 RGB."""

    __slots__ = ("path",)

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)

    def __call__(self) -> np.ndarray:
        if not self.path.is_file():
            raise FileNotFoundError(f"{self.path}: image file not found")
        bgr = cv2.imread(str(self.path), cv2.IMREAD_COLOR)
        if bgr is None:
            raise ValueError(f"{self.path}: cannot decode image file (not a readable PNG/JPEG/BMP/WebP)")
        return np.ascontiguousarray(bgr[:, :, ::-1])

    def __repr__(self) -> str:
        return f"ImageFile({str(self.path)!r})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ImageFile) and other.path == self.path

    def __hash__(self) -> int:
        return hash(self.path)


def require_file(path: str | Path, what: str) -> Path:
    """Return `path` as a Path; raise FileNotFoundError naming `what` when it is not a file."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: {what} not found")
    return p


def require_dir(path: str | Path, what: str) -> Path:
    """Return `path` as a Path; raise FileNotFoundError naming `what` when it is not a directory."""
    p = Path(path)
    if not p.is_dir():
        raise FileNotFoundError(f"{p}: {what} not found (expected a directory)")
    return p


def require_key(obj: Any, key: str, file: str | Path, where: str = "") -> Any:
    """obj[key], or an InputError naming the file, the place in it and the missing field."""
    if isinstance(obj, dict):  # fast path: readers call this once per field of large files
        try:
            return obj[key]
        except KeyError:
            raise InputError(f"{file}: {where or 'entry'} has no field {key!r}", path=file) from None
    if not isinstance(obj, Mapping):
        raise InputError(f"{file}: {where or 'entry'} is not an object (got {describe(obj)})", path=file)
    if key not in obj:
        raise InputError(f"{file}: {where or 'entry'} has no field {key!r}", path=file)
    return obj[key]


def load_json(path: str | Path, what: str) -> Any:
    """Parse a JSON file; missing file -> FileNotFoundError, bad JSON -> InputError with the line."""
    p = Path(path)
    if p.is_dir():
        raise InputError(f"{p}: is a directory, expected the {what}", path=p)
    p = require_file(p, what)
    try:
        with p.open("rb") as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{p}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})", path=p) from None
    except ValueError:  # not UTF-8/16/32 text
        raise InputError(f"{p}: not valid JSON (not UTF-8 text)", path=p) from None


_NUMBER_TYPES = (int, float)


#: Largest pixel coordinate or size a label may hold: beyond it no image holds the point (and float32 overflows).
MAX_PIXELS = 1e6


def number_list(value: Any, n: int | None, file: str | Path, where: str, field: str,
                limit: float = MAX_PIXELS) -> list[float]:
    """`value` as a list of `n` finite numbers within +-`limit` (JSON booleans and strings are not numbers), or an
    InputError naming the file, the entry and the field. ``n=None`` accepts any length."""
    if type(value) is list and (n is None or len(value) == n) and all(type(v) in _NUMBER_TYPES for v in value):
        if all(-limit <= v <= limit for v in value):  # False for NaN
            return value
    if not isinstance(value, list):
        raise InputError(f"{file}: {where}: {field} must be a list of {n or 'some'} numbers (got {describe(value)})",
                         path=file)
    if n is not None and len(value) != n:
        raise InputError(f"{file}: {where}: {field} must hold {n} numbers (got {len(value)})", path=file)
    for i, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, _NUMBER_TYPES) or not math.isfinite(v):
            raise InputError(f"{file}: {where}: {field}[{i}] must be a finite number (got {describe(v)})", path=file)
        if abs(v) > limit:
            raise InputError(f"{file}: {where}: {field}[{i}] = {v!r} is beyond {limit:g}", path=file)
    return value


def integer_field(obj: dict, key: str, file: str | Path, where: str, default: Any = ...) -> int:
    """obj[key] as an int (not a boolean, not a string), or an InputError naming file, entry and field."""
    if key not in obj:
        if default is ...:
            raise InputError(f"{file}: {where} has no field {key!r}", path=file)
        return default
    v = obj[key]
    if isinstance(v, bool) or not isinstance(v, int):
        if isinstance(v, float) and v.is_integer():
            return int(v)
        raise InputError(f"{file}: {where}: {key} must be an integer (got {describe(v)})", path=file)
    return v


def text_field(obj: dict, key: str, file: str | Path, where: str) -> str:
    """obj[key] as a non-empty string, or an InputError naming file, entry and field."""
    if key not in obj:
        raise InputError(f"{file}: {where} has no field {key!r}", path=file)
    v = obj[key]
    if not isinstance(v, str) or not v:
        raise InputError(f"{file}: {where}: {key} must be a non-empty string (got {describe(v)})", path=file)
    return v


def check_image_files(samples: Any, name: str = "") -> None:
    """Raise InputError naming the first missing image file of a reader that reads image files (``image_files()``),
    so that training and evaluation fail before their work, not in the middle of it."""
    files = getattr(samples, "image_files", None)
    if not callable(files):
        return
    paths = files()
    missing = [p for p in paths if not p.is_file()]
    if missing:
        of = f" of {name}" if name else ""
        raise InputError(f"{missing[0]}: image file not found ({len(missing)} of the {len(paths)} images{of} "
                         "are missing)", path=missing[0])
