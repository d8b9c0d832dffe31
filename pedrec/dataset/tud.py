"""TUD Multiview Pedestrians (Andriluka et al., CVPR 2010) with continuous orientation -> :class:`Sample`.

Boxes come from the ``.al`` annotation lists (XML: ``annotationlist/annotation/{image/name, annorect/
{x1,y1,x2,y2, silhouette/id}}``); the continuous body orientation comes from the CSV re-annotation
(header line, then ``<split>_<image stem>[.png],<degrees>`` with one row per person, in the order of
the image's ``annorect`` entries; ``val`` means the ``validate`` folder). Degrees enter through
:func:`pedrec.geometry.tud_to_phi`. Labels: box and body phi only.

Every person of a multi-person image gets its own row; the reference loader reset its per-image
person counter inside the loop and gave everyone the first person's angle.
"""

from __future__ import annotations

import csv
import io
import math
import re
import xml.etree.ElementTree as ET
from collections import defaultdict
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from pedrec.dataset.coco import UNLABELLED_THETA
from pedrec.dataset.files import ImageFile, require_dir, require_file
from pedrec.dataset.sample import Sample, SampleList
from pedrec.geometry import tud_to_phi

SPLIT_FILES: dict[str, tuple[str, ...]] = {
    "train": tuple(f"viewpoints_train{i}.al" for i in range(1, 9)),
    "validate": ("viewpoints_validate.al",),
    "test": ("viewpoints_test.al",),
}
DEFAULT_CSV = "finalMeanAnnotationTUD.csv"
_SPLIT_ALIAS = {"val": "validate", "validation": "validate"}
_TRAIN_BIN = re.compile(r"train(\d)\.al$")


def _image_key(name: str) -> tuple[str, str]:
    """(split folder, image stem) of an image path such as ``test/00012.png``."""
    p = Path(name.replace("\\", "/"))
    return _SPLIT_ALIAS.get(p.parent.name, p.parent.name), p.stem


def read_annotation_list(path: str | Path) -> list[dict]:
    """Parse one ``.al`` file -> [{"image": name, "boxes": [(x1, y1, x2, y2, bin | None), ...]}, ...]."""
    p = require_file(path, "TUD annotation list")
    try:
        root = ET.parse(p).getroot()
    except ET.ParseError as e:
        raise ValueError(f"{p}: not valid XML ({e})") from None
    file_bin = _TRAIN_BIN.search(p.name)
    out = []
    for i, ann in enumerate(root.iter("annotation")):
        name = ann.findtext("image/name")
        if not name:
            raise ValueError(f"{p}: annotation {i} has no field 'image/name'")
        boxes = []
        for j, rect in enumerate(ann.findall("annorect")):
            coords = []
            for tag in ("x1", "y1", "x2", "y2"):
                text = rect.findtext(tag)
                if text is None:
                    raise ValueError(f"{p}: annotation {i} ({name}) annorect {j} has no field {tag!r}")
                try:
                    coords.append(float(text))
                except ValueError:
                    raise ValueError(f"{p}: annotation {i} ({name}) annorect {j} field {tag!r} = {text!r}") from None
            sil = rect.findtext("silhouette/id")
            bin_ = int(sil) if sil is not None and sil.strip().lstrip("-").isdigit() else None
            if bin_ is None and file_bin is not None:
                bin_ = int(file_bin.group(1))
            boxes.append((*coords, bin_))
        out.append({"image": name.strip(), "boxes": boxes})
    return out


def read_orientation_csv(path: str | Path) -> dict[tuple[str, str], list[float]]:
    """Parse the continuous-orientation CSV -> {(split, stem): [degrees per person, in order]}."""
    p = require_file(path, "TUD orientation CSV")
    out: dict[tuple[str, str], list[float]] = defaultdict(list)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError as e:
        raise ValueError(f"{p}: not a CSV text file (not UTF-8 at byte {e.start})") from None
    try:
        rows = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as e:
        raise ValueError(f"{p}: not valid CSV ({e})") from None
    for line_no, row in enumerate(rows, start=1):
        if not row or not row[0].strip():
            continue
        if len(row) < 2:
            raise ValueError(f"{p}: line {line_no} has no orientation column")
        try:
            deg = float(row[1])
        except ValueError:
            if line_no == 1:
                continue  # header
            raise ValueError(f"{p}: line {line_no}: orientation {row[1]!r} is not a number") from None
        if not math.isfinite(deg):
            raise ValueError(f"{p}: line {line_no}: orientation {row[1]!r} is not a finite number")
        name = row[0].strip()
        split, sep, stem = name.partition("_")
        if not sep:
            raise ValueError(f"{p}: line {line_no}: image {name!r} is not '<split>_<image>'")
        out[(_SPLIT_ALIAS.get(split, split), Path(stem).stem)].append(deg)
    return dict(out)


