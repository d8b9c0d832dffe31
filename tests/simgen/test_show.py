"""`simgen show`: the drawn frame has the right size, marks every joint, draws exact 3D orientation arrows."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pedrec.dataset.imageio import read_image_file
from pedrec.dataset.reader import DatasetReader
from pedrec.geometry import project
from pedrec.skeleton import JOINT_COLORS, JOINT_INDEX, ROOT_JOINT
from simgen.cli import main
from simgen.show import BODY_ARROW_COLOR, BODY_ARROW_MM, arrow_pixels, frame_records, show

from .export import hand_data as datasets


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return datasets.build(tmp_path_factory.mktemp("show") / "hand")


def _changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.any(a.astype(int) != b.astype(int), axis=-1)


@pytest.mark.parametrize("scale", [1.0, 2.0])
def test_size_and_joints_marked(dataset: Path, tmp_path: Path, scale: float) -> None:
    out = tmp_path / "f.png"
    assert main(["show", str(dataset), "--index", "1", "--out", str(out), "--scale", str(scale)]) == 0
    img = read_image_file(str(out))
    assert img.shape == (datasets.HEIGHT * scale, datasets.WIDTH * scale, 3)
    changed = _changed(img, np.full_like(img, datasets.BACKGROUND))
    r = DatasetReader(dataset)
    records = frame_records(r, 1)
    assert records == [0, 1]  # both persons of the first frame
    for i in records:
        rec = r.record(i)
        for (u, v), inside in zip(rec["persons/joints_2d"], rec["persons/joint_in_frame"], strict=True):
            if inside:
                x, y = int(u * scale), int(v * scale)
                assert changed[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2].any(), (i, u, v)
    assert not changed[int(140 * scale) :, int(150 * scale) :].any()  # the empty corner stays untouched


def test_visible_joints_filled_hidden_hollow(dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "f.png"
    show(dataset, 0, out, scale=4.0)
    img = read_image_file(str(out))
    rec = DatasetReader(dataset).record(0)  # track 0: nose occluded, left eye self-occluded
    for name, filled in (("nose", False), ("left_eye", False), ("left_knee", True), ("right_ankle", True)):
        j = JOINT_INDEX[name]
        u, v = rec["persons/joints_2d"][j] * 4.0
        centre = img[int(v), int(u)]
        assert (tuple(int(c) for c in centre) == JOINT_COLORS[j]) == filled, name


def test_body_arrow_is_the_projected_3d_direction(dataset: Path, tmp_path: Path) -> None:
    rec = DatasetReader(dataset).record(0)
    hip = rec["persons/joints_3d_cam"][ROOT_JOINT].astype(float)
    seg = arrow_pixels(hip, rec["persons/body_dir"], BODY_ARROW_MM, rec["frames/K"])
    np.testing.assert_allclose(
        seg, project(np.stack([hip, hip + BODY_ARROW_MM * rec["persons/body_dir"]]), rec["frames/K"]), atol=1e-6
    )
    assert seg[1, 0] - seg[0, 0] > 20  # track 0 faces image-right
    out = tmp_path / "f.png"
    show(dataset, 0, out, scale=2.0)
    img = read_image_file(str(out)).astype(int)
    tip = seg[1] * 2.0
    patch = img[int(tip[1]) - 2 : int(tip[1]) + 3, int(tip[0]) - 2 : int(tip[0]) + 3]
    assert (np.abs(patch - np.array(BODY_ARROW_COLOR)).sum(axis=-1) < 60).any()


def test_arrow_behind_camera() -> None:
    K = datasets.K
    assert arrow_pixels(np.array([0.0, 0.0, -5.0]), np.array([0.0, 0.0, 1.0]), 100.0, K) is None
    seg = arrow_pixels(np.array([0.0, 0.0, 200.0]), np.array([0.6, 0.0, -0.8]), 1000.0, K)
    assert np.all(np.isfinite(seg)) and seg[1, 0] > seg[0, 0]


def test_errors_name_the_problem(dataset: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["show", str(dataset), "--index", "9", "--out", str(tmp_path / "x.png")]) == 1
    assert "record index 9 out of range" in capsys.readouterr().err
    assert main(["show", str(tmp_path / "nope"), "--index", "0", "--out", str(tmp_path / "x.png")]) == 1
    assert "dataset directory not found" in capsys.readouterr().err
    (tmp_path / "empty").mkdir()
    assert main(["show", str(tmp_path / "empty"), "--index", "0", "--out", str(tmp_path / "x.png")]) == 1
    assert "manifest.json" in capsys.readouterr().err
    assert main(["show", str(dataset), "--index", "0", "--out", str(tmp_path / "x.png"), "--scale", "0"]) == 1
    assert not (tmp_path / "x.png").exists()


def test_points_behind_the_camera_are_skipped() -> None:
    from simgen.show import PersonLabels, draw_persons

    uv = np.full((26, 2), 50.0)
    uv[3] = (1e12, -1e12)  # a joint next to the camera plane projects absurdly far
    uv[4] = (np.nan, np.nan)
    p = PersonLabels(
        track_id=2,
        action="walk",
        bbox=np.array([40.0, 40.0, 20.0, 20.0]),
        bbox_full=np.array([-1e9, 40.0, 2e9, 20.0]),
        joints_2d=uv,
        joints_3d_cam=np.full((26, 3), 3000.0),
        visible=np.ones(26, bool),
        supported=np.ones(26, bool),
        body_dir=np.array([1.0, 0, 0]),
        head_dir=np.array([0, 0, -1.0]),
    )
    img = draw_persons(np.zeros((100, 120, 3), np.uint8), [p], datasets.K)
    assert img.shape == (100, 120, 3) and img[50, 50].any()
    # the full box runs off both sides: its dashed top edge is drawn across the image at y = 40
    lit = img[39:42, :36].any(axis=(0, 2))  # left of the visible box
    assert 8 <= lit.sum() <= 30, lit  # dashes: partly lit, partly gaps
