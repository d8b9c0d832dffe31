"""Reading PedRec-format datasets: label fields in bulk, records by index, lazy image decode."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from dataclasses import asdict
from pathlib import Path

import h5py
import numpy as np

from pedrec.dataset.fields import FIELD_BY_NAME, FIELDS, PERSON_FIELDS, SCHEMA_VERSION, FieldSpec, field_spec
from pedrec.dataset.imageio import decode_image
from pedrec.dataset.sample import Sample
from pedrec.dataset.writer import MANIFEST, ShardInfo, sha256_file
from pedrec.errors import InputError, describe, where


def _manifest_error(path: Path, message: str) -> InputError:
    return InputError(f"{path}: {message}", path=path)


def _natural(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _check_shard_entry(path: Path, i: int, entry: object) -> ShardInfo:
    at = where("shards", i)
    if not isinstance(entry, dict):
        raise _manifest_error(path, f"{at} must be an object with name, frames, records and sha256 "
                                    f"(got {describe(entry)})")
    for key in ("name", "frames", "records", "sha256"):
        if key not in entry:
            raise _manifest_error(path, f"{at} has no field {key!r}")
    name = entry["name"]
    if not isinstance(name, str) or not name:
        raise _manifest_error(path, f"{at}.name must be a non-empty file name (got {describe(name)})")
    rel = Path(name)
    if rel.is_absolute() or ".." in rel.parts:
        raise _manifest_error(path, f"{at}.name must be a path inside the dataset folder (got {name!r})")
    for key in ("frames", "records"):
        if not _natural(entry[key]):
            raise _manifest_error(path, f"{at}.{key} must be a non-negative integer (got {describe(entry[key])})")
    if not isinstance(entry["sha256"], str):
        raise _manifest_error(path, f"{at}.sha256 must be a hex string (got {describe(entry['sha256'])})")
    return ShardInfo(name=name, frames=entry["frames"], records=entry["records"], sha256=entry["sha256"])


def load_manifest(root: str | os.PathLike) -> dict:
    """Read manifest.json and check its schema (docs/dataset_format.md); errors name the file and the field.

    The returned mapping's ``shards`` are checked entries; ``actions`` is a list of names, ``config`` a mapping.
    """
    root = Path(root)
    path = root / MANIFEST
    if root.is_file():
        raise InputError(f"{root}: is a file; a PedRec dataset is a directory with manifest.json", path=root)
    if path.is_dir():
        raise _manifest_error(path, "is a directory, expected the dataset's JSON manifest")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no manifest.json; is {root} a PedRec dataset directory?")
    try:
        manifest = json.loads(path.read_bytes())
    except json.JSONDecodeError as exc:
        raise _manifest_error(path, f"not valid JSON ({exc.msg} at line {exc.lineno})") from None
    except ValueError as exc:  # not UTF-8 text
        raise _manifest_error(path, f"not valid JSON ({exc.__class__.__name__})") from None
    if not isinstance(manifest, dict):
        raise _manifest_error(path, f"expected a JSON object (got {describe(manifest)})")
    for key in ("schema_version", "shards"):
        if key not in manifest:
            raise _manifest_error(path, f"missing key {key!r}")
    version = manifest["schema_version"]
    if not isinstance(version, str) or version.split(".")[0] != SCHEMA_VERSION.split(".")[0]:
        raise _manifest_error(path, f"unsupported schema_version {version!r} (this reader reads {SCHEMA_VERSION})")
    shards = manifest["shards"]
    if not isinstance(shards, list):
        raise _manifest_error(path, f"shards must be a list (got {describe(shards)})")
    checked = [_check_shard_entry(path, i, e) for i, e in enumerate(shards)]
    actions = manifest.get("actions", [])
    if not isinstance(actions, list) or not all(isinstance(a, str) for a in actions):
        raise _manifest_error(path, f"actions must be a list of names (got {describe(actions)})")
    for key in ("config", "generator", "render", "seeds"):
        if manifest.get(key) is not None and not isinstance(manifest[key], dict):
            raise _manifest_error(path, f"{key} must be an object (got {describe(manifest[key])})")
    return {**manifest, "shards": [asdict(s) for s in checked]}


LABEL_CACHE_SHARDS = 8  # shards whose person labels a reader keeps in memory


class DatasetReader:
    """Random access to the person-frame records of a PedRec dataset directory.

    HDF5 handles are opened lazily and per process, so a reader can be shared with DataLoader workers.
    """

    def __init__(self, root: str | os.PathLike, verify_checksums: bool = False):
        self.root = Path(root)
        self.manifest = load_manifest(self.root)
        self.shards = [ShardInfo(**s) for s in self.manifest["shards"]]
        self.actions: list[str] = list(self.manifest.get("actions", []))
        counts = np.array([s.records for s in self.shards], dtype=np.int64)
        self._offsets = np.concatenate([[0], np.cumsum(counts)])
        self._files: dict[int, h5py.File] = {}
        self._pid = os.getpid()
        self._frame_cache: dict[tuple[int, str], object] = {}
        self._label_order: list[tuple[int, str]] = []
        for i in range(len(self.shards)):
            self.check_shard(i)
        if verify_checksums:
            for s in self.shards:
                if sha256_file(self.root / s.name) != s.sha256:
                    raise ValueError(f"{self.root / s.name}: sha256 does not match manifest.json")

    # --- plumbing -----------------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self._offsets[-1])

    @property
    def num_frames(self) -> int:
        return sum(s.frames for s in self.shards)

    @property
    def name(self) -> str:
        return self.root.name

    def _shard_path(self, shard: int) -> Path:
        return self.root / self.shards[shard].name

    def _open(self, shard: int) -> h5py.File:
        path = self._shard_path(shard)
        if not path.exists():
            raise InputError(f"{path}: shard listed in {self.root / MANIFEST} is missing", path=path)
        if not path.is_file():
            raise InputError(f"{path}: shard listed in {self.root / MANIFEST} is not a file", path=path)
        try:
            return h5py.File(path, "r")
        except OSError as exc:
            if not os.access(path, os.R_OK) or "Permission denied" in str(exc):
                raise InputError(f"{path}: Permission denied (cannot read the shard)", path=path) from None
            raise InputError(f"{path}: cannot open shard: truncated or not HDF5 ({_h5_reason(exc)})",
                             detail=str(exc), path=path) from None

    def _file(self, shard: int) -> h5py.File:
        if os.getpid() != self._pid:  # forked worker: never reuse the parent's handles
            self._files, self._frame_cache, self._label_order, self._pid = {}, {}, [], os.getpid()
        if shard not in self._files:
            self._files[shard] = self._open(shard)
        return self._files[shard]

    def check_shard(self, shard: int) -> None:
        """Check that a shard opens and holds every required field with the shape, dtype and row count that
        docs/dataset_format.md and manifest.json give (metadata only: no data is read)."""
        info = self.shards[shard]
        path = self._shard_path(shard)
        with self._open(shard) as f:
            for spec in FIELDS:
                try:
                    node = f.get(spec.name)
                    if node is None:
                        if spec.required:
                            raise InputError(f"{path}: field {spec.name} is missing", path=path)
                        continue
                    rows = info.frames if spec.group == "frames" else info.records
                    _check_dataset(path, spec, node, rows)
                except InputError:
                    raise
                except (OSError, KeyError, ValueError, TypeError, RuntimeError) as exc:
                    raise InputError(f"{path}: field {spec.name} is unreadable, shard corrupt? ({_h5_reason(exc)})",
                                     detail=str(exc), path=path) from None
        self._shard_labels(shard)  # reads the person labels once and checks that each names a frame of the shard

    def shard_field(self, shard: int, name: str) -> np.ndarray:
        """The whole dataset `name` of one shard; an unreadable one is an error naming the shard and field."""
        path = self._shard_path(shard)
        try:
            return self._file(shard)[name][()]
        except KeyError:
            raise InputError(f"{path}: field {name} is missing", path=path) from None
        except (OSError, ValueError, TypeError, RuntimeError) as exc:
            raise InputError(f"{path}: field {name} is unreadable, shard corrupt? ({_h5_reason(exc)})",
                             detail=str(exc), path=path) from None

    def encoded_image(self, shard: int, frame: int) -> bytes:
        """The stored (encoded PNG/JPEG) bytes of one frame's image."""
        path = self._shard_path(shard)
        try:
            return self._file(shard)["frames/image"][frame].tobytes()
        except (OSError, KeyError, ValueError, TypeError, RuntimeError, IndexError) as exc:
            raise InputError(f"{path}: frame {frame}: frames/image is unreadable, shard corrupt? "
                             f"({_h5_reason(exc)})", detail=str(exc), path=path) from None

    def locate(self, index: int) -> tuple[int, int]:
        """Global record index -> (shard index, record index within the shard)."""
        if not -len(self) <= index < len(self):
            raise IndexError(f"record {index} out of range for {len(self)} records in {self.root}")
        index %= len(self)
        shard = int(np.searchsorted(self._offsets, index, side="right") - 1)
        return shard, int(index - self._offsets[shard])

    def close(self) -> None:
        for f in self._files.values():
            f.close()
        self._files.clear()

    def __enter__(self) -> DatasetReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        state["_files"], state["_frame_cache"], state["_label_order"] = {}, {}, []
        return state

    # --- bulk label access ----------------------------------------------------------------------
    def read_field(self, name: str) -> np.ndarray:
        """A non-image field concatenated over all shards (persons/* per record, frames/* per frame).

        `persons/frame` is returned as a global frame index over the whole dataset.
        """
        spec = field_spec(name)
        if spec.dtype == "bytes":
            raise ValueError(f"{name} holds encoded images; use image()/frame_image() instead")
        if spec.dtype == "str":
            return np.array([b for i in range(len(self.shards)) for b in self.frame_texts(i, name)], dtype=object)
        parts = []
        frame_offset = 0
        for i, s in enumerate(self.shards):
            arr = self._shard_labels(i)[name] if name == "persons/frame" else self.shard_field(i, name)
            if name == "persons/frame":
                arr = arr + frame_offset
            parts.append(arr)
            frame_offset += s.frames
        if not parts:
            return np.zeros((0,) + spec.fixed_shape(), dtype=spec.np_dtype)
        return np.concatenate(parts)

    # --- per record -----------------------------------------------------------------------------
    def _frame_field(self, shard: int, name: str) -> np.ndarray:
        key = (shard, name)
        if key not in self._frame_cache:
            self._frame_cache[key] = self.shard_field(shard, name)
        return self._frame_cache[key]

    def _shard_labels(self, shard: int) -> dict[str, np.ndarray]:
        """Every person field of a shard, read in bulk once (a few small reads instead of one per field and
        record); the most recent shards stay cached."""
        key = (shard, "persons")
        if key not in self._frame_cache:
            f = self._file(shard)
            labels = {spec.name: self.shard_field(shard, spec.name) for spec in PERSON_FIELDS if spec.name in f}
            frames = labels.get("persons/frame", np.zeros(0, np.int64))
            bad = np.flatnonzero((frames < 0) | (frames >= self.shards[shard].frames))
            if len(bad):
                path, last = self._shard_path(shard), self.shards[shard].frames - 1
                raise InputError(f"{path}: record {int(bad[0])}: persons/frame {int(frames[bad[0]])} is not a frame "
                                 f"of the shard (0..{last})", path=path)
            self._frame_cache[key] = labels
            self._label_order.append(key)
            while len(self._label_order) > LABEL_CACHE_SHARDS:
                self._frame_cache.pop(self._label_order.pop(0), None)
        return self._frame_cache[key]

    def record(self, index: int) -> dict[str, np.ndarray]:
        """All label fields of one record plus its frame's non-image fields, keyed by field name."""
        shard, local = self.locate(index)
        out = {name: arr[local] for name, arr in self._shard_labels(shard).items()}
        frame = int(out["persons/frame"])
        for name in ("frames/width", "frames/height", "frames/K", "frames/cam_to_world", "frames/scene_id",
                     "frames/frame_index"):
            out[name] = self._frame_field(shard, name)[frame]
        out["frames/background"] = self.frame_texts(shard, "frames/background")[frame]
        return out

    def frame_texts(self, shard: int, name: str) -> list[str]:
        """A text field of every frame of a shard; empty strings where the shard predates the field."""
        key = (shard, name)
        if key not in self._frame_cache:
            f = self._file(shard)
            n = self.shards[shard].frames
            if name in f:
                raw = self.shard_field(shard, name)
                self._frame_cache[key] = [v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v) for v in raw]
            else:
                self._frame_cache[key] = [""] * n
        return self._frame_cache[key]

    def background(self, index: int) -> str:
        """`frames/background` of the frame of record `index`: its photo, relative to its photo set ('' = none)."""
        shard, local = self.locate(index)
        frame = int(self._shard_labels(shard)["persons/frame"][local])
        return self.frame_texts(shard, "frames/background")[frame]

    def frame_image(self, shard: int, frame: int) -> np.ndarray:
        data = self.encoded_image(shard, frame)
        return decode_image(data, what=f"{self._shard_path(shard)}: frame {frame}")

    def image(self, index: int) -> np.ndarray:
        """The decoded RGB image of the frame that record `index` belongs to."""
        shard, local = self.locate(index)
        frame = int(self._shard_labels(shard)["persons/frame"][local])
        return self.frame_image(shard, frame)

    def action_name(self, action_id: int) -> str:
        return self.actions[action_id] if 0 <= action_id < len(self.actions) else str(action_id)

    def sample(self, index: int) -> Sample:
        """Record `index` as the common Sample structure (sim data: every label present)."""
        r = self.record(index)
        supported = r["persons/joint_supported"].astype(bool)
        in_frame = r["persons/joint_in_frame"].astype(bool)
        visible = in_frame & ~r["persons/joint_occluded"].astype(bool) & ~r["persons/joint_self_occluded"]
        shard, local = self.locate(index)
        return Sample(
            dataset=self.name,
            image_loader=_ImageLoader(self, index),
            bbox=r["persons/bbox"].astype(np.float32),
            joints_2d=r["persons/joints_2d"].astype(np.float32),
            joints_2d_valid=supported & in_frame,
            joints_3d=r["persons/joints_3d"].astype(np.float32),
            joints_3d_valid=supported.copy(),
            visibility=visible & supported,
            visibility_supported=supported.copy(),
            body_orientation=r["persons/body_orientation"].astype(np.float32),
            head_orientation=r["persons/head_orientation"].astype(np.float32),
            has_body_theta=True,
            has_body_phi=True,
            has_head_theta=True,
            has_head_phi=True,
            env_position=r["persons/env_position"].astype(np.float32),
            K=r["frames/K"].astype(np.float64),
            action=self.action_name(int(r["persons/action"])),
            key=f"{self.shards[shard].name}:{local}",
            meta={"bbox_full": r["persons/bbox_full"], "track_id": int(r["persons/track_id"]),
                  "body_id": int(r["persons/body_id"]), "background": r["frames/background"]},
        )

    def __getitem__(self, index: int) -> Sample:
        return self.sample(index)

    def __iter__(self) -> Iterator[Sample]:
        for i in range(len(self)):
            yield self.sample(i)


