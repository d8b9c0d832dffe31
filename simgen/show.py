"""`simgen show`: one dataset frame drawn with every person's labels, for looking at what a dataset holds.

Drawn per person: the skeleton limbs and joints in :mod:`pedrec.skeleton` colours (visible joints filled, hidden
ones hollow and dimmed; limbs with a hidden end dimmed), the visible box (solid) and the full box (dashed), the
body orientation arrow from the hip centre and the head orientation arrow from the head centre, and
"track action" text. The arrows are 3D: a segment along the camera-frame direction, projected through K.
"""

from __future__ import annotations

import colorsys
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_write, check_output_file
from pedrec.dataset.imageio import encode_image
from pedrec.dataset.reader import DatasetReader
from pedrec.geometry import project
from pedrec.skeleton import JOINT_COLORS, JOINT_INDEX, LIMB_COLORS, LIMBS, ROOT_JOINT
from simgen.export.common import open_reader

BODY_ARROW_MM = 600.0
HEAD_ARROW_MM = 350.0
BODY_ARROW_COLOR = (255, 230, 0)  # RGB yellow
HEAD_ARROW_COLOR = (255, 0, 255)  # RGB magenta
_SHIFT = 4  # cv2 sub-pixel bits
_NEAR_MM = 10.0
_MAX_PX = 1e5


@dataclass(frozen=True)
class PersonLabels:
    """The labels `simgen show` draws for one person (arrays in the dataset's conventions)."""

    track_id: int
    action: str
    bbox: np.ndarray  # (4,) visible box x, y, w, h px
    bbox_full: np.ndarray  # (4,)
    joints_2d: np.ndarray  # (26, 2) px
    joints_3d_cam: np.ndarray  # (26, 3) mm
    visible: np.ndarray  # (26,) bool
    supported: np.ndarray  # (26,) bool
    body_dir: np.ndarray  # (3,) camera frame
    head_dir: np.ndarray  # (3,)


def track_color(track_id: int) -> tuple[int, int, int]:
    """A bright RGB colour per track id (golden-ratio hue steps, deterministic)."""
    r, g, b = colorsys.hsv_to_rgb((0.13 + 0.618034 * track_id) % 1.0, 0.55, 1.0)
    return int(r * 255), int(g * 255), int(b * 255)


def frame_records(reader: DatasetReader, index: int) -> list[int]:
    """Global indices of every record in the frame that record `index` belongs to (in record order)."""
    n = len(reader)
    if not -n <= index < n:
        raise ValueError(f"record index {index} out of range: {reader.root} has {n} records (0..{n - 1})")
    shard, local = reader.locate(index)
    offset = sum(s.records for s in reader.shards[:shard])
    frames = reader.shard_field(shard, "persons/frame")
    return [offset + int(i) for i in np.flatnonzero(frames == frames[local])]


def person_labels(reader: DatasetReader, index: int) -> PersonLabels:
    r = reader.record(index)
    visible = (
        r["persons/joint_in_frame"]
        & ~r["persons/joint_occluded"]
        & ~r["persons/joint_self_occluded"]
        & r["persons/joint_supported"]
    )
    return PersonLabels(
        track_id=int(r["persons/track_id"]),
        action=reader.action_name(int(r["persons/action"])),
        bbox=r["persons/bbox"].astype(np.float64),
        bbox_full=r["persons/bbox_full"].astype(np.float64),
        joints_2d=r["persons/joints_2d"].astype(np.float64),
        joints_3d_cam=r["persons/joints_3d_cam"].astype(float),
        visible=visible.astype(bool),
        supported=r["persons/joint_supported"].astype(bool),
        body_dir=r["persons/body_dir"].astype(np.float64),
        head_dir=r["persons/head_dir"].astype(np.float64),
    )


def arrow_pixels(origin_mm: np.ndarray, direction: np.ndarray, length_mm: float, K: np.ndarray) -> np.ndarray | None:
    """(2, 2) pixels of the 3D segment origin -> origin + length * direction (camera frame) projected through K.

    The segment is cut where it would pass behind the camera; None when its origin is behind the camera.
    """
    o = np.asarray(origin_mm, float)
    d = np.asarray(direction, float)
    d = d / max(np.linalg.norm(d), 1e-12)
    if o[2] <= _NEAR_MM:
        return None
    end = o + length_mm * d
    if end[2] < _NEAR_MM:  # shorten to stay in front of the camera
        end = o + (o[2] - _NEAR_MM) / (-d[2]) * d
    return project(np.stack([o, end]), K)


def _pt(uv: np.ndarray, scale: float) -> tuple[int, int]:
    """Corner-origin pixel coordinates -> cv2 fixed-point coordinates (cv2 puts pixel centres on integers)."""
    return int(round((uv[0] * scale - 0.5) * (1 << _SHIFT))), int(round((uv[1] * scale - 0.5) * (1 << _SHIFT)))


def _drawable(*uvs: np.ndarray) -> bool:
    """Finite and within cv2's fixed-point range (joints near or behind the camera project far away)."""
    return all(np.all(np.isfinite(uv)) and np.all(np.abs(uv) < _MAX_PX) for uv in uvs)


def _dim(color: tuple[int, int, int], f: float = 0.45) -> tuple[int, int, int]:
    return tuple(int(c * f) for c in color)


