"""File helpers shared by the real-dataset readers: lazy image loading and clear errors for missing
files or fields. Torch-free."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import cv2
import numpy as np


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
    """obj[key], or a ValueError naming the file, the place in it and the missing field."""
    if isinstance(obj, dict):  # fast path: readers call this once per field of large files
        try:
            return obj[key]
        except KeyError:
            raise ValueError(f"{file}: {where or 'entry'} has no field {key!r}") from None
    if not isinstance(obj, Mapping):
        raise ValueError(f"{file}: {where or 'entry'} is not an object (got {type(obj).__name__})")
    if key not in obj:
        raise ValueError(f"{file}: {where or 'entry'} has no field {key!r}")
    return obj[key]


def load_json(path: str | Path, what: str) -> Any:
    """Parse a JSON file; missing file -> FileNotFoundError, bad JSON -> ValueError with the line."""
    p = require_file(path, what)
    try:
        with p.open("rb") as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        raise ValueError(f"{p}: not valid JSON ({e.msg} at line {e.lineno}, column {e.colno})") from None
