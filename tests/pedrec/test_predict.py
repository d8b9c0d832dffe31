"""pedrec predict: boxes files, detector hook, image / folder / video inputs, JSON fields, overlays, speed report."""

from __future__ import annotations

import json

import cv2
import numpy as np
import pytest

from pedrec.draw import annotate_image, orientation_vector, skeleton_3d_view
from pedrec.predict import load_boxes, load_detector
from pedrec.skeleton import JOINT_NAMES, NUM_JOINTS

pytestmark = pytest.mark.usefixtures("one_torch_thread")


def _image(path, w=160, h=120, seed=0):
    rng = np.random.default_rng(seed)
    img = rng.integers(0, 255, (h, w, 3), dtype=np.uint8)
    cv2.imwrite(str(path), img)
    return path


def _check_person(p):
    assert np.asarray(p["joints_2d"]).shape == (NUM_JOINTS, 3)
    assert np.asarray(p["joints_3d_mm"]).shape == (NUM_JOINTS, 3)
    assert len(p["visibility"]) == NUM_JOINTS and all(0.0 <= v <= 1.0 for v in p["visibility"])
    for part in ("body", "head"):
        assert 0.0 <= p[part]["theta"] <= 180.0 and 0.0 <= p[part]["phi"] < 360.0
        assert 0.0 <= p[part]["phi_confidence"] <= 1.0


def test_predict_image_with_coco_detections(tiny_checkpoint, tmp_path, capsys):
    from pedrec.cli import main

    img = _image(tmp_path / "000000000785.png")
    boxes = tmp_path / "dets.json"
    boxes.write_text(json.dumps([
        {"image_id": 785, "bbox": [10, 10, 40, 90], "score": 0.9, "category_id": 1},
        {"image_id": 785, "bbox": [80, 20, 50, 80], "score": 0.7, "category_id": 1},
        {"image_id": 785, "bbox": [0, 0, 20, 20], "score": 0.9, "category_id": 3},  # not a person
        {"image_id": 9, "bbox": [0, 0, 30, 30]},
    ]))
    out = tmp_path / "out"
    assert main(["predict", str(img), "--checkpoint", str(tiny_checkpoint), "--boxes", str(boxes),
                 "--out", str(out), "--flip-test"]) == 0
    data = json.loads((out / "000000000785.json").read_text())
    assert data["joint_names"] == list(JOINT_NAMES) and (data["width"], data["height"]) == (160, 120)
    assert [p["bbox"] for p in data["persons"]] == [[10, 10, 40, 90], [80, 20, 50, 80]]
    assert [p["score"] for p in data["persons"]] == [0.9, 0.7]
    for p in data["persons"]:
        _check_person(p)
    annotated = cv2.imread(str(out / "000000000785.png"))
    assert annotated.shape == (120, 160, 3)
    assert np.any(annotated != cv2.imread(str(img)))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["persons"] == 2 and summary["images"] == 1 and summary["persons_per_second"] > 0
    assert "persons/s" in capsys.readouterr().out


def test_predict_folder_with_coco_file_and_detector_hook(tiny_checkpoint, tmp_path, monkeypatch):
    from pedrec.eval.inference import load_predictor
    from pedrec.predict import run_predict

    folder = tmp_path / "imgs"
    (folder / "sub").mkdir(parents=True)
    _image(folder / "a.jpg", seed=1)
    _image(folder / "sub" / "b.png", seed=2)
    coco = tmp_path / "gt.json"
    coco.write_text(json.dumps({
        "images": [{"id": 1, "file_name": "a.jpg"}, {"id": 2, "file_name": "sub/b.png"}],
        "annotations": [{"id": 5, "image_id": 1, "bbox": [5, 5, 50, 100], "category_id": 1},
                        {"id": 6, "image_id": 2, "bbox": [20, 10, 30, 60], "category_id": 1},
                        {"id": 7, "image_id": 2, "bbox": [60, 10, 30, 60], "category_id": 1, "iscrowd": 1}],
    }))
    predictor, _ = load_predictor(str(tiny_checkpoint))
    s = run_predict(predictor, folder, tmp_path / "out", boxes=load_boxes(coco))
    assert (s["images"], s["persons"]) == (2, 2)
    for stem in ("a", "sub__b"):
        data = json.loads((tmp_path / "out" / f"{stem}.json").read_text())
        assert len(data["persons"]) == 1
        _check_person(data["persons"][0])
        assert (tmp_path / "out" / f"{stem}.png").is_file()

    hook = tmp_path / "hooks"
    hook.mkdir()
    (hook / "my_detector.py").write_text("def detect(image):\n    h, w = image.shape[:2]\n"
                                         "    return [[0, 0, w / 2, h, 0.5]]\n")
    monkeypatch.syspath_prepend(str(hook))
    s = run_predict(predictor, folder, tmp_path / "out_det", detector=load_detector("my_detector:detect"), draw=False)
    assert s["persons"] == 2 and not list((tmp_path / "out_det").glob("*.png"))
    person = json.loads((tmp_path / "out_det" / "a.json").read_text())["persons"][0]
    assert person["bbox"] == [0, 0, 80, 120] and person["score"] == 0.5
    with pytest.raises(ValueError, match="module:function"):
        load_detector("nodetector")
    with pytest.raises(ValueError, match="cannot load detector"):
        load_detector("my_detector:missing")