def _h5_reason(exc: BaseException) -> str:
    """The gist of an h5py error: the text in its first parentheses ("truncated file: eof = ...")."""
    text = str(exc)
    start, end = text.find("("), text.find(")")
    reason = text[start + 1 : end] if 0 <= start < end else text
    return reason.split(", sblock")[0].strip()[:120] or type(exc).__name__


def _check_dataset(path: Path, spec: FieldSpec, node: object, rows: int) -> None:
    if not isinstance(node, h5py.Dataset):
        raise InputError(f"{path}: {spec.name} is not a dataset (got an HDF5 {type(node).__name__})", path=path)
    shape, dtype = node.shape, node.dtype
    expect = (rows,) + spec.fixed_shape()
    if shape != expect:
        raise InputError(f"{path}: field {spec.name} has shape {shape}, expected {expect} (manifest.json: "
                         f"{rows} {'frames' if spec.group == 'frames' else 'records'})", path=path)
    if spec.dtype == "bytes":
        ok = h5py.check_vlen_dtype(dtype) is not None
    elif spec.dtype == "str":
        ok = h5py.check_string_dtype(dtype) is not None or h5py.check_vlen_dtype(dtype) is not None
    else:
        ok = dtype.kind in ("b", "i", "u", "f") and (dtype.kind == "f") == (spec.np_dtype.kind == "f")
        ok = ok or (spec.np_dtype.kind in "iub" and dtype.kind in "iub")
    if not ok:
        raise InputError(f"{path}: field {spec.name} has dtype {dtype}, expected {spec.dtype}", path=path)


class _ImageLoader:
    """A picklable lazy image loader bound to one record."""

    def __init__(self, reader: DatasetReader, index: int):
        self.reader, self.index = reader, index

    def __call__(self) -> np.ndarray:
        return self.reader.image(self.index)


__all__ = ["DatasetReader", "load_manifest", "FIELD_BY_NAME"]
