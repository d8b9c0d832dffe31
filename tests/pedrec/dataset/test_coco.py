"""COCO keypoints (+ MEBOW orientation) reader on the real mmpose COCO sample."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import numpy as np
import pytest

from pedrec.dataset.coco import CocoKeypoints
from pedrec.skeleton import NUM_JOINTS


@pytest.fixture(scope="module")
def coco_dir(shared_data: Path) -> Path:
    return shared_data / "coco_sample"


@pytest.fixture(scope="module")
def raw(coco_dir: Path) -> dict:
    return json.loads((coco_dir / "test_coco.json").read_text())


def _write(tmp_path: Path, data: dict, name: str = "ann.json") -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(data))
    return p


def test_reads_all_labelled_persons_with_keys_and_flags(coco_dir: Path, raw: dict) -> None:
    ds = CocoKeypoints(coco_dir / "test_coco.json", coco_dir)
    # 14 annotations, two of which have no labelled keypoint (SOURCE.md): 12 by default, 14 with min_keypoints=0.
    assert len(ds) == 12
    assert len(CocoKeypoints(coco_dir / "test_coco.json", coco_dir, min_keypoints=0)) == 14
    by_id = {a["id"]: a for a in raw["annotations"]}
    keys = [s.key for s in ds]
    assert keys[0] == "785_442619"
    assert len(set(keys)) == 12
    for s in ds:
        ann = by_id[s.meta["annotation_id"]]
        assert s.key == f"{ann['image_id']}_{ann['id']}"
        kps = np.array(ann["keypoints"], dtype=np.float32).reshape(17, 3)
        v = kps[:, 2]
        assert s.joints_2d.shape == (NUM_JOINTS, 2)
        np.testing.assert_array_equal(s.joints_2d_valid[:17], v > 0)
        assert not s.joints_2d_valid[17:].any()
        np.testing.assert_allclose(s.joints_2d[:17][v > 0], kps[v > 0, :2])
        np.testing.assert_array_equal(s.visibility_supported[:17], v > 0)
        np.testing.assert_array_equal(s.visibility[:17], v == 2)
        assert not s.has_3d and not s.has_orientation
        assert int(s.joints_2d_valid.sum()) == ann["num_keypoints"]
        np.testing.assert_allclose(s.bbox, ann["bbox"], atol=1e-3)


def test_occluded_keypoints_are_labelled_but_not_visible(coco_dir: Path, raw: dict) -> None:
    ds = CocoKeypoints(coco_dir / "test_coco.json", coco_dir)
    occluded = sum(int((s.joints_2d_valid & ~s.visibility).sum()) for s in ds)
    expected = sum(
        int((np.array(a["keypoints"]).reshape(17, 3)[:, 2] == 1).sum())
        for a in raw["annotations"]
        if a["num_keypoints"]
    )
    assert expected > 0
    assert occluded == expected


def test_lazy_image_matches_image_size(coco_dir: Path) -> None:
    ds = CocoKeypoints(coco_dir / "test_coco.json", coco_dir)
    s = ds[-1]
    img = s.load_image()
    w, h = s.meta["image_size"]
    assert img.shape == (h, w, 3) and img.dtype == np.uint8
    # the loader is picklable (DataLoader workers) and still points at the same file
    assert pickle.loads(pickle.dumps(s.image_loader))().shape == img.shape


def test_mebow_orientation_only_where_the_key_exists(coco_dir: Path, tmp_path: Path) -> None:
    mebow = _write(tmp_path, {"785_442619": 0, "197388_531914": 270.0, "1_2": 45}, "val_hoe.json")
    ds = CocoKeypoints(coco_dir / "test_coco.json", coco_dir, orientations=mebow)
    assert ds.num_orientation_labels == 2
    got = {s.key: s for s in ds}
    a, b = got["785_442619"], got["197388_531914"]
    # MEBOW 0 deg = facing away = PedRec phi 90; 270 -> 0
    assert a.has_body_phi and a.body_orientation[1] == pytest.approx(90.0)
    assert b.has_body_phi and b.body_orientation[1] == pytest.approx(0.0)
    for s in (a, b):
        assert not s.has_body_theta and not s.has_head_phi and not s.has_head_theta
    assert sum(s.has_body_phi for s in ds) == 2
    only = CocoKeypoints(coco_dir / "test_coco.json", coco_dir, orientations=mebow, require_orientation=True)
    assert sorted(s.key for s in only) == ["197388_531914", "785_442619"]


def test_crowd_is_skipped_unless_asked(coco_dir: Path, raw: dict, tmp_path: Path) -> None:
    data = json.loads(json.dumps(raw))
    data["annotations"][0]["iscrowd"] = 1
    p = _write(tmp_path, data)
    assert "785_442619" not in {s.key for s in CocoKeypoints(p, coco_dir)}
    assert "785_442619" in {s.key for s in CocoKeypoints(p, coco_dir, skip_crowd=False)}


def test_missing_files_and_fields_fail_clearly(coco_dir: Path, raw: dict, tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="nope.json"):
        CocoKeypoints(tmp_path / "nope.json", coco_dir)
    with pytest.raises(FileNotFoundError, match="no_images"):
        CocoKeypoints(coco_dir / "test_coco.json", tmp_path / "no_images")
    data = json.loads(json.dumps(raw))
    del data["annotations"][3]["bbox"]
    with pytest.raises(ValueError, match=rf"annotations\[3\] \(id {raw['annotations'][3]['id']}\) has no field 'bbox'"):
        CocoKeypoints(_write(tmp_path, data), coco_dir)
    data = json.loads(json.dumps(raw))
    del data["annotations"]
    with pytest.raises(ValueError, match="no field 'annotations'"):
        CocoKeypoints(_write(tmp_path, data), coco_dir)
    data = json.loads(json.dumps(raw))
    del data["images"][1]["file_name"]
    with pytest.raises(ValueError, match=r"images\[1\].*'file_name'"):
        CocoKeypoints(_write(tmp_path, data), coco_dir)
    (tmp_path / "broken.json").write_text('{"images": [}')
    with pytest.raises(ValueError, match="broken.json: not valid JSON"):
        CocoKeypoints(tmp_path / "broken.json", coco_dir)
    with pytest.raises(FileNotFoundError, match="gone.jpg"):
        data = json.loads(json.dumps(raw))
        data["images"][0]["file_name"] = "gone.jpg"
        CocoKeypoints(_write(tmp_path, data), coco_dir)[0].load_image()


def test_pycocotools_index_is_available(coco_dir: Path) -> None:
    ds = CocoKeypoints(coco_dir / "test_coco.json", coco_dir)
    assert len(ds.coco.anns) == 14
    assert set(ds.coco.getImgIds()) == {785, 40083, 196141, 197388}
