"""Writing PedRec-format datasets: atomic shards with sidecars, and the manifest assembled from them.

Layout of a dataset directory::

    manifest.json            schema, generator, resolved config, seeds, render info, shard list
    shards/000000.h5         one shard: F frames and N person-frame records (see fields.py)
    shards/000000.json       the shard's sidecar: counts and sha256, written after the shard

A shard is written to a temporary name and renamed only when complete, then its sidecar is written the
same way; a shard without a sidecar is incomplete and is ignored (and overwritten on resume).
Stateless workers can therefore write shards independently; `write_manifest` collects them.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from pedrec.atomic import atomic_path, atomic_write_json
from pedrec.dataset.fields import FIELD_BY_NAME, FRAME_FIELDS, PERSON_FIELDS, SCHEMA_VERSION, FieldSpec

SHARD_DIR = "shards"
MANIFEST = "manifest.json"


@dataclass(frozen=True)
class ShardInfo:
    name: str  # path relative to the dataset root, e.g. "shards/000000.h5"
    frames: int
    records: int
    sha256: str


def sha256_file(path: str | os.PathLike, chunk: int = 1 << 20) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def _check(spec: FieldSpec, value: Any, what: str) -> np.ndarray | bytes | str:
    if spec.dtype == "str":
        if not isinstance(value, str):
            raise ValueError(f"{what}: field {spec.name} must be a string, got {type(value).__name__}")
        return value
    if spec.dtype == "bytes":
        if isinstance(value, np.ndarray):
            value = value.tobytes()
        if not isinstance(value, (bytes, bytearray)) or len(value) == 0:
            raise ValueError(f"{what}: field {spec.name} must be non-empty encoded bytes")
        return bytes(value)
    arr = np.asarray(value)
    if spec.np_dtype.kind != "b" and arr.dtype.kind not in "biuf":
        raise ValueError(f"{what}: field {spec.name} must be numeric, got dtype {arr.dtype}")
    if arr.shape != spec.fixed_shape():
        raise ValueError(f"{what}: field {spec.name} must have shape {spec.fixed_shape()}, got {arr.shape}")
    return arr.astype(spec.np_dtype, copy=False)


class ShardWriter:
    """Accumulates frames and person records of one shard and writes them atomically on close().

    Use as a context manager: on an exception nothing is left on disk.
    """

    def __init__(self, root: str | os.PathLike, index: int, compression: str | None = "gzip"):
        self.root = Path(root)
        self.name = f"{SHARD_DIR}/{index:06d}.h5"
        self.path = self.root / self.name
        self.compression = compression
        self._frames: dict[str, list] = {f.name: [] for f in FRAME_FIELDS}
        self._persons: dict[str, list] = {f.name: [] for f in PERSON_FIELDS}
        self._optional_frames: set[str] = set()
        self._closed = False

    @property
    def num_frames(self) -> int:
        return len(self._frames["frames/width"])

    @property
    def num_records(self) -> int:
        return len(self._persons["persons/frame"])

    def add_frame(self, **fields: Any) -> int:
        """Add one frame; keyword names are field names without the 'frames/' prefix. Returns its index."""
        idx = self.num_frames
        what = f"{self.name} frame {idx}"
        unknown = set(fields) - {f.name.split("/", 1)[1] for f in FRAME_FIELDS}
        if unknown:
            raise KeyError(f"{what}: unknown frame field(s) {sorted(unknown)}")
        for spec in FRAME_FIELDS:
            key = spec.name.split("/", 1)[1]
            if key not in fields or fields[key] is None:
                if spec.required:
                    raise KeyError(f"{what}: missing frame field {spec.name}")
                if spec.name in self._optional_frames:
                    raise KeyError(f"{what}: optional field {spec.name} given for earlier frames but not this one")
                continue
            if not spec.required:
                if idx > 0 and spec.name not in self._optional_frames:
                    raise KeyError(f"{what}: optional field {spec.name} must be given for every frame or none")
                self._optional_frames.add(spec.name)
            self._frames[spec.name].append(_check(spec, fields[key], what))
        return idx

    def add_person(self, **fields: Any) -> int:
        """Add one person-frame record; keyword names are field names without the 'persons/' prefix."""
        idx = self.num_records
        what = f"{self.name} record {idx}"
        names = {f.name.split("/", 1)[1] for f in PERSON_FIELDS}
        unknown = set(fields) - names
        if unknown:
            raise KeyError(f"{what}: unknown person field(s) {sorted(unknown)}")
        missing = names - set(fields)
        if missing:
            raise KeyError(f"{what}: missing person field(s) {sorted(missing)}")
        frame = int(fields["frame"])
        if not 0 <= frame < self.num_frames:
            raise ValueError(f"{what}: persons/frame {frame} is not a frame of this shard (has {self.num_frames})")
        for spec in PERSON_FIELDS:
            self._persons[spec.name].append(_check(spec, fields[spec.name.split("/", 1)[1]], what))
        return idx

    def close(self) -> ShardInfo:
        """Write the shard (temporary name, then rename) and its sidecar; returns the shard info."""
        if self._closed:
            raise RuntimeError(f"{self.name} already closed")
        with atomic_path(self.path, suffix=".tmp.h5") as tmp, h5py.File(tmp, "w", track_order=True) as f:
            for name, rows in list(self._frames.items()) + list(self._persons.items()):
                spec = FIELD_BY_NAME[name]
                if not rows and not spec.required:
                    continue
                self._write_dataset(f, spec, rows)
            f.attrs["schema_version"] = SCHEMA_VERSION
        info = ShardInfo(self.name, self.num_frames, self.num_records, sha256_file(self.path))
        atomic_write_json(self.path.with_suffix(".json"), asdict(info))
        self._closed = True
        return info

    def _write_dataset(self, f: h5py.File, spec: FieldSpec, rows: list) -> None:
        # track_times=False keeps shards byte-identical across runs (determinism, checksums).
        if spec.dtype == "str":
            f.create_dataset(spec.name, data=np.array(rows, dtype=object), dtype=h5py.string_dtype(), track_times=False)
            return
        if spec.dtype == "bytes":
            ds = f.create_dataset(spec.name, (len(rows),), dtype=h5py.vlen_dtype(np.uint8), track_times=False)
            for i, b in enumerate(rows):
                ds[i] = np.frombuffer(b, dtype=np.uint8)
            return
        data = np.stack(rows).astype(spec.np_dtype) if rows else np.zeros((0,) + spec.fixed_shape(), spec.np_dtype)
        kwargs: dict[str, Any] = {"track_times": False}
        if self.compression and data.size > 1024:
            kwargs.update(compression=self.compression, shuffle=True)
        f.create_dataset(spec.name, data=data, **kwargs)

    def abort(self) -> None:
        self._closed = True

    def __enter__(self) -> ShardWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is not None:
            self.abort()
        elif not self._closed:
            self.close()


def completed_shards(root: str | os.PathLike) -> list[ShardInfo]:
    """Shards of a dataset directory that were completely written (shard file plus matching sidecar)."""
    shard_dir = Path(root) / SHARD_DIR
    infos = []
    for side in sorted(shard_dir.glob("*.json")):
        try:
            info = ShardInfo(**json.loads(side.read_text()))
        except (ValueError, TypeError) as exc:
            raise ValueError(f"{side}: corrupt shard sidecar ({exc})") from None
        if (Path(root) / info.name).is_file():
            infos.append(info)
    return infos


def write_manifest(
    root: str | os.PathLike,
    *,
    generator: str,
    generator_version: str,
    config: dict,
    seeds: dict,
    render: dict | None = None,
    actions: list[str] | None = None,
    extra: dict | None = None,
) -> dict:
    """Assemble manifest.json from the completed shards of `root` and write it atomically."""
    shards = completed_shards(root)
    manifest = {
        "schema_version": SCHEMA_VERSION,
        "generator": {"name": generator, "version": generator_version},
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "config": config,
        "seeds": seeds,
        "render": render or {},
        "actions": list(actions or []),
        "totals": {"frames": sum(s.frames for s in shards), "records": sum(s.records for s in shards)},
        "shards": [asdict(s) for s in shards],
    }
    if extra:
        manifest.update(extra)
    atomic_write_json(Path(root) / MANIFEST, manifest)
    return manifest
