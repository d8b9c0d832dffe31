"""Dataset specs: parsing, kind detection from content, options, and opening each kind."""

from __future__ import annotations

import json

import pytest

from pedrec.dataset.spec import detect_kind, open_samples, parse_spec
from pedrec.dataset.testing import make_dataset


def test_parse_name_kind_path_images_and_options():
    s = parse_spec("val=coco:/a/b.json:/imgs,mebow=/m.json")
    assert (s.name, s.kind, str(s.path), str(s.images), s.options) == ("val", "coco", "/a/b.json", "/imgs",
                                                                       {"mebow": "/m.json"})
    s = parse_spec("h36m:/data/h36m,split=test,subjects=S9+S11")
    assert s.kind == "h36m" and s.images is None and s.options == {"split": "test", "subjects": "S9+S11"}
    s = parse_spec("tud:/data/a,b")  # a comma without '=' stays in the path
    assert str(s.path) == "/data/a,b" and s.options == {}
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['fps'\] for kind 'tud'"):
        parse_spec("tud:/data/tud,fps=3")
    with pytest.raises(ValueError, match="empty"):
        parse_spec("  ")
    with pytest.raises(FileNotFoundError):
        parse_spec("/no/such/file.json")


def test_detect_kind_from_layout_and_content(tmp_path):
    ds = make_dataset(tmp_path / "ds", frames=1, persons_per_frame=1, shards=1)
    assert detect_kind(ds) == "pedrec"
    (tmp_path / "persons.json").write_text(json.dumps([{"id": "p1", "image": "x.jpg", "bbox": [0, 0, 1, 1]}]))
    assert detect_kind(tmp_path / "persons.json") == "real_persons"
    (tmp_path / "coco.json").write_text(json.dumps({"images": [], "annotations": [], "categories": []}))
    assert detect_kind(tmp_path / "coco.json") == "coco"
    (tmp_path / "hoe.json").write_text(json.dumps({"785_442619": 10}))
    assert detect_kind(tmp_path / "hoe.json") == "mebow"
    (tmp_path / "other.json").write_text(json.dumps({"a": "b"}))
    with pytest.raises(ValueError, match="other.json: not a COCO"):
        detect_kind(tmp_path / "other.json")
    with pytest.raises(ValueError, match="without manifest.json"):
        detect_kind(tmp_path)
    with pytest.raises(ValueError, match="cannot tell the dataset kind"):
        (tmp_path / "x.npz").write_bytes(b"")
        detect_kind(tmp_path / "x.npz")


def test_open_samples_of_each_shared_kind(shared_data, tmp_path):
    ds, spec = open_samples(str(make_dataset(tmp_path / "ds", frames=2, persons_per_frame=2, shards=1)))
    assert spec.kind == "pedrec" and len(ds) == 4 and ds[0].has_3d
    ann = shared_data / "coco_sample" / "test_coco.json"
    ds, spec = open_samples(str(ann))
    assert spec.kind == "coco" and len(ds) == 12 and ds[0].load_image().ndim == 3
    ds, _ = open_samples(f"coco:{ann},min_keypoints=16")
    assert len(ds) == 5
    with pytest.raises(ValueError, match="min_keypoints='x' is not an integer"):
        open_samples(f"coco:{ann},min_keypoints=x")
    ds, spec = open_samples(str(shared_data / "real_persons" / "persons.json"))
    assert spec.kind == "real_persons" and len(ds) == 104
    with pytest.raises(ValueError, match="needs the option coco="):
        (tmp_path / "hoe.json").write_text(json.dumps({"785_442619": 10}))
        open_samples(f"mebow:{tmp_path / 'hoe.json'}")
