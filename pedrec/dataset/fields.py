"""The one table of PedRec dataset fields: name, dtype, shape, unit, frame and meaning.

The shard writer, the reader, the validator and docs/dataset_format.md all follow this table.
Shapes use the symbols F (frames in the shard) and N (person-frame records in the shard).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pedrec.skeleton import NUM_JOINTS

SCHEMA_VERSION = "1.0"
J = NUM_JOINTS


@dataclass(frozen=True)
class FieldSpec:
    name: str  # HDF5 path inside the shard, e.g. "persons/bbox"
    dtype: str  # numpy dtype name, "bytes" for variable-length encoded uint8, or "str" for UTF-8 text
    shape: tuple[str | int, ...]  # leading symbol F or N, then fixed sizes
    unit: str
    frame: str
    doc: str
    required: bool = True

    @property
    def group(self) -> str:
        return self.name.split("/", 1)[0]

    @property
    def np_dtype(self) -> np.dtype | None:
        return None if self.dtype in ("bytes", "str") else np.dtype(self.dtype)

    def fixed_shape(self) -> tuple[int, ...]:
        """The per-row shape (everything after the F/N axis)."""
        return tuple(int(s) for s in self.shape[1:])


FIELDS: tuple[FieldSpec, ...] = (
    # --- frames -------------------------------------------------------------------------------
    FieldSpec("frames/image", "bytes", ("F",), "-", "-", "encoded PNG or JPEG image, RGB"),
    FieldSpec("frames/width", "int32", ("F",), "px", "-", "image width"),
    FieldSpec("frames/height", "int32", ("F",), "px", "-", "image height"),
    FieldSpec("frames/K", "float64", ("F", 3, 3), "px", "pixel (corner origin)", "pinhole intrinsics"),
    FieldSpec(
        "frames/cam_to_world",
        "float64",
        ("F", 4, 4),
        "mm",
        "camera (x right, y up, z forward) -> world (z up)",
        "camera pose; translation in mm",
    ),
    FieldSpec("frames/scene_id", "int32", ("F",), "-", "-", "scene (episode) id, unique within the dataset"),
    FieldSpec("frames/frame_index", "int32", ("F",), "-", "-", "frame number within the scene"),
    FieldSpec(
        "frames/depth",
        "bytes",
        ("F",),
        "mm",
        "camera",
        "optional: 16-bit PNG of depth along the camera axis, mm (0 = background)",
        required=False,
    ),
    FieldSpec(
        "frames/segmentation",
        "bytes",
        ("F",),
        "-",
        "-",
        "optional: 16-bit PNG of per-pixel person track_id + 1 (0 = not a person)",
        required=False,
    ),
    FieldSpec(
        "frames/background",
        "str",
        ("F",),
        "-",
        "-",
        "optional: the photo behind/under the people, path relative to its photo set (empty: none)",
        required=False,
    ),
    # --- persons ------------------------------------------------------------------------------
    FieldSpec("persons/frame", "int64", ("N",), "-", "-", "index into this shard's frames"),
    FieldSpec("persons/track_id", "int32", ("N",), "-", "-", "person id, constant over a scene"),
    FieldSpec("persons/bbox", "float32", ("N", 4), "px", "pixel", "visible box x, y, w, h (from segmentation)"),
    FieldSpec(
        "persons/bbox_full", "float32", ("N", 4), "px", "pixel", "box of the whole projected body incl. occluded parts"
    ),
    FieldSpec("persons/joints_2d", "float32", ("N", J, 2), "px", "pixel", "projected joints (PedRec-26)"),
    FieldSpec("persons/joints_3d_cam", "float32", ("N", J, 3), "mm", "camera", "joints in the camera frame"),
    FieldSpec(
        "persons/joints_3d", "float32", ("N", J, 3), "mm", "camera axes, hip-relative", "joints minus hip_center"
    ),
    FieldSpec("persons/joint_in_frame", "bool", ("N", J), "-", "-", "joint projects inside the image"),
    FieldSpec("persons/joint_occluded", "bool", ("N", J), "-", "-", "joint hidden by another object"),
    FieldSpec("persons/joint_self_occluded", "bool", ("N", J), "-", "-", "joint hidden by the person's own body"),
    FieldSpec("persons/joint_supported", "bool", ("N", J), "-", "-", "the generator labels this joint"),
    FieldSpec("persons/body_dir", "float32", ("N", 3), "unit", "camera", "body forward direction"),
    FieldSpec("persons/head_dir", "float32", ("N", 3), "unit", "camera", "head (face) forward direction"),
    FieldSpec("persons/body_orientation", "float32", ("N", 2), "deg", "camera", "theta, phi of body_dir"),
    FieldSpec("persons/head_orientation", "float32", ("N", 2), "deg", "camera", "theta, phi of head_dir"),
    FieldSpec("persons/env_position", "float32", ("N", 3), "mm", "camera", "hip_center position"),
    FieldSpec("persons/action", "int16", ("N",), "-", "-", "action id; names in manifest['actions']"),
    FieldSpec("persons/body_id", "int32", ("N",), "-", "-", "body (shape) id"),
    FieldSpec("persons/appearance_id", "int32", ("N",), "-", "-", "appearance (clothing/texture) id"),
    FieldSpec("persons/body_height", "float32", ("N",), "mm", "-", "standing height of the body"),
)

FIELD_BY_NAME: dict[str, FieldSpec] = {f.name: f for f in FIELDS}
FRAME_FIELDS: tuple[FieldSpec, ...] = tuple(f for f in FIELDS if f.group == "frames")
PERSON_FIELDS: tuple[FieldSpec, ...] = tuple(f for f in FIELDS if f.group == "persons")


def field_spec(name: str) -> FieldSpec:
    """The spec of a dataset field; KeyError names the unknown field."""
    try:
        return FIELD_BY_NAME[name]
    except KeyError:
        raise KeyError(f"unknown dataset field {name!r}") from None


def markdown_table() -> str:
    """The field table as Markdown (docs/dataset_format.md embeds it; a test keeps them in sync)."""
    rows = ["| field | dtype | shape | unit | frame | meaning |", "|---|---|---|---|---|---|"]
    for f in FIELDS:
        shape = "(" + ",".join(str(s) for s in f.shape) + ")"
        dtype = {"bytes": "vlen uint8", "str": "vlen utf-8"}.get(f.dtype, f.dtype)
        rows.append(f"| `{f.name}` | {dtype} | {shape} | {f.unit} | {f.frame} | {f.doc} |")
    return "\n".join(rows)