def test_predict_video_writes_annotated_mp4(tiny_checkpoint, tmp_path):
    from pedrec.eval.inference import load_predictor
    from pedrec.predict import run_predict

    video = tmp_path / "clip.mp4"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"mp4v"), 10.0, (96, 64))
    for i in range(3):
        writer.write(np.full((64, 96, 3), 40 * i, np.uint8))
    writer.release()
    dets = tmp_path / "dets.json"
    dets.write_text(json.dumps([{"image_id": 0, "bbox": [10, 5, 30, 50]}, {"image_id": 2, "bbox": [40, 5, 30, 50]},
                                {"image_id": 2, "bbox": [5, 5, 30, 50]}]))
    predictor, _ = load_predictor(str(tiny_checkpoint))
    s = run_predict(predictor, video, tmp_path / "out", boxes=load_boxes(dets))
    assert (s["images"], s["persons"]) == (3, 3)
    data = json.loads((tmp_path / "out" / "clip.json").read_text())
    assert [len(f["persons"]) for f in data["frames"]] == [1, 0, 2]
    cap = cv2.VideoCapture(str(tmp_path / "out" / "clip_annotated.mp4"))
    n = 0
    while cap.read()[0]:
        n += 1
    cap.release()
    assert n == 3
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["clip.json", "clip_annotated.mp4", "summary.json"]


def test_boxes_file_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps([{"image_id": 1, "bbox": [0, 0, 0, 10]}]))
    with pytest.raises(ValueError, match="bad.json: entry 0"):
        load_boxes(bad)
    bad.write_text("{not json")
    with pytest.raises(ValueError, match="bad.json: not valid JSON"):
        load_boxes(bad)
    persons = tmp_path / "persons.json"
    persons.write_text(json.dumps([{"id": "p1", "image": "images/x.jpg", "bbox": [1, 2, 3, 4]}]))
    table = load_boxes(persons)
    assert table.lookup("x.jpg") == [[1.0, 2.0, 3.0, 4.0]] and table.lookup("images/x.jpg") is not None


def test_orientation_arrows_and_overlays():
    # phi 0 points right, 90 up (away), 180 left, 270 down (towards the viewer); theta shortens the arrow.
    np.testing.assert_allclose(orientation_vector([90, 0], 10), [10, 0], atol=1e-9)
    np.testing.assert_allclose(orientation_vector([90, 90], 10), [0, -10], atol=1e-9)
    np.testing.assert_allclose(orientation_vector([90, 270], 10), [0, 10], atol=1e-9)
    np.testing.assert_allclose(orientation_vector([30, 180], 10), [-5, 0], atol=1e-9)
    from pedrec.dataset.testing import CANONICAL_POSE_MM

    panel = skeleton_3d_view(CANONICAL_POSE_MM, size=100)
    assert panel.shape == (100, 100, 3) and (panel[10:90, 10:90] != 30).any()
    img = np.zeros((200, 300, 3), np.uint8)
    joints = np.stack([np.linspace(100, 140, NUM_JOINTS), np.linspace(40, 160, NUM_JOINTS)], axis=1)
    out = annotate_image(img, [[90, 30, 60, 140]], joints[None], np.ones((1, NUM_JOINTS)),
                         CANONICAL_POSE_MM[None], np.array([[90.0, 0.0]]), np.array([[90.0, 270.0]]))
    assert out.shape == img.shape and img.max() == 0 and out.max() > 0
    assert (out[:, -100:] > 0).any()  # the 3D inset at the right edge


