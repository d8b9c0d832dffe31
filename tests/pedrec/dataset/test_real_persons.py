"""The real-photo check set (shared/data/real_persons/persons.json)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pedrec.dataset.real_persons import RealPersons


@pytest.fixture(scope="module")
def persons_file(shared_data: Path) -> Path:
    return shared_data / "real_persons" / "persons.json"


def test_counts_match_source_md(persons_file: Path) -> None:
    ds = RealPersons(persons_file)
    assert len(ds) == 104
    assert ds.num_with_keypoints == 45
    # SOURCE.md: 610 labelled keypoints (v > 0) in total
    assert sum(int(s.joints_2d_valid.sum()) for s in ds) == 610
    assert len({s.meta["image"] for s in ds}) == 54


def test_labels_of_one_person(persons_file: Path) -> None:
    raw = {e["id"]: e for e in json.loads(persons_file.read_text())}
    ds = RealPersons(persons_file)
    by_key = {s.key: s for s in ds}
    p1 = by_key["p001"]
    kps = np.array(raw["p001"]["keypoints_coco17"], dtype=np.float32)
    np.testing.assert_array_equal(p1.joints_2d_valid[:17], kps[:, 2] > 0)
    np.testing.assert_allclose(p1.joints_2d[:17][kps[:, 2] > 0], kps[kps[:, 2] > 0, :2])
    np.testing.assert_array_equal(p1.visibility_supported[:17], kps[:, 2] > 0)  # occlusion labelled
    np.testing.assert_allclose(p1.bbox, raw["p001"]["bbox"])
    # MPII person: v = 2 only means "labelled", so no visibility label
    p51 = by_key["p051"]
    assert p51.joints_2d_valid.sum() == 10 and not p51.visibility_supported.any()
    # persons without keypoints: box only
    p60 = by_key["p060"]
    assert not p60.has_2d and not p60.has_3d and not p60.has_orientation
    img = p51.load_image()
    assert img.ndim == 3 and img.shape[2] == 3
    x, y, w, h = p51.bbox
    assert x + w <= img.shape[1] + 1 and y + h <= img.shape[0] + 1


def test_errors_name_file_and_field(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="persons.json"):
        RealPersons(tmp_path / "persons.json")
    p = tmp_path / "persons.json"
    p.write_text(json.dumps([{"id": "p1", "image": "a.jpg"}]))
    with pytest.raises(ValueError, match="person 'p1' has no field 'bbox'"):
        RealPersons(p)
    p.write_text(json.dumps([{"id": "p1", "image": "a.jpg", "bbox": [0, 0, 1, 1], "keypoints_coco17": [[0, 0, 0]]}]))
    with pytest.raises(ValueError, match="keypoints_coco17"):
        RealPersons(p)