def _dashed_rect(
    img: np.ndarray, box: np.ndarray, scale: float, color: tuple[int, int, int], thickness: int, dash_px: float
) -> None:
    import cv2

    # Clip to just outside the canvas: sides beyond it stay invisible, and no dashes are spent off-image.
    margin = (thickness + 2) / scale
    hi = np.array([img.shape[1], img.shape[0]]) / scale + margin
    x0, y0 = np.clip(box[:2], -margin, hi)
    x1, y1 = np.clip(box[:2] + box[2:], -margin, hi)
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]])
    for a, b in zip(corners[:-1], corners[1:], strict=True):
        length = np.linalg.norm(b - a) * scale
        n = max(1, int(length / dash_px))
        for k in range(0, n, 2):
            p0 = a + (b - a) * k / n
            p1 = a + (b - a) * min(k + 1, n) / n
            cv2.line(img, _pt(p0, scale), _pt(p1, scale), color, thickness, cv2.LINE_AA, _SHIFT)


def draw_persons(image: np.ndarray, persons: list[PersonLabels], K: np.ndarray, scale: float = 1.0) -> np.ndarray:
    """A copy of the RGB frame `image` resized by `scale` with every person's labels drawn on it."""
    import cv2

    if scale <= 0:
        raise ValueError(f"scale must be > 0, got {scale}")
    h, w = image.shape[:2]
    size = (int(round(w * scale)), int(round(h * scale)))
    interp = cv2.INTER_NEAREST if scale >= 1 else cv2.INTER_AREA
    img = np.ascontiguousarray(cv2.resize(image, size, interpolation=interp) if scale != 1 else image.copy())
    max_thick = max(1, int(round(min(size) / 240)))
    aa = cv2.LINE_AA
    # Far persons first so that near ones are drawn over them; all texts last, on top of every drawing.
    persons = sorted(persons, key=lambda p: -float(p.joints_3d_cam[ROOT_JOINT, 2]))
    for p in persons:
        color = track_color(p.track_id)
        # Line widths follow the person's size in the output, so small persons stay visible under the drawing.
        person_px = float(p.bbox_full[3]) * scale if np.isfinite(p.bbox_full[3]) else float(min(size))
        thick = int(np.clip(round(person_px / 70), 1, max_thick))
        radius = (thick + 1) << _SHIFT
        x, y, bw, bh = p.bbox
        cv2.rectangle(img, _pt((x, y), scale), _pt((x + bw, y + bh), scale), color, thick, aa, _SHIFT)
        if np.all(np.isfinite(p.bbox_full)):  # clipped to the canvas when drawn
            _dashed_rect(img, p.bbox_full, scale, color, thick, dash_px=4.0 + 3.0 * thick)
        for (a, b), c in zip(LIMBS, LIMB_COLORS, strict=True):
            if not (p.supported[a] and p.supported[b] and _drawable(p.joints_2d[a], p.joints_2d[b])):
                continue
            both = p.visible[a] and p.visible[b]
            cv2.line(
                img,
                _pt(p.joints_2d[a], scale),
                _pt(p.joints_2d[b], scale),
                c if both else _dim(c),
                thick if both else max(1, thick // 2),
                aa,
                _SHIFT,
            )
        for j, c in enumerate(JOINT_COLORS):
            if not (p.supported[j] and _drawable(p.joints_2d[j])):
                continue
            if p.visible[j]:
                cv2.circle(img, _pt(p.joints_2d[j], scale), radius, c, -1, aa, _SHIFT)
            else:
                cv2.circle(img, _pt(p.joints_2d[j], scale), radius, _dim(c, 0.7), 1, aa, _SHIFT)
        head = p.joints_3d_cam[[JOINT_INDEX["head_lower"], JOINT_INDEX["head_upper"]]].mean(axis=0)
        for origin, d, length, c in (
            (p.joints_3d_cam[ROOT_JOINT], p.body_dir, BODY_ARROW_MM, BODY_ARROW_COLOR),
            (head, p.head_dir, HEAD_ARROW_MM, HEAD_ARROW_COLOR),
        ):
            seg = arrow_pixels(origin, d, length, K)
            if seg is not None and _drawable(seg):
                cv2.arrowedLine(img, _pt(seg[0], scale), _pt(seg[1], scale), c, thick + 1, aa, _SHIFT, 0.25)
    font_scale = float(np.clip(min(size) / 900, 0.3, 0.7))
    placed: list[tuple[int, int, int, int]] = []
    for p in persons:
        text = f"{p.track_id} {p.action}"
        (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, font_scale, 1)
        x, y = int(p.bbox[0] * scale), int(p.bbox[1] * scale) - 3
        # Stack labels upwards instead of writing them over each other.
        while y - th >= 0 and any(
            x < bx + bw and bx < x + tw and y - th < by + bh and by < y + base for bx, by, bw, bh in placed
        ):
            y -= th + base + 1
        y = max(y, th + 1)
        placed.append((x, y - th, tw, th + base))
        cv2.rectangle(img, (x - 1, y - th - 1), (x + tw + 1, y + base - 1), (0, 0, 0), -1)
        cv2.putText(img, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, font_scale, track_color(p.track_id), 1, aa)
    return img


def render_record_frame(reader: DatasetReader, index: int, scale: float = 1.0) -> np.ndarray:
    """The frame of record `index` with all its persons' labels drawn (RGB, size x `scale`)."""
    indices = frame_records(reader, index)
    image = reader.image(index)
    K = reader.record(index)["frames/K"]
    return draw_persons(image, [person_labels(reader, i) for i in indices], K, scale)


def show(root: str | os.PathLike, index: int, out: str | os.PathLike, scale: float = 1.0) -> Path:
    """Draw the frame of record `index` of the dataset at `root` and write it as PNG `out` (atomically)."""
    out = check_output_file(out, "image")
    reader = open_reader(root)
    try:
        img = render_record_frame(reader, index, scale)
    finally:
        reader.close()
    fmt = "jpg" if out.suffix.lower() in (".jpg", ".jpeg") else "png"
    atomic_write(out, encode_image(img, fmt))
    return out
