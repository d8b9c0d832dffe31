"""Per-record label quantities of a dataset, read without decoding images.

Every dataset (PedRec shards or a real dataset read into :class:`pedrec.dataset.sample.Sample`) is
reduced to :class:`DatasetLabels`: one value per record for each statistic, NaN where the record has
no such label. Definitions (also in docs/stats.md and the report):

  b2d   diagonal of the 2D person box, sqrt(w^2 + h^2), px (PedRec: ``persons/bbox``, the visible box)
  box_h height of the 2D person box, px (how large a person is in the image; photographs are the yardstick)
  b3d   diagonal of the axis-aligned 3D bounding box of the labelled 3D joints, mm (>= 2 joints)
  d     Euclidean distance from the camera centre to the hip_center, |env_position|, mm
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.dataset.kinds import open_kind
from pedrec.dataset.spec import parse_spec
from pedrec.skeleton import NUM_JOINTS

#: (image RGB, joints_2d (26, 2) px, joints valid (26,), bbox (4,) xywh) for one record.
Thumbnail = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]

_CHUNK = 100_000


@dataclass
class DatasetLabels:
    """Per-record statistics inputs of one dataset; (n,) float arrays are NaN where a label is absent."""

    name: str
    kind: str
    source: str
    b2d: np.ndarray  # (n,) px
    b3d: np.ndarray  # (n,) mm
    d: np.ndarray  # (n,) mm
    body_theta: np.ndarray  # (n,) deg
    body_phi: np.ndarray
    head_theta: np.ndarray
    head_phi: np.ndarray
    visible: np.ndarray  # (n, 26) bool, meaningful where visibility_supported
    visibility_supported: np.ndarray  # (n, 26) bool
    occluded: np.ndarray | None = None  # (n, 26) hidden by another object (None: not labelled separately)
    self_occluded: np.ndarray | None = None  # (n, 26) hidden by the person's own body
    out_of_frame: np.ndarray | None = None  # (n, 26) outside the image
    actions: np.ndarray | None = None  # (n,) str, '' = none
    body_height: np.ndarray | None = None  # (n,) mm
    box_h: np.ndarray | None = None  # (n,) px, the person box's height
    thumbnail: Callable[[int], Thumbnail] | None = None

    @property
    def n(self) -> int:
        return int(self.b2d.shape[0])

    def __post_init__(self) -> None:
        n = self.b2d.shape[0]
        for key in ("b3d", "d", "body_theta", "body_phi", "head_theta", "head_phi", "actions", "body_height",
                    "box_h"):
            value = getattr(self, key)
            if value is not None and value.shape != (n,):
                raise ValueError(f"{self.name}: {key} has shape {value.shape}, expected ({n},)")
        for key in ("visible", "visibility_supported", "occluded", "self_occluded", "out_of_frame"):
            value = getattr(self, key)
            if value is not None and value.shape != (n, NUM_JOINTS):
                raise ValueError(f"{self.name}: {key} has shape {value.shape}, expected ({n}, {NUM_JOINTS})")


# --- derived quantities -----------------------------------------------------------------------


def box_diagonal(bbox: np.ndarray) -> np.ndarray:
    """(n,) diagonal sqrt(w^2 + h^2) of (n, 4) xywh boxes."""
    b = np.asarray(bbox, dtype=np.float64).reshape(-1, 4)
    return np.hypot(b[:, 2], b[:, 3])


def joint_box_diagonal(joints_3d: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """(n,) diagonal of the axis-aligned box of the valid joints of (n, J, 3); NaN with < 2 valid joints."""
    j = np.asarray(joints_3d)
    v = np.asarray(valid, dtype=bool)
    out = np.full(j.shape[0], np.nan)
    for s in range(0, j.shape[0], _CHUNK):  # chunks keep the (chunk, J, 3) temporaries small
        jj = j[s : s + _CHUNK].astype(np.float64)
        vv = v[s : s + _CHUNK, :, None]
        lo = np.where(vv, jj, np.inf).min(axis=1)
        hi = np.where(vv, jj, -np.inf).max(axis=1)
        ok = vv[:, :, 0].sum(axis=1) >= 2
        with np.errstate(invalid="ignore"):
            out[s : s + _CHUNK] = np.where(ok, np.linalg.norm(hi - lo, axis=1), np.nan)
    return out


def camera_distance(position_mm: np.ndarray) -> np.ndarray:
    """(n,) Euclidean distance of (n, 3) camera-frame positions from the camera centre, mm."""
    return np.linalg.norm(np.asarray(position_mm, dtype=np.float64).reshape(-1, 3), axis=1)


# --- PedRec format ----------------------------------------------------------------------------


def from_pedrec(path: str | os.PathLike, name: str | None = None) -> DatasetLabels:
    """Labels of a PedRec dataset directory, read field by field (no image decode)."""
    from pedrec.dataset.reader import DatasetReader

    reader = DatasetReader(path)
    if len(reader) == 0:
        raise ValueError(f"{path}: the dataset has no records")

    def field(key: str) -> np.ndarray:
        return reader.read_field(key)

    supported = field("persons/joint_supported").astype(bool)
    in_frame = field("persons/joint_in_frame").astype(bool)
    occluded = field("persons/joint_occluded").astype(bool)
    self_occ = field("persons/joint_self_occluded").astype(bool)
    body = field("persons/body_orientation").astype(np.float64)
    head = field("persons/head_orientation").astype(np.float64)
    action_ids = field("persons/action").astype(np.int64)
    names = np.asarray(reader.actions + [""], dtype=object)
    action_idx = np.where((action_ids >= 0) & (action_ids < len(reader.actions)), action_ids, len(reader.actions))
    actions = names[action_idx].astype(str)
    unknown = (action_ids < 0) | (action_ids >= len(reader.actions))
    if unknown.any():  # ids without a name in the manifest keep their number
        actions = np.where(unknown, action_ids.astype(str), actions)

    def thumbnail(i: int) -> Thumbnail:
        r = reader.record(i)
        valid = r["persons/joint_supported"].astype(bool) & r["persons/joint_in_frame"].astype(bool)
        return reader.image(i), r["persons/joints_2d"].astype(np.float64), valid, r["persons/bbox"].astype(np.float64)

    return DatasetLabels(
        name=name or Path(path).resolve().name,
        kind="pedrec",
        source=str(path),
        b2d=box_diagonal(field("persons/bbox")),
        box_h=field("persons/bbox").astype(np.float64).reshape(-1, 4)[:, 3],
        b3d=joint_box_diagonal(field("persons/joints_3d"), supported),
        d=camera_distance(field("persons/env_position")),
        body_theta=body[:, 0],
        body_phi=body[:, 1],
        head_theta=head[:, 0],
        head_phi=head[:, 1],
        visible=in_frame & ~occluded & ~self_occ & supported,
        visibility_supported=supported,
        occluded=occluded & supported,
        self_occluded=self_occ & supported,
        out_of_frame=~in_frame & supported,
        actions=actions,
        body_height=field("persons/body_height").astype(np.float64),
        thumbnail=thumbnail,
    )


# --- Samples (real datasets) ------------------------------------------------------------------


def from_samples(samples: Sequence, name: str, kind: str, source: str) -> DatasetLabels:
    """Labels of any sequence of :class:`pedrec.dataset.sample.Sample` (one pass, labels only)."""
    n = len(samples)
    if n == 0:
        raise ValueError(f"{source}: the dataset has no samples")
    boxes = np.zeros((n, 4))
    joints_3d = np.zeros((n, NUM_JOINTS, 3), dtype=np.float32)
    valid_3d = np.zeros((n, NUM_JOINTS), dtype=bool)
    position = np.full((n, 3), np.nan)
    angles = np.full((n, 4), np.nan)  # body theta, body phi, head theta, head phi
    visible = np.zeros((n, NUM_JOINTS), dtype=bool)
    supported = np.zeros((n, NUM_JOINTS), dtype=bool)
    actions = np.empty(n, dtype=object)
    heights = np.full(n, np.nan)
    for i in range(n):
        s = samples[i]
        boxes[i] = s.bbox
        if s.has_3d:
            joints_3d[i] = s.joints_3d
            valid_3d[i] = s.joints_3d_valid
        if s.env_position is not None:
            position[i] = s.env_position
        flags = (s.has_body_theta, s.has_body_phi, s.has_head_theta, s.has_head_phi)
        values = (s.body_orientation[0], s.body_orientation[1], s.head_orientation[0], s.head_orientation[1])
        for k, (flag, value) in enumerate(zip(flags, values, strict=True)):
            if flag:
                angles[i, k] = value
        visible[i] = s.visibility
        supported[i] = s.visibility_supported
        actions[i] = s.action or ""
        if "body_height" in s.meta:
            heights[i] = float(s.meta["body_height"])

    def thumbnail(i: int) -> Thumbnail:
        s = samples[i]
        return s.load_image(), np.asarray(s.joints_2d, np.float64), np.asarray(s.joints_2d_valid, bool), s.bbox

    actions = actions.astype(str)
    return DatasetLabels(
        name=name,
        kind=kind,
        source=source,
        b2d=box_diagonal(boxes),
        box_h=boxes[:, 3].copy(),
        b3d=joint_box_diagonal(joints_3d, valid_3d),
        d=camera_distance(position),
        body_theta=angles[:, 0],
        body_phi=angles[:, 1],
        head_theta=angles[:, 2],
        head_phi=angles[:, 3],
        visible=visible & supported,
        visibility_supported=supported,
        occluded=supported & ~visible,
        actions=actions if np.any(actions != "") else None,
        body_height=heights if np.isfinite(heights).any() else None,
        thumbnail=thumbnail,
    )


def from_mebow_only(path: str | os.PathLike, name: str | None = None) -> DatasetLabels:
    """A MEBOW orientation JSON on its own: body phi per key, no boxes or joints."""
    from pedrec.dataset.mebow import load_mebow_orientations, mebow_phi

    phi = np.array(list(mebow_phi(load_mebow_orientations(path)).values()), dtype=np.float64)
    if phi.size == 0:
        raise ValueError(f"{path}: the MEBOW file has no labels")
    n = phi.size
    nan = np.full(n, np.nan)
    return DatasetLabels(
        name=name or Path(path).stem,
        kind="mebow",
        source=str(path),
        b2d=nan.copy(),
        b3d=nan.copy(),
        d=nan.copy(),
        body_theta=nan.copy(),
        body_phi=phi,
        head_theta=nan.copy(),
        head_phi=nan.copy(),
        visible=np.zeros((n, NUM_JOINTS), bool),
        visibility_supported=np.zeros((n, NUM_JOINTS), bool),
    )


# --- dispatch ---------------------------------------------------------------------------------


@dataclass
class OpenOptions:
    """How to open real datasets (the `simgen stats` options)."""

    coco_images: str | os.PathLike | None = None  # COCO/MEBOW image folder (default: the JSON's folder)
    mebow_coco: str | os.PathLike | None = None  # COCO keypoints JSON that a MEBOW file labels
    h36m_split: str = "train"  # for an H36M root folder: annotation_body3d/fps<F>/h36m_<split>.npz
    h36m_fps: int = 10
    h36m_subsample: int = 1
    tud_split: str = "test"


def open_labels(spec: str, options: OpenOptions | None = None) -> DatasetLabels:
    """Labels of one dataset spec, ``[NAME=][KIND:]PATH[:IMAGES][,key=value...]`` as `pedrec eval` reads it
    (:mod:`pedrec.dataset.spec`; KIND guessed when absent), opened through :mod:`pedrec.dataset.kinds`.

    The spec's own options win over `options`. pedrec: read from the shards directly. mebow: joined with its
    COCO annotations (``coco=`` or `options.mebow_coco`) when given, else orientation-only statistics.
    """
    opt = options or OpenOptions()
    s = parse_spec(spec)
    if s.kind == "pedrec":
        return from_pedrec(s.path, s.name)
    defaults: dict[str, dict[str, str]] = {
        "mebow": {"coco": str(opt.mebow_coco)} if opt.mebow_coco is not None else {},
        "h36m": {"split": opt.h36m_split, "fps": str(opt.h36m_fps), "subsample": str(opt.h36m_subsample)},
        "tud": {"split": opt.tud_split},
    }
    kind_options = {**defaults.get(s.kind, {}), **s.options}
    if s.kind == "mebow" and not kind_options.get("coco"):
        return from_mebow_only(s.path, s.name)
    images = s.images or (opt.coco_images if s.kind in ("coco", "mebow") else None)
    samples = open_kind(s.kind, s.path, images, kind_options)
    default_name = {"h36m": "h36m", "tud": f"tud_{kind_options.get('split')}"}.get(s.kind, s.path.stem)
    return from_samples(samples, s.name or default_name, s.kind, str(s.path))
