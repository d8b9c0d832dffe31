"""`simgen export coco`: a PedRec dataset as a COCO keypoints JSON (pycocotools-loadable) plus image files.

Every frame becomes a COCO image, every person-frame record an annotation with the 17 COCO keypoints
(PedRec joints 0-16) flagged v=2 visible, v=1 labelled but hidden (occluded or self-occluded), v=0 outside
the image or not labelled (then x = y = 0, as COCO does). The PedRec labels ride along as extra annotation
fields that pycocotools ignores: all 26 joints, camera-frame 3D joints, body/head orientation, the MEBOW
body angle, the full box, track, scene and action.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.atomic import atomic_dir, atomic_write, check_output_dir, check_output_file
from pedrec.dataset.reader import DatasetReader
from pedrec.geometry import phi_to_mebow
from pedrec.skeleton import COCO17_NAMES, COCO17_TO_PEDREC, JOINT_INDEX, JOINT_NAMES, LIMBS
from simgen.export.common import frame_locations, image_extension, open_reader

#: The COCO person skeleton (limbs between keypoints), by name; written 1-based as COCO does.
COCO_SKELETON_NAMES: tuple[tuple[str, str], ...] = (
    ("left_ankle", "left_knee"),
    ("left_knee", "left_hip"),
    ("right_ankle", "right_knee"),
    ("right_knee", "right_hip"),
    ("left_hip", "right_hip"),
    ("left_shoulder", "left_hip"),
    ("right_shoulder", "right_hip"),
    ("left_shoulder", "right_shoulder"),
    ("left_shoulder", "left_elbow"),
    ("right_shoulder", "right_elbow"),
    ("left_elbow", "left_wrist"),
    ("right_elbow", "right_wrist"),
    ("left_eye", "right_eye"),
    ("nose", "left_eye"),
    ("nose", "right_eye"),
    ("left_eye", "left_ear"),
    ("right_eye", "right_ear"),
    ("left_ear", "left_shoulder"),
    ("right_ear", "right_shoulder"),
)
CATEGORY_ID = 1
DEFAULT_JSON = Path("coco") / "person_keypoints.json"
DEFAULT_IMAGES = Path("coco") / "images"


@dataclass(frozen=True)
class CocoExportResult:
    json_path: Path
    images_dir: Path | None
    images: int
    annotations: int
    images_written: int


def keypoint_flags(
    in_frame: np.ndarray, occluded: np.ndarray, self_occluded: np.ndarray, supported: np.ndarray
) -> np.ndarray:
    """COCO visibility flags (..., J) int: 2 visible, 1 labelled but hidden, 0 outside the image / unlabelled."""
    labelled = np.asarray(in_frame, bool) & np.asarray(supported, bool)
    hidden = np.asarray(occluded, bool) | np.asarray(self_occluded, bool)
    return np.where(labelled, np.where(hidden, 1, 2), 0).astype(np.int64)


def coco_category() -> dict:
    """The one COCO category, 'person', with the 17 keypoint names and skeleton plus the PedRec-26 ones."""
    return {
        "id": CATEGORY_ID,
        "name": "person",
        "supercategory": "person",
        "keypoints": list(COCO17_NAMES),
        "skeleton": [[JOINT_INDEX[a] + 1, JOINT_INDEX[b] + 1] for a, b in COCO_SKELETON_NAMES],
        "pedrec_keypoints": list(JOINT_NAMES),
        "pedrec_skeleton": [[a + 1, b + 1] for a, b in LIMBS],
    }


def _round(a: np.ndarray, digits: int) -> list:
    return np.round(np.asarray(a, dtype=np.float64), digits).tolist()


def build_coco(reader: DatasetReader, file_names: list[str]) -> dict:
    """The COCO dictionary of a dataset; `file_names` names each global frame's image file."""
    width = reader.read_field("frames/width")
    height = reader.read_field("frames/height")
    scene = reader.read_field("frames/scene_id")
    frame_index = reader.read_field("frames/frame_index")
    if len(file_names) != len(width):
        raise ValueError(f"{reader.root}: {len(width)} frames but {len(file_names)} file names")
    images = [
        {
            "id": int(f) + 1,
            "file_name": file_names[f],
            "width": int(width[f]),
            "height": int(height[f]),
            "scene_id": int(scene[f]),
            "frame_index": int(frame_index[f]),
        }
        for f in range(len(width))
    ]

    p = {
        name: reader.read_field(f"persons/{name}")
        for name in (
            "frame",
            "track_id",
            "bbox",
            "bbox_full",
            "joints_2d",
            "joints_3d_cam",
            "joint_in_frame",
            "joint_occluded",
            "joint_self_occluded",
            "joint_supported",
            "body_orientation",
            "head_orientation",
            "action",
        )
    }
    flags = keypoint_flags(p["joint_in_frame"], p["joint_occluded"], p["joint_self_occluded"], p["joint_supported"])
    mebow = phi_to_mebow(p["body_orientation"][:, 1].astype(np.float64))
    coco_idx = list(COCO17_TO_PEDREC)
    annotations = []
    for i in range(len(p["frame"])):
        uv = p["joints_2d"][i].astype(np.float64)
        v = flags[i]
        kp = np.concatenate([np.where(v[coco_idx, None] > 0, uv[coco_idx], 0.0), v[coco_idx, None]], axis=1)
        box = p["bbox"][i].astype(np.float64)
        f = int(p["frame"][i])
        annotations.append(
            {
                "id": i + 1,
                "image_id": f + 1,
                "category_id": CATEGORY_ID,
                "iscrowd": 0,
                "keypoints": [round(float(x), 3) if k % 3 < 2 else int(x) for k, x in enumerate(kp.ravel())],
                "num_keypoints": int(np.count_nonzero(v[coco_idx])),
                "bbox": _round(box, 3),
                "area": round(float(box[2] * box[3]), 3),
                "bbox_full": _round(p["bbox_full"][i], 3),
                "pedrec_keypoints": [
                    [round(float(x), 3), round(float(y), 3), int(vv)] for (x, y), vv in zip(uv, v, strict=True)
                ],
                "joints_3d_cam": _round(p["joints_3d_cam"][i], 2),
                "body_orientation": _round(p["body_orientation"][i], 4),
                "head_orientation": _round(p["head_orientation"][i], 4),
                "mebow_orientation": round(float(mebow[i]), 4),
                "track_id": int(p["track_id"][i]),
                "scene_id": int(scene[f]),
                "action": reader.action_name(int(p["action"][i])),
            }
        )
    gen = reader.manifest.get("generator", {})
    return {
        "info": {
            "description": f"PedRec dataset {reader.root.name} exported by simgen export coco",
            "generator": gen,
            "schema_version": reader.manifest.get("schema_version"),
            "created": reader.manifest.get("created"),
        },
        "licenses": [],
        "images": images,
        "annotations": annotations,
        "categories": [coco_category()],
    }


