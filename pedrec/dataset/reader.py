"""Reading PedRec-format datasets: label fields in bulk, records by index, lazy image decode."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np

from pedrec.dataset.fields import FIELD_BY_NAME, PERSON_FIELDS, field_spec
from pedrec.dataset.imageio import decode_image
from pedrec.dataset.sample import Sample
from pedrec.dataset.writer import MANIFEST, ShardInfo, sha256_file


def load_manifest(root: str | os.PathLike) -> dict:
    path = Path(root) / MANIFEST
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no manifest.json; is {root} a PedRec dataset directory?")
    try:
        manifest = json.loads(path.read_text())
    except ValueError as exc:
        raise ValueError(f"{path}: not valid JSON ({exc})") from None
    for key in ("schema_version", "shards"):
        if key not in manifest:
            raise ValueError(f"{path}: missing key {key!r}")
    return manifest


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

    def _file(self, shard: int) -> h5py.File:
        if os.getpid() != self._pid:  # forked worker: never reuse the parent's handles
            self._files, self._frame_cache, self._label_order, self._pid = {}, {}, [], os.getpid()
        if shard not in self._files:
            path = self.root / self.shards[shard].name
            try:
                self._files[shard] = h5py.File(path, "r")
            except OSError as exc:
                raise ValueError(f"{path}: cannot open shard ({exc})") from None
        return self._files[shard]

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
    def has_field(self, name: str) -> bool:
        return all(name in self._file(i) for i in range(len(self.shards))) if self.shards else False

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
            f = self._file(i)
            if name not in f:
                raise KeyError(f"{self.root / s.name}: missing field {name}")
            arr = f[name][()]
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
            self._frame_cache[key] = self._file(shard)[name][()]
        return self._frame_cache[key]

    def _shard_labels(self, shard: int) -> dict[str, np.ndarray]:
        """Every person field of a shard, read in bulk once (a few small reads instead of one per field and
        record); the most recent shards stay cached."""
        key = (shard, "persons")
        if key not in self._frame_cache:
            f = self._file(shard)
            self._frame_cache[key] = {spec.name: f[spec.name][()] for spec in PERSON_FIELDS if spec.name in f}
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
                self._frame_cache[key] = [v.decode("utf-8") if isinstance(v, bytes) else str(v) for v in f[name][()]]
            else:
                self._frame_cache[key] = [""] * n
        return self._frame_cache[key]

    def background(self, index: int) -> str:
        """`frames/background` of the frame of record `index`: its photo, relative to its photo set ('' = none)."""
        shard, local = self.locate(index)
        frame = int(self._shard_labels(shard)["persons/frame"][local])
        return self.frame_texts(shard, "frames/background")[frame]

    def frame_image(self, shard: int, frame: int) -> np.ndarray:
        data = self._file(shard)["frames/image"][frame]
        return decode_image(data, what=f"{self.root / self.shards[shard].name} frame {frame}")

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


class _ImageLoader:
    """A picklable lazy image loader bound to one record."""

    def __init__(self, reader: DatasetReader, index: int):
        self.reader, self.index = reader, index

    def __call__(self) -> np.ndarray:
        return self.reader.image(self.index)


__all__ = ["DatasetReader", "load_manifest", "FIELD_BY_NAME"]
