"""COCO person keypoints (optionally with MEBOW body orientation) -> :class:`Sample`.

Labels: 2D for the 17 COCO keypoints with v > 0; visibility label (v == 2 visible, v == 1 occluded)
for every labelled keypoint; no 3D; body phi only where the MEBOW file has the annotation's key.
The annotation file is indexed once into numpy arrays; samples are built on access and decode
their image lazily.
"""

from __future__ import annotations

import contextlib
import io
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pedrec.dataset.files import ImageFile, integer_field, load_json, number_list, require_dir, require_key, text_field
from pedrec.dataset.mebow import load_mebow_orientations, mebow_key, mebow_phi
from pedrec.dataset.sample import Sample, SampleList, coco17_joint_labels
from pedrec.errors import InputError, describe

#: Placeholder theta for samples that have body phi but no theta label (flag has_body_theta is False).
UNLABELLED_THETA = 90.0


def _person_category_id(data: dict, path: Path) -> int:
    cats = data.get("categories")
    if cats is None:
        return 1
    if not isinstance(cats, list):
        raise InputError(f"{path}: categories must be a list (got {describe(cats)})", path=path)
    for i, cat in enumerate(cats):
        if not isinstance(cat, dict):
            raise InputError(f"{path}: categories[{i}] must be an object (got {describe(cat)})", path=path)
        if cat.get("name") == "person":
            return integer_field(cat, "id", path, f"categories[{i}] ('person')")
    return 1


def _crowd(ann: dict, path: Path, where: str) -> bool:
    crowd = ann.get("iscrowd", 0)
    if crowd not in (0, 1, True, False):
        raise InputError(f"{path}: {where}: iscrowd must be 0 or 1 (got {describe(crowd)})", path=path)
    return bool(crowd)


def _size(img: dict, key: str, path: Path, where: str) -> float:
    v = img.get(key)
    if v is None:
        return 0.0
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
        raise InputError(f"{path}: {where}: {key} must be a non-negative number (got {describe(v)})", path=path)
    return float(v)


