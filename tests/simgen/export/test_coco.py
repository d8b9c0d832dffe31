"""`simgen export coco`: pycocotools loads the export, GT-vs-GT COCOeval gives AP 1, fields match the dataset."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest
from pycocotools.coco import COCO
from pycocotools.cocoeval import COCOeval

from pedrec.dataset.imageio import read_image_file
from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.testing import make_dataset
from pedrec.skeleton import JOINT_NAMES
from simgen.cli import main
from simgen.export.coco import export_coco, keypoint_flags

from .hand_data import ACTIONS, HEIGHT, SCENE1_ID, WIDTH


@pytest.fixture(scope="module")
def exported(hand_dataset: Path, tmp_path_factory: pytest.TempPathFactory):
    out = tmp_path_factory.mktemp("coco")
    result = export_coco(hand_dataset, out / "ann.json", out / "images")
    return result, json.loads((out / "ann.json").read_text())


def _quiet_coco(path: Path) -> COCO:
    with contextlib.redirect_stdout(io.StringIO()):
        return COCO(str(path))


def test_pycocotools_loads_and_counts(exported) -> None:
    result, _ = exported
    coco = _quiet_coco(result.json_path)
    assert len(coco.getImgIds()) == 6 and result.images == 6
    assert len(coco.getAnnIds()) == 9 and result.annotations == 9
    (cat,) = coco.loadCats(coco.getCatIds())
    assert cat["name"] == "person" and cat["keypoints"] == list(JOINT_NAMES[:17])
    assert [1 + JOINT_NAMES.index("left_shoulder"), 1 + JOINT_NAMES.index("right_shoulder")] in cat["skeleton"]
    assert cat["pedrec_keypoints"] == list(JOINT_NAMES)
    img = coco.loadImgs([1])[0]
    assert (img["width"], img["height"]) == (WIDTH, HEIGHT)


def test_cocoeval_gt_against_itself_gives_ap_1(exported) -> None:
    result, data = exported
    gt = _quiet_coco(result.json_path)
    dets = [
        {"image_id": a["image_id"], "category_id": 1, "keypoints": a["keypoints"], "score": 1.0}
        for a in data["annotations"]
    ]
    with contextlib.redirect_stdout(io.StringIO()):
        dt = gt.loadRes(dets)
        ev = COCOeval(gt, dt, "keypoints")
        ev.evaluate()
        ev.accumulate()
        ev.summarize()
    assert ev.stats[0] == pytest.approx(1.0)  # AP
    assert ev.stats[5] == pytest.approx(1.0)  # AR


def test_fields_match_dataset(exported, hand_dataset: Path) -> None:
    _, data = exported
    r = DatasetReader(hand_dataset)
    anns = sorted(data["annotations"], key=lambda a: a["id"])
    images = {im["id"]: im for im in data["images"]}
    frame = r.read_field("persons/frame")
    seen_flags = set()
    for i, a in enumerate(anns):
        rec = r.record(i)
        assert a["image_id"] == frame[i] + 1
        assert images[a["image_id"]]["scene_id"] == a["scene_id"] == rec["frames/scene_id"]
        assert images[a["image_id"]]["frame_index"] == rec["frames/frame_index"]
        assert a["track_id"] == rec["persons/track_id"]
        assert a["action"] == ACTIONS[rec["persons/action"]]
        assert a["iscrowd"] == 0 and a["category_id"] == 1
        np.testing.assert_allclose(a["bbox"], rec["persons/bbox"], atol=1e-3)
        np.testing.assert_allclose(a["area"], rec["persons/bbox"][2] * rec["persons/bbox"][3], rtol=1e-5)
        np.testing.assert_allclose(a["bbox_full"], rec["persons/bbox_full"], atol=1e-3)
        np.testing.assert_allclose(a["joints_3d_cam"], rec["persons/joints_3d_cam"], atol=0.01)
        np.testing.assert_allclose(a["body_orientation"], rec["persons/body_orientation"], atol=1e-4)
        np.testing.assert_allclose(a["head_orientation"], rec["persons/head_orientation"], atol=1e-4)
        # the body faces image-right (phi 0, MEBOW 270) or the camera (phi 270, MEBOW 180)
        assert a["mebow_orientation"] == {0.0: 270.0, 270.0: 180.0}[float(rec["persons/body_orientation"][1])]

        uv = rec["persons/joints_2d"]
        in_frame, occ, self_occ = (
            rec["persons/joint_in_frame"],
            rec["persons/joint_occluded"],
            rec["persons/joint_self_occluded"],
        )
        expected_v = np.where(~in_frame, 0, np.where(occ | self_occ, 1, 2))
        kp = np.array(a["keypoints"], float).reshape(17, 3)
        np.testing.assert_array_equal(kp[:, 2], expected_v[:17])
        np.testing.assert_allclose(kp[expected_v[:17] > 0, :2], uv[:17][expected_v[:17] > 0], atol=1e-3)
        assert np.all(kp[expected_v[:17] == 0, :2] == 0)
        assert a["num_keypoints"] == int(np.count_nonzero(expected_v[:17]))
        pk = np.array(a["pedrec_keypoints"], float)
        assert pk.shape == (26, 3)
        np.testing.assert_allclose(pk[:, :2], uv, atol=1e-3)
        np.testing.assert_array_equal(pk[:, 2], expected_v)
        seen_flags |= set(expected_v[:17].tolist())
    assert seen_flags == {0, 1, 2}  # the data exercises every flag
    # the hand-made labels: track 0's nose occluded and left eye self-occluded -> v=1
    assert anns[0]["keypoints"][2] == 1 and anns[0]["keypoints"][5] == 1 and anns[0]["keypoints"][8] == 2


def test_images_written_unchanged(exported, hand_dataset: Path) -> None:
    result, data = exported
    r = DatasetReader(hand_dataset)
    names = [im["file_name"] for im in sorted(data["images"], key=lambda im: im["id"])]
    scenes = r.read_field("frames/scene_id")
    assert [n.endswith(".jpg") for n in names] == [s == SCENE1_ID for s in scenes]  # scene 1 is stored as JPEG
    assert len(set(names)) == len(names) and result.images_written == 6
    offset = 0
    for shard, s in enumerate(r.shards):
        for local in range(s.frames):
            got = read_image_file(str(result.images_dir / names[offset + local]))
            np.testing.assert_array_equal(got, r.frame_image(shard, local))
        offset += s.frames
    assert sorted(p.name for p in result.images_dir.iterdir()) == sorted(names)  # no temporary files left


def test_keypoint_flags_rules() -> None:
    v = keypoint_flags(
        np.array([1, 1, 1, 0, 1], bool),
        np.array([0, 1, 0, 0, 0], bool),
        np.array([0, 0, 1, 0, 0], bool),
        np.array([1, 1, 1, 1, 0], bool),
    )
    np.testing.assert_array_equal(v, [2, 1, 1, 0, 0])


def test_cli_defaults_and_no_images(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    ds = make_dataset(tmp_path / "ds", frames=3, persons_per_frame=2, shards=1)
    assert main(["export", "coco", str(ds), "--no-images"]) == 0
    data = json.loads((ds / "coco" / "person_keypoints.json").read_text())
    assert len(data["images"]) == 3 and len(data["annotations"]) == 6
    assert not (ds / "coco" / "images").exists()
    assert "6 annotations" in capsys.readouterr().out
    assert main(["export", "coco", str(ds)]) == 0
    assert len(list((ds / "coco" / "images").glob("*.png"))) == 3


def test_cli_errors_name_the_problem(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["export", "coco", str(tmp_path / "missing")]) == 1
    assert "dataset directory not found" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["export", "coco", str(tmp_path / "empty")]) == 1
    assert "manifest.json" in capsys.readouterr().err
