"""Person boxes files for `pedrec predict`: reading and checking them, and matching them to input images.

Formats (one JSON file):

- COCO detection results: a list of ``{"image_id", "bbox": [x, y, w, h], "score"?, "category_id"?}``; the image
  id matches an input file by file name, stem or the stem's integer value (``000000000785.jpg`` is image 785);
  for a video it is the frame index.
- A COCO dataset file (``images`` + ``annotations``): the labelled boxes, matched by ``file_name``.
- A persons.json list (``image``, ``bbox``, optional ``id``), as in shared/data/real_persons. A box's ``id`` (also
  accepted in the other list format) goes with its prediction (`pedrec predict --by-id`).

Every value is checked on load: boxes are 4 finite numbers (x, y, w, h) with w, h > 0, scores finite numbers,
image names non-empty strings or integer ids; an error names the file, the entry and the field. Torch-free.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

from pedrec.errors import InputError, describe

PERSON_CATEGORY = 1
#: Largest coordinate or size accepted in a box (px): beyond it no image holds the box.
MAX_BOX_PX = 1e6


class BoxTable:
    """Person boxes per image key (file name, path, stem, integer image id or frame index)."""

    def __init__(self, boxes: dict[str, list[list[float]]], source: str = "",
                 ids: dict[str, list[str | None]] | None = None) -> None:
        self.boxes = boxes
        self.source = source
        self.ids = ids or {}  # per key, parallel to boxes[key]: each box's id (None without one)

    def lookup(self, *names: str) -> list[list[float]] | None:
        for name in names:
            if name in self.boxes:
                return self.boxes[name]
        return None

    @staticmethod
    def names_of(path: Path, root: Path | None = None) -> list[str]:
        """The keys an image file is known by: name, stem, path, path below `root`, the stem's integer."""
        names = [path.name, path.stem, str(path)]
        if root is not None:
            names.append(path.relative_to(root).as_posix() if path.is_relative_to(root) else path.name)
        if path.stem.isdigit():
            names.append(str(int(path.stem)))
        return names

    def for_file(self, path: Path, root: Path | None = None) -> list[list[float]]:
        """Boxes of an image file; an image the table does not know has no persons."""
        return self.lookup(*self.names_of(path, root)) or []

    def ids_for_file(self, path: Path, root: Path | None = None) -> list[str | None]:
        """The ids of :meth:`for_file`'s boxes, in order (None where a box has none)."""
        for name in self.names_of(path, root):
            if name in self.boxes:
                return self.ids.get(name, [None] * len(self.boxes[name]))
        return []

    def check_matches(self, files: list[Path], root: Path | None, video: bool = False) -> None:
        """Raise InputError when the table holds no boxes, or names none of the inputs (`files`; for a video its
        frame indices), naming the first image name it holds."""
        if not self.boxes:
            raise InputError(f"{self.source}: holds no person boxes", path=self.source)
        if video:
            if not any(k.isdigit() for k in self.boxes):
                first = next(iter(self.boxes))
                raise InputError(f"{self.source}: matches no frame of the video (video frames are matched by an "
                                 f"integer image_id; its first image name is {first!r})", path=self.source)
            return
        if not any(self.lookup(*self.names_of(f, root)) is not None for f in files):
            first = next(iter(self.boxes))
            where = f"the {len(files)} input image{'s' if len(files) != 1 else ''}"
            raise InputError(f"{self.source}: matches none of {where} (its first image name is {first!r})",
                             path=self.source)


def _number(value: Any, file: Path, where: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{file}: {where}: {what} must be a finite number (got {describe(value)})", path=file)
    return float(value)


def check_box(values: Any, file: Path | str, where: str) -> list[float]:
    """[x, y, w, h] or [x, y, w, h, score] as floats; InputError naming `file`, `where` and the bad value."""
    file = Path(file)
    if not isinstance(values, (list, tuple)) or len(values) not in (4, 5):
        raise InputError(f"{file}: {where}: bbox must be [x, y, w, h] or [x, y, w, h, score] "
                         f"(got {describe(values, 60)})", path=file)
    names = ("x", "y", "width", "height", "score")
    box = [_number(v, file, where, f"bbox {names[i]}") for i, v in enumerate(values)]
    for i in (2, 3):
        if not box[i] > 0:
            raise InputError(f"{file}: {where}: bbox {names[i]} must be > 0 (got {values[i]!r})", path=file)
    if any(abs(v) > MAX_BOX_PX for v in box[:4]):
        raise InputError(f"{file}: {where}: bbox {values!r} lies outside any image (beyond {MAX_BOX_PX:g} px)",
                         path=file)
    return box


def _image_key(value: Any, file: Path, where: str, field: str) -> str:
    if isinstance(value, str) and value.strip():
        return value
    if isinstance(value, int) and not isinstance(value, bool):
        return str(value)
    raise InputError(f"{file}: {where}: {field} must be an image name or an integer id (got {describe(value)})",
                     path=file)


def _person_id(value: Any, file: Path, where: str) -> str:
    if (isinstance(value, str) and value.strip()) or (isinstance(value, int) and not isinstance(value, bool)):
        return str(value)
    raise InputError(f"{file}: {where}: id must be a non-empty string or an integer (got {describe(value)})", path=file)


def _is_person(entry: dict, file: Path, where: str) -> bool:
    cat = entry.get("category_id", PERSON_CATEGORY)
    if isinstance(cat, bool) or not isinstance(cat, int):
        raise InputError(f"{file}: {where}: category_id must be an integer (got {describe(cat)})", path=file)
    crowd = entry.get("iscrowd", 0)
    if crowd not in (0, 1, True, False):
        raise InputError(f"{file}: {where}: iscrowd must be 0 or 1 (got {describe(crowd)})", path=file)
    return cat == PERSON_CATEGORY and not crowd


def _read_json(path: Path) -> Any:
    if path.is_dir():
        raise InputError(f"{path}: is a directory, expected a boxes JSON file", path=path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: boxes file not found")
    try:
        return json.loads(path.read_bytes())
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})", path=path) from None
    except ValueError:
        raise InputError(f"{path}: not valid JSON (not UTF-8 text)", path=path) from None