class CocoKeypoints(SampleList):
    """COCO person-keypoint annotations as a list of :class:`Sample`.

    Args:
        annotation_file: a COCO ``person_keypoints_*.json``.
        image_dir: folder holding the images named by ``images[].file_name``.
        orientations: a MEBOW orientation JSON path or an already loaded ``{"<img>_<ann>": deg}`` dict.
        min_keypoints: keep persons with at least this many labelled keypoints (0 keeps all).
        skip_crowd: drop ``iscrowd`` annotations.
        require_orientation: keep only persons that have a MEBOW label (e.g. MEBOW validation).
        occlusion_labelled: the file tells v=1 (occluded) from v=2 (visible); if False, no
            visibility labels are produced.
        min_box_size: drop persons whose (clipped) box is smaller than this in width or height (px).
    """

    def __init__(
        self,
        annotation_file: str | Path,
        image_dir: str | Path,
        *,
        orientations: str | Path | Mapping[str, float] | None = None,
        min_keypoints: int = 1,
        skip_crowd: bool = True,
        require_orientation: bool = False,
        occlusion_labelled: bool = True,
        min_box_size: float = 1.0,
        dataset_name: str = "coco",
    ) -> None:
        self.annotation_file = Path(annotation_file)
        data = load_json(self.annotation_file, "COCO annotation file")
        self.image_dir = require_dir(image_dir, "COCO image folder")
        self.dataset_name = dataset_name
        self.occlusion_labelled = occlusion_labelled
        path = self.annotation_file
        if not isinstance(data, dict):
            raise InputError(f"{path}: expected a JSON object with 'images' and 'annotations' "
                             f"(got {describe(data)})", path=path)
        images = require_key(data, "images", path, "top level")
        annotations = require_key(data, "annotations", path, "top level")
        for key, value in (("images", images), ("annotations", annotations)):
            if not isinstance(value, list):
                raise InputError(f"{path}: {key} must be a list (got {describe(value)})", path=path)

        image_info: dict[int, tuple[str, float, float]] = {}
        for i, img in enumerate(images):
            where = f"images[{i}]"
            if not isinstance(img, dict):
                raise InputError(f"{path}: {where} must be an object (got {describe(img)})", path=path)
            img_id = integer_field(img, "id", path, where)
            where = f"{where} (id {img_id})"
            name = text_field(img, "file_name", path, where)
            image_info[img_id] = (name, _size(img, "width", path, where), _size(img, "height", path, where))

        person = _person_category_id(data, path)
        kept = []
        for i, ann in enumerate(annotations):
            if not isinstance(ann, dict):
                raise InputError(f"{path}: annotations[{i}] must be an object (got {describe(ann)})", path=path)
            ann_id = integer_field(ann, "id", path, f"annotations[{i}]")
            where = f"annotations[{i}] (id {ann_id})"
            img_id = integer_field(ann, "image_id", path, where)
            if integer_field(ann, "category_id", path, where, person) != person:
                continue
            if _crowd(ann, path, where) and skip_crowd:
                continue
            if img_id not in image_info:
                raise InputError(f"{path}: {where} refers to image_id {img_id}, which is not in 'images'", path=path)
            kps = number_list(require_key(ann, "keypoints", path, where), 51, path, where, "keypoints (17 x [x, y, v])")
            bbox = number_list(require_key(ann, "bbox", path, where), 4, path, where, "bbox [x, y, w, h]")
            kept.append((img_id, ann_id, kps, bbox))

        n = len(kept)
        self._image_ids = np.array([k[0] for k in kept], dtype=np.int64)
        self._ann_ids = np.array([k[1] for k in kept], dtype=np.int64)
        kps = np.array([k[2] for k in kept], dtype=np.float32).reshape(n, 17, 3)
        boxes = np.array([k[3] for k in kept], dtype=np.float64).reshape(n, 4)
        sizes = np.array([image_info[k[0]][1:] for k in kept], dtype=np.float64).reshape(n, 2)

        # Clip boxes to the image where its size is known (COCO boxes sometimes overhang by a pixel).
        x0, y0 = boxes[:, 0], boxes[:, 1]
        x1, y1 = x0 + np.maximum(boxes[:, 2], 0), y0 + np.maximum(boxes[:, 3], 0)
        known = (sizes[:, 0] > 0) & (sizes[:, 1] > 0)
        w_lim = np.where(known, sizes[:, 0], np.inf)
        h_lim = np.where(known, sizes[:, 1], np.inf)
        x0, x1 = np.clip(x0, 0, w_lim), np.clip(x1, 0, w_lim)
        y0, y1 = np.clip(y0, 0, h_lim), np.clip(y1, 0, h_lim)
        boxes = np.stack([x0, y0, x1 - x0, y1 - y0], axis=1)

        labelled = kps[:, :, 2] > 0
        keep = (labelled.sum(axis=1) >= min_keypoints) & (boxes[:, 2] >= min_box_size) & (boxes[:, 3] >= min_box_size)

        phi = np.full(n, np.nan)
        self.num_orientation_labels = 0
        if orientations is not None:
            raw = orientations if isinstance(orientations, Mapping) else load_mebow_orientations(orientations)
            phi_by_key = mebow_phi(dict(raw))
            phi = np.array(
                [phi_by_key.get(mebow_key(i, a), np.nan) for i, a in zip(self._image_ids, self._ann_ids, strict=True)],
                dtype=np.float64,
            ).reshape(n)
            if require_orientation:
                keep &= np.isfinite(phi)
        elif require_orientation:
            raise ValueError("require_orientation=True needs a MEBOW orientation file")

        self._image_ids = self._image_ids[keep]
        self._ann_ids = self._ann_ids[keep]
        self._keypoints = kps[keep]
        self._boxes = boxes[keep].astype(np.float32)
        self._phi = phi[keep]
        self._files = [image_info[int(i)][0] for i in self._image_ids]
        self._sizes = sizes[keep]
        self.num_orientation_labels = int(np.isfinite(self._phi).sum())
        self._data = data
        self._coco = None

    @property
    def coco(self):
        """The pycocotools ``COCO`` index of the annotation file (built on first use; for evaluation)."""
        if self._coco is None:
            from pycocotools.coco import COCO

            coco = COCO()
            coco.dataset = self._data
            with contextlib.redirect_stdout(io.StringIO()):
                coco.createIndex()
            self._coco = coco
        return self._coco

    def __len__(self) -> int:
        return len(self._ann_ids)

    def image_files(self) -> list[Path]:
        """The image files the samples read, each once."""
        return [self.image_dir / name for name in dict.fromkeys(self._files)]

    def _sample(self, index: int) -> Sample:
        image_id, ann_id = int(self._image_ids[index]), int(self._ann_ids[index])
        sample = Sample(
            dataset=self.dataset_name,
            image_loader=ImageFile(self.image_dir / self._files[index]),
            bbox=self._boxes[index].copy(),
            **coco17_joint_labels(self._keypoints[index], self.occlusion_labelled),
            key=mebow_key(image_id, ann_id),
            meta={
                "image_id": image_id,
                "annotation_id": ann_id,
                "file_name": self._files[index],
                "image_size": (int(self._sizes[index, 0]), int(self._sizes[index, 1])),
            },
        )
        phi = self._phi[index]
        if np.isfinite(phi):
            sample.body_orientation = np.array([UNLABELLED_THETA, phi], dtype=np.float32)
            sample.has_body_phi = True
        return sample
