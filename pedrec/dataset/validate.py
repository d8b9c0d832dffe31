"""Validation of a PedRec dataset directory: the first violation, named by shard, record and field."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from pedrec.dataset.fields import FIELDS, FieldSpec
from pedrec.dataset.reader import load_manifest
from pedrec.dataset.writer import sha256_file
from pedrec.errors import InputError
from pedrec.geometry import angular_error, direction_to_angles, project, root_relative

PROJECTION_TOL_PX = 0.01
ANGLE_TOL_DEG = 0.01
UNIT_TOL = 1e-4
HIP_REL_TOL_MM = 0.01


class ValidationError(InputError):
    """A dataset violation; `str()` names the shard, record (or frame) and field."""

    def __init__(self, shard: str, field: str, message: str, record: int | None = None, frame: int | None = None):
        self.shard, self.field, self.record, self.frame = shard, field, record, frame
        where = shard
        if record is not None:
            where += f", record {record}"
        if frame is not None:
            where += f", frame {frame}"
        super().__init__(f"{where}, field {field}: {message}")


@dataclass(frozen=True)
class ValidationSummary:
    shards: int
    frames: int
    records: int

    def __str__(self) -> str:
        return f"valid PedRec dataset: {self.shards} shards, {self.frames} frames, {self.records} person-frames"


def _first(bad: np.ndarray) -> int:
    return int(np.flatnonzero(bad.reshape(len(bad), -1).any(axis=1))[0])


def _check_array(shard: str, spec: FieldSpec, arr: np.ndarray, rows: int) -> None:
    what = "record" if spec.group == "persons" else "frame"
    if arr.shape != (rows,) + spec.fixed_shape():
        raise ValidationError(shard, spec.name, f"shape {arr.shape}, expected {(rows,) + spec.fixed_shape()}")
    if arr.dtype != spec.np_dtype:
        raise ValidationError(shard, spec.name, f"dtype {arr.dtype}, expected {spec.np_dtype}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        i = _first(~np.isfinite(arr))
        raise ValidationError(shard, spec.name, "NaN or inf", **{what: i})


def validate_dataset(root: str | os.PathLike, check_checksums: bool = True) -> ValidationSummary:
    """Check every shard of a dataset; raises ValidationError (or ValueError/FileNotFoundError for the
    directory itself) at the first violation, returns a summary when valid."""
    root = Path(root)
    manifest = load_manifest(root)
    photo_root = _photo_root(manifest)
    frames_total = records_total = 0
    for entry in manifest["shards"]:
        name = entry["name"]
        path = root / name
        if not path.is_file():
            raise ValidationError(name, "-", "shard file listed in manifest.json is missing")
        if check_checksums and sha256_file(path) != entry["sha256"]:
            raise ValidationError(name, "-", "sha256 checksum does not match manifest.json")
        try:
            f = h5py.File(path, "r")
        except OSError as exc:
            raise ValidationError(name, "-", f"cannot open shard, truncated or not HDF5 ({exc})") from None
        with f:
            data = _load_shard(name, f)
        frames = len(data["frames/width"])
        records = len(data["persons/frame"])
        if frames != entry["frames"] or records != entry["records"]:
            raise ValidationError(
                name, "-", f"holds {frames} frames / {records} records, manifest says {entry['frames']} / "
                f"{entry['records']}"
            )
        for spec in FIELDS:
            if spec.name in data and spec.dtype not in ("bytes", "str"):
                _check_array(name, spec, data[spec.name], frames if spec.group == "frames" else records)
        _check_frames(name, data)
        _check_backgrounds(name, data, photo_root)
        _check_persons(name, data, len(manifest.get("actions", [])))
        frames_total += frames
        records_total += records
    return ValidationSummary(len(manifest["shards"]), frames_total, records_total)


def _load_shard(name: str, f: h5py.File) -> dict[str, np.ndarray]:
    data: dict[str, np.ndarray] = {}
    for spec in FIELDS:
        if spec.name not in f:
            if spec.required:
                raise ValidationError(name, spec.name, "missing field")
            continue
        try:
            if spec.dtype == "bytes":
                ds = f[spec.name]
                data[spec.name] = np.array([len(ds[i]) for i in range(ds.shape[0])], dtype=np.int64)
            elif spec.dtype == "str":
                raw = f[spec.name][()]
                texts = [v.decode("utf-8") if isinstance(v, bytes) else v for v in raw]
                data[spec.name] = np.array(texts, dtype=object)
            else:
                data[spec.name] = f[spec.name][()]
        except OSError as exc:
            raise ValidationError(name, spec.name, f"unreadable data, shard truncated? ({exc})") from None
    return data


def _check_frames(name: str, d: dict[str, np.ndarray]) -> None:
    frames = len(d["frames/width"])
    for field in ("frames/image",) + tuple(k for k in ("frames/depth", "frames/segmentation") if k in d):
        if len(d[field]) != frames:
            raise ValidationError(name, field, f"{len(d[field])} entries for {frames} frames")
        if np.any(d[field] == 0):
            raise ValidationError(name, field, "empty encoded image", frame=_first(d[field] == 0))
    for field in ("frames/width", "frames/height"):
        if np.any(d[field] <= 0):
            raise ValidationError(name, field, "must be positive", frame=_first(d[field] <= 0))
    K = d["frames/K"]
    bad = (K[:, 0, 0] <= 0) | (K[:, 1, 1] <= 0) | np.any(np.abs(K[:, 2] - [0, 0, 1]) > 1e-9, axis=1)
    if np.any(bad):
        raise ValidationError(name, "frames/K", "not a pinhole intrinsics matrix", frame=_first(bad))
    R = d["frames/cam_to_world"][:, :3, :3]
    err = np.abs(np.einsum("fij,fkj->fik", R, R) - np.eye(3)).max(axis=(1, 2))
    bottom = np.abs(d["frames/cam_to_world"][:, 3] - [0, 0, 0, 1]).max(axis=1)
    bad = (err > 1e-5) | (bottom > 1e-9)
    if np.any(bad):
        raise ValidationError(name, "frames/cam_to_world", "not a rigid transform", frame=_first(bad))


def _photo_root(manifest: dict) -> Path | None:
    """The photo folder named by the dataset's config (environment.backgrounds_dir), where it exists here."""
    folder = (manifest.get("config") or {}).get("environment", {}).get("backgrounds_dir")
    if not folder:
        return None
    p = Path(folder).expanduser()
    if not p.is_absolute() and not p.is_dir():  # relative names are looked up in scenes/ (simgen.scene.photos)
        p = Path(__file__).resolve().parents[2] / "scenes" / p
    return p if p.is_dir() else None