class TudMultiview(SampleList):
    """TUD multiview pedestrians of one split, one :class:`Sample` per annotated person.

    Args:
        root: the ``cvpr10_multiview_pedestrians`` folder (``train/``, ``validate/``, ``test/``, ``*.al``).
        split: "train", "validate" or "test".
        orientation_csv: the continuous re-annotation (default ``<root>/finalMeanAnnotationTUD.csv``).
        annotation_files: override the ``.al`` files of the split.
        require_orientation: raise if a person has no continuous label (else it is kept without phi).
    """

    def __init__(
        self,
        root: str | Path,
        split: str = "test",
        *,
        orientation_csv: str | Path | None = None,
        annotation_files: Sequence[str | Path] | None = None,
        require_orientation: bool = True,
        dataset_name: str = "tud",
    ) -> None:
        self.root = require_dir(root, "TUD dataset folder")
        split = _SPLIT_ALIAS.get(split, split)
        if split not in SPLIT_FILES and annotation_files is None:
            raise ValueError(f"unknown TUD split {split!r}; expected one of {', '.join(SPLIT_FILES)}")
        self.split = split
        self.dataset_name = dataset_name
        files = [Path(f) for f in annotation_files] if annotation_files else [self.root / f for f in SPLIT_FILES[split]]
        csv_path = Path(orientation_csv) if orientation_csv is not None else self.root / DEFAULT_CSV
        degrees = read_orientation_csv(csv_path)

        # Persons of one image may be spread over several .al files (train: one per viewpoint bin);
        # gather them in file order first, then pair them with that image's CSV rows in order.
        per_image: dict[str, list[tuple]] = {}
        for f in files:
            for ann in read_annotation_list(f):
                per_image.setdefault(ann["image"], []).extend(ann["boxes"])

        images, boxes, bins, phis = [], [], [], []
        for name, rects in per_image.items():
            rows = degrees.get(_image_key(name), [])
            if rows and len(rows) != len(rects):
                raise ValueError(
                    f"{csv_path}: image {name!r} has {len(rows)} orientation rows "
                    f"but {len(rects)} boxes in the .al files"
                )
            if not rows and require_orientation:
                raise ValueError(
                    f"{csv_path}: no orientation row for image {name!r} (key {'_'.join(_image_key(name))})"
                )
            for k, (x1, y1, x2, y2, bin_) in enumerate(rects):
                images.append(name)
                boxes.append((min(x1, x2), min(y1, y2), abs(x2 - x1), abs(y2 - y1)))
                bins.append(-1 if bin_ is None else bin_)
                phis.append(rows[k] if rows else np.nan)
        n = len(images)
        self._images = images
        self._boxes = np.array(boxes, dtype=np.float32).reshape(n, 4)
        self._bins = np.array(bins, dtype=np.int64).reshape(n)
        raw = np.array(phis, dtype=np.float64).reshape(n)
        self._phi = np.where(np.isfinite(raw), tud_to_phi(np.nan_to_num(raw)), np.nan)
        self._index_in_image = np.array(
            [k for rects in per_image.values() for k in range(len(rects))], dtype=np.int64
        ).reshape(n)

    def __len__(self) -> int:
        return len(self._images)

    def image_files(self) -> list[Path]:
        """The image files the samples read, each once."""
        return [self._image_path(name) for name in dict.fromkeys(self._images)]

    def _image_path(self, name: str) -> Path:
        p = Path(name)
        return p if p.is_absolute() else self.root / p

    def _sample(self, index: int) -> Sample:
        name = self._images[index]
        k = int(self._index_in_image[index])
        sample = Sample(
            dataset=self.dataset_name,
            image_loader=ImageFile(self._image_path(name)),
            bbox=self._boxes[index].copy(),
            key=f"{self.split}/{Path(name).stem}:{k}",
            meta={"image": name, "person": k, "tud_bin": int(self._bins[index]), "split": self.split},
        )
        phi = self._phi[index]
        if np.isfinite(phi):
            sample.body_orientation = np.array([UNLABELLED_THETA, phi], dtype=np.float32)
            sample.has_body_phi = True
        return sample
