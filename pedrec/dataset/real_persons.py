"""The real-photo sim-to-real check set (``shared/data/real_persons/persons.json``) -> :class:`Sample`.

104 people in 54 photographs, each with a person box; 45 of them carry COCO-17 keypoints
(``keypoints_coco17``, v = 0/1/2). Where ``keypoints_occlusion_labelled`` is false the source only
marks labelled joints (every labelled joint has v = 2), so no visibility label is produced there.
No 3D and no orientation labels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pedrec.dataset.files import ImageFile, load_json, number_list, require_key, text_field
from pedrec.dataset.sample import Sample, SampleList, coco17_joint_labels
from pedrec.errors import InputError, describe


class RealPersons(SampleList):
    """The persons of a ``persons.json`` (a list of entries with ``id``, ``image``, ``bbox``)."""

    def __init__(self, persons_file: str | Path, *, dataset_name: str = "real_persons") -> None:
        self.persons_file = Path(persons_file)
        data = load_json(self.persons_file, "real-persons file")
        if not isinstance(data, list):
            raise InputError(f"{self.persons_file}: expected a JSON list of person entries (got {describe(data)})",
                             path=self.persons_file)
        self.root = self.persons_file.parent
        self.dataset_name = dataset_name
        path = self.persons_file
        n = len(data)
        self._ids: list[str] = []
        self._images: list[str] = []
        self._sources: list[str] = []
        self._boxes = np.zeros((n, 4), dtype=np.float32)
        self._keypoints = np.zeros((n, 17, 3), dtype=np.float32)
        self._occlusion = np.zeros(n, dtype=bool)
        for i, entry in enumerate(data):
            where = f"entry {i}"
            pid = require_key(entry, "id", path, where)
            if isinstance(pid, bool) or not isinstance(pid, (str, int)):
                raise InputError(f"{path}: {where}: id must be a string or an integer (got {describe(pid)})", path=path)
            where = f"person {str(pid)!r}"
            self._ids.append(str(pid))
            self._images.append(text_field(entry, "image", path, where))
            self._sources.append(str(entry.get("dataset", "")))
            bbox = number_list(require_key(entry, "bbox", path, where), 4, path, where, "bbox [x, y, w, h]")
            if not (bbox[2] > 0 and bbox[3] > 0):
                raise InputError(f"{path}: {where}: bbox width and height must be > 0 (got {bbox})", path=path)
            self._boxes[i] = bbox
            if "keypoints_coco17" in entry:
                rows = entry["keypoints_coco17"]
                if not isinstance(rows, list) or len(rows) != 17:
                    raise InputError(f"{path}: {where}: keypoints_coco17 must be 17 x [x, y, v] "
                                     f"(got {describe(rows)}{f' of {len(rows)}' if isinstance(rows, list) else ''})",
                                     path=path)
                self._keypoints[i] = [number_list(r, 3, path, where, f"keypoints_coco17[{j}]")
                                      for j, r in enumerate(rows)]
                flag = require_key(entry, "keypoints_occlusion_labelled", path, where)
                if not isinstance(flag, bool):
                    raise InputError(f"{path}: {where}: keypoints_occlusion_labelled must be true or false "
                                     f"(got {describe(flag)})", path=path)
                self._occlusion[i] = flag

    def __len__(self) -> int:
        return len(self._ids)

    def image_files(self) -> list[Path]:
        """The image files the samples read, each once."""
        return [self.root / name for name in dict.fromkeys(self._images)]

    @property
    def num_with_keypoints(self) -> int:
        return int(np.any(self._keypoints[:, :, 2] > 0, axis=1).sum())

    def _sample(self, index: int) -> Sample:
        return Sample(
            dataset=self.dataset_name,
            image_loader=ImageFile(self.root / self._images[index]),
            bbox=self._boxes[index].copy(),
            **coco17_joint_labels(self._keypoints[index], bool(self._occlusion[index])),
            key=self._ids[index],
            meta={"image": self._images[index], "source_dataset": self._sources[index]},
        )


def read_phi_labels(path: str | Path) -> dict[str, float]:
    """Body-phi labels by person id from a ``{"labels": {"p002": 270, ...}}`` file (body_phi_dev.json), degrees.

    Raises ValueError naming the file and the entry when the file is not of that form or a value is not a finite
    number.
    """
    path = Path(path)
    data = load_json(path, "orientation labels file")
    labels = data.get("labels") if isinstance(data, dict) else None
    if not isinstance(labels, dict):
        raise ValueError(f"{path}: expected an object with a 'labels' mapping of person id -> degrees")
    out: dict[str, float] = {}
    for pid, value in labels.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise ValueError(f"{path}: label of person {pid!r} must be a finite number of degrees, got {value!r}")
        out[str(pid)] = float(value) % 360.0
    return out
