"""Helpers shared by the exporters and `simgen show`: opening a dataset, frame lookup, image types."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from pedrec.dataset.reader import DatasetReader


def open_reader(root: str | os.PathLike) -> DatasetReader:
    """A reader for the dataset directory `root`; FileNotFoundError names a missing directory or manifest."""
    path = Path(root)
    if not path.is_dir():
        raise FileNotFoundError(f"{path}: dataset directory not found")
    return DatasetReader(path)


def frame_locations(reader: DatasetReader) -> np.ndarray:
    """(F, 2) int array: (shard index, frame index within the shard) of every global frame index."""
    parts = [np.stack([np.full(s.frames, i), np.arange(s.frames)], axis=1) for i, s in enumerate(reader.shards)]
    return np.concatenate(parts).astype(np.int64) if parts else np.zeros((0, 2), np.int64)


def image_extension(data: bytes) -> str:
    """'.png' or '.jpg' from the magic bytes of an encoded image."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return ".png"
    if data[:3] == b"\xff\xd8\xff":
        return ".jpg"
    raise ValueError(f"encoded image is neither PNG nor JPEG (starts with {data[:8]!r})")