def test_allocentric_checkpoint_phi_is_turned_into_the_camera_frame(tiny_checkpoint, make_tiny_checkpoint,
                                                                     tmp_path):
    import torch

    from pedrec.cli import main
    from pedrec.geometry import angular_error, intrinsics_from_fovy, pixel_ray, ray_azimuth
    from pedrec.skeleton import ROOT_JOINT

    allo = make_tiny_checkpoint("allocentric")  # the same weights, trained (as it were) on allocentric phi
    img = _image(tmp_path / "a.png")
    boxes = tmp_path / "boxes.json"
    boxes.write_text(json.dumps([{"image": "a.png", "bbox": [5, 10, 40, 90]},
                                 {"image": "a.png", "bbox": [110, 15, 45, 95]}]))
    torch.manual_seed(0)
    for name, ckpt, extra in (("cam", tiny_checkpoint, []), ("allo", allo, ["--fovy", "70"])):
        assert main(["predict", str(img), "--checkpoint", str(ckpt), "--boxes", str(boxes), "--out",
                     str(tmp_path / name), "--no-draw", *extra]) == 0
    cam = json.loads((tmp_path / "cam" / "a.json").read_text())["persons"]
    assert len(cam) == 2  # a persons.json entry named by file name alone is not counted twice
    conv = json.loads((tmp_path / "allo" / "a.json").read_text())["persons"]
    K = intrinsics_from_fovy(160, 120, 70.0)
    for c, a in zip(cam, conv, strict=True):
        shift = ray_azimuth(pixel_ray(np.asarray(c["joints_2d"])[ROOT_JOINT, :2], K)) - 90.0
        assert abs(shift) > 3.0  # both persons are well off the image centre
        for part in ("body", "head"):
            assert angular_error(a[part]["phi"], c[part]["phi"] + shift) < 0.02  # JSON keeps 0.01 px
            assert a[part]["theta"] == c[part]["theta"]
    summary = json.loads((tmp_path / "allo" / "summary.json").read_text())
    assert summary["orientation_frame"] == "allocentric" and summary["fovy_deg"] == 70.0


def test_by_id_writes_crop_relative_phi_of_every_box_with_an_id(tiny_checkpoint, make_tiny_checkpoint, tmp_path):
    from pedrec.cli import main
    from pedrec.geometry import angular_error, intrinsics_from_fovy, pixel_ray, ray_azimuth
    from pedrec.skeleton import ROOT_JOINT

    allo = make_tiny_checkpoint("allocentric")  # the same weights read as ray-relative phi
    img = _image(tmp_path / "a.png")
    boxes = tmp_path / "persons.json"
    boxes.write_text(json.dumps([{"id": "p001", "image": "a.png", "bbox": [5, 10, 40, 90]},
                                 {"id": "p002", "image": "a.png", "bbox": [110, 15, 45, 95]},
                                 {"image": "a.png", "bbox": [60, 20, 30, 80]}]))
    for name, ckpt in (("cam", tiny_checkpoint), ("allo", allo)):
        assert main(["predict", str(img), "--checkpoint", str(ckpt), "--boxes", str(boxes), "--out",
                     str(tmp_path / name), "--no-draw", "--by-id", str(tmp_path / f"{name}_ids.json")]) == 0
    cam = json.loads((tmp_path / "cam" / "a.json").read_text())["persons"]
    assert [p.get("id") for p in cam] == ["p001", "p002", None]
    ids = {n: json.loads((tmp_path / f"{n}_ids.json").read_text()) for n in ("cam", "allo")}
    assert set(ids["cam"]) == set(ids["allo"]) == {"p001", "p002"}
    K = intrinsics_from_fovy(160, 120, 55.0)  # predict's default field of view
    for rec in cam[:2]:
        shift = ray_azimuth(pixel_ray(np.asarray(rec["joints_2d"])[ROOT_JOINT, :2], K)) - 90.0
        # an allocentric model's own phi is crop-relative; a camera-frame model's phi loses the ray's azimuth
        assert angular_error(ids["allo"][rec["id"]]["body_phi"], rec["body"]["phi"]) < 0.02
        assert angular_error(ids["cam"][rec["id"]]["body_phi"], rec["body"]["phi"] - shift) < 0.02
        assert angular_error(ids["cam"][rec["id"]]["head_phi"], rec["head"]["phi_crop"]) < 0.02
        assert 0.0 <= ids["cam"][rec["id"]]["body_phi_confidence"] <= 1.0
    summary = json.loads((tmp_path / "cam" / "summary.json").read_text())
    assert summary["by_id"]["persons"] == 2
    # a boxes file without ids cannot give predictions by id
    plain = tmp_path / "plain.json"
    plain.write_text(json.dumps([{"image": "a.png", "bbox": [5, 10, 40, 90]}]))
    assert main(["predict", str(img), "--checkpoint", str(tiny_checkpoint), "--boxes", str(plain), "--out",
                 str(tmp_path / "x"), "--by-id", str(tmp_path / "x.json")]) == 1
    assert not (tmp_path / "x").exists() and not (tmp_path / "x.json").exists()