def _from_coco(data: dict, path: Path, table: dict[str, list[list[float]]]) -> None:
    images, annotations = data.get("images"), data["annotations"]
    if images is None:
        raise InputError(f"{path}: a COCO file needs 'images' to match boxes to files", path=path)
    if not isinstance(images, list):
        raise InputError(f"{path}: images must be a list (got {describe(images)})", path=path)
    if not isinstance(annotations, list):
        raise InputError(f"{path}: annotations must be a list (got {describe(annotations)})", path=path)
    names: dict[Any, str] = {}
    for i, im in enumerate(images):
        where = f"images[{i}]"
        if not isinstance(im, dict):
            raise InputError(f"{path}: {where} must be an object (got {describe(im)})", path=path)
        for key in ("id", "file_name"):
            if key not in im:
                raise InputError(f"{path}: {where} has no field {key!r}", path=path)
        image_id = im["id"]
        if isinstance(image_id, bool) or not isinstance(image_id, (int, str)):
            raise InputError(f"{path}: {where}: id must be an integer (got {describe(image_id)})", path=path)
        names[image_id] = _image_key(im["file_name"], path, where, "file_name")
    for i, ann in enumerate(annotations):
        where = f"annotations[{i}]"
        if not isinstance(ann, dict):
            raise InputError(f"{path}: {where} must be an object (got {describe(ann)})", path=path)
        if not _is_person(ann, path, where):
            continue
        for key in ("bbox", "image_id"):
            if key not in ann:
                raise InputError(f"{path}: {where} has no field {key!r}", path=path)
        image_id = ann["image_id"]
        if isinstance(image_id, (list, dict)) or image_id not in names:
            raise InputError(f"{path}: {where}: image_id {image_id!r} is not in 'images'", path=path)
        table.setdefault(names[image_id], []).append(check_box(ann["bbox"], path, where)[:4])


def _from_list(data: list, path: Path, table: dict[str, list[list[float]]],
               ids: dict[str, list[str | None]]) -> None:
    seen: set[str] = set()
    for i, entry in enumerate(data):
        where = f"entry {i}"
        if not isinstance(entry, dict):
            raise InputError(f"{path}: {where} must be an object with 'bbox' (got {describe(entry)})", path=path)
        if "bbox" not in entry:
            raise InputError(f"{path}: {where} has no field 'bbox'", path=path)
        if not _is_person(entry, path, where):
            continue
        box = check_box(entry["bbox"], path, where)
        if "score" in entry:
            box = box[:4] + [_number(entry["score"], path, where, "score")]
        if "image_id" in entry:
            key = _image_key(entry["image_id"], path, where, "image_id")
        elif "image" in entry:
            key = _image_key(entry["image"], path, where, "image")  # also findable by file name alone (below)
        else:
            raise InputError(f"{path}: {where} needs 'image_id' (COCO results) or 'image' (persons.json)", path=path)
        pid = None
        if "id" in entry:
            pid = _person_id(entry["id"], path, where)
            if pid in seen:
                raise InputError(f"{path}: {where}: id {pid!r} is given twice", path=path)
            seen.add(pid)
        names = [key] + ([Path(key).name] if "image" in entry and Path(key).name != key else [])
        for name in names:
            table.setdefault(name, []).append(box)
            ids.setdefault(name, []).append(pid)


def load_boxes(path: str | os.PathLike) -> BoxTable:
    """Read and check a boxes file in one of the formats of the module doc."""
    path = Path(path)
    data = _read_json(path)
    table: dict[str, list[list[float]]] = {}
    ids: dict[str, list[str | None]] = {}
    if isinstance(data, dict) and "annotations" in data:
        _from_coco(data, path, table)
    elif isinstance(data, list):
        _from_list(data, path, table, ids)
    else:
        raise InputError(f"{path}: expected a list of detections/persons or a COCO file with 'annotations' "
                         f"(got {describe(data)})", path=path)
    return BoxTable(table, str(path), ids)


__all__ = ["BoxTable", "MAX_BOX_PX", "check_box", "load_boxes"]