def _check_backgrounds(name: str, d: dict[str, np.ndarray], photo_root: Path | None) -> None:
    """frames/background: one string per frame; where the photo set is here, each name is a file of it."""
    if "frames/background" not in d:
        return
    names = d["frames/background"]
    frames = len(d["frames/width"])
    if len(names) != frames:
        raise ValidationError(name, "frames/background", f"{len(names)} entries for {frames} frames")
    if photo_root is None:
        return
    for i, rel in enumerate(names):
        if rel and (Path(rel).is_absolute() or ".." in Path(rel).parts or not (photo_root / rel).is_file()):
            raise ValidationError(name, "frames/background", f"{rel!r} is not a file of {photo_root}", frame=i)


def _check_persons(name: str, d: dict[str, np.ndarray], num_actions: int) -> None:
    frames = len(d["frames/width"])
    fr = d["persons/frame"]
    bad = (fr < 0) | (fr >= frames)
    if np.any(bad):
        raise ValidationError(name, "persons/frame", f"index outside 0..{frames - 1}", record=_first(bad))
    for field in ("persons/bbox", "persons/bbox_full"):
        bad = (d[field][:, 2] < 0) | (d[field][:, 3] < 0)
        if np.any(bad):
            raise ValidationError(name, field, "negative width or height", record=_first(bad))
    if num_actions:
        a = d["persons/action"]
        bad = (a < 0) | (a >= num_actions)
        if np.any(bad):
            raise ValidationError(name, "persons/action", f"id outside the {num_actions} manifest actions",
                                  record=_first(bad))
    for part in ("body", "head"):
        dirs = d[f"persons/{part}_dir"].astype(np.float64)
        norm = np.linalg.norm(dirs, axis=1)
        bad = np.abs(norm - 1.0) > UNIT_TOL
        if np.any(bad):
            i = _first(bad)
            raise ValidationError(name, f"persons/{part}_dir", f"not a unit vector (norm {norm[i]:.6f})", record=i)
        ori = d[f"persons/{part}_orientation"].astype(np.float64)
        bad = (ori[:, 0] < 0) | (ori[:, 0] > 180) | (ori[:, 1] < 0) | (ori[:, 1] >= 360)
        if np.any(bad):
            i = _first(bad)
            raise ValidationError(name, f"persons/{part}_orientation",
                                  f"angle out of range (theta {ori[i, 0]:.3f}, phi {ori[i, 1]:.3f})", record=i)
        expect = direction_to_angles(dirs)
        horizontal = np.hypot(dirs[:, 0], dirs[:, 2]) > 1e-6
        bad = (np.abs(expect[:, 0] - ori[:, 0]) > ANGLE_TOL_DEG) | (
            horizontal & (angular_error(expect[:, 1], ori[:, 1]) > ANGLE_TOL_DEG)
        )
        if np.any(bad):
            i = _first(bad)
            raise ValidationError(name, f"persons/{part}_orientation",
                                  f"({ori[i, 0]:.4f}, {ori[i, 1]:.4f}) does not match {part}_dir "
                                  f"({expect[i, 0]:.4f}, {expect[i, 1]:.4f})", record=i)
    cam = d["persons/joints_3d_cam"].astype(np.float64)
    rel = root_relative(cam)
    bad = np.abs(rel - d["persons/joints_3d"]).max(axis=(1, 2)) > HIP_REL_TOL_MM
    if np.any(bad):
        raise ValidationError(name, "persons/joints_3d", "not joints_3d_cam minus hip_center", record=_first(bad))
    hip = cam[:, 17]
    bad = np.abs(hip - d["persons/env_position"]).max(axis=1) > HIP_REL_TOL_MM
    if np.any(bad):
        raise ValidationError(name, "persons/env_position", "not the hip_center of joints_3d_cam",
                              record=_first(bad))
    K = d["frames/K"][fr]
    uv = np.stack([project(cam[i], K[i]) for i in range(len(cam))]) if len(cam) else np.zeros((0, 26, 2))
    in_front = cam[..., 2] > 10.0
    err = np.where(in_front, np.linalg.norm(uv - d["persons/joints_2d"], axis=-1), 0.0)
    bad = err > PROJECTION_TOL_PX
    if np.any(bad):
        i = _first(bad)
        raise ValidationError(name, "persons/joints_2d",
                              f"differs from the projection of joints_3d_cam through K by {err[i].max():.4f} px",
                              record=i)