def _file_names(reader: DatasetReader) -> list[str]:
    """Image file name per global frame, with the extension of the stored encoding."""
    names = []
    for shard, s in enumerate(reader.shards):
        for local in range(s.frames):
            try:
                ext = image_extension(reader.encoded_image(shard, local)[:8])
            except ValueError as exc:
                raise ValueError(f"{reader.root / s.name}: frame {local}: {exc}") from None
            names.append(f"{len(names):08d}{ext}")
    return names


def _write_images(reader: DatasetReader, images_dir: Path, file_names: list[str]) -> int:
    """Write every frame's encoded image (its stored PNG/JPEG bytes, unchanged) into `images_dir`."""
    locations = frame_locations(reader)
    written = 0
    for shard in range(len(reader.shards)):
        for g in np.flatnonzero(locations[:, 0] == shard):
            atomic_write(images_dir / file_names[g], reader.encoded_image(shard, int(locations[g, 1])))
            written += 1
    return written


def export_coco(
    root: str | os.PathLike,
    out: str | os.PathLike | None = None,
    images_dir: str | os.PathLike | None = None,
    write_images: bool = True,
) -> CocoExportResult:
    """Export the dataset at `root` as COCO keypoints JSON `out` (default ROOT/coco/person_keypoints.json).

    The frames' images are written unchanged (PNG or JPEG as stored) into `images_dir` (default
    ROOT/coco/images) unless `write_images` is False; file_name in the JSON is relative to that folder.
    """
    if out is not None:
        check_output_file(out, "COCO JSON")
    if images_dir is not None and write_images:
        check_output_dir(images_dir, "image folder")
    reader = open_reader(root)
    try:
        if reader.num_frames == 0:
            raise ValueError(f"{reader.root}: the dataset has no frames; nothing to export")
        out_path = check_output_file(out if out is not None else reader.root / DEFAULT_JSON, "COCO JSON")
        img_dir = Path(images_dir) if images_dir is not None else reader.root / DEFAULT_IMAGES
        names = _file_names(reader)
        coco = build_coco(reader, names)
        written = 0
        if write_images:
            with atomic_dir(img_dir) as work:  # the image folder appears only once every image is written
                written = _write_images(reader, work, names)
    finally:
        reader.close()
    out_path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write(out_path, json.dumps(coco, separators=(",", ":")) + "\n")
    return CocoExportResult(
        out_path, img_dir if write_images else None, len(coco["images"]), len(coco["annotations"]), written
    )
