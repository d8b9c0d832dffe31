"""TUD multiview pedestrians reader on fixtures in the real format (.al XML + continuous-orientation CSV)."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pedrec.dataset.tud import TudMultiview, read_annotation_list, read_orientation_csv


def _rect(x1: int, y1: int, x2: int, y2: int, bin_: int | None = None) -> str:
    sil = f"<silhouette><id>{bin_}</id></silhouette>" if bin_ is not None else ""
    return f"<annorect><x1>{x1}</x1><y1>{y1}</y1><x2>{x2}</x2><y2>{y2}</y2>{sil}</annorect>"


def _al(entries: list[tuple[str, list[str]]]) -> str:
    body = "".join(
        f"<annotation><image><name>{name}</name></image>{''.join(rects)}</annotation>" for name, rects in entries
    )
    return f'<?xml version="1.0" encoding="UTF-8"?>\n<annotationlist>{body}</annotationlist>\n'


@pytest.fixture()
def tud_root(tmp_path: Path) -> Path:
    root = tmp_path / "cvpr10_multiview_pedestrians"
    for split in ("test", "validate", "train"):
        (root / split).mkdir(parents=True)
    for name in ("test/00001", "test/00002", "validate/00007", "train/00010", "train/00011"):
        cv2.imwrite(str(root / f"{name}.png"), np.zeros((60, 80, 3), np.uint8))
    (root / "viewpoints_test.al").write_text(
        _al(
            [
                ("test/00001.png", [_rect(10, 5, 30, 55, 3), _rect(50, 4, 70, 50, 7), _rect(35, 8, 45, 40, 1)]),
                ("test/00002.png", [_rect(12, 2, 40, 58, 5)]),
            ]
        )
    )
    (root / "viewpoints_validate.al").write_text(_al([("validate/00007.png", [_rect(1, 1, 20, 50, 2)])]))
    (root / "viewpoints_train2.al").write_text(_al([("train/00010.png", [_rect(3, 3, 23, 53)])]))
    (root / "viewpoints_train6.al").write_text(_al([("train/00011.png", [_rect(4, 4, 24, 54)])]))
    (root / "finalMeanAnnotationTUD.csv").write_text(
        "image,orientation\n"
        "test_00001,100.5\n"
        "test_00001,280\n"
        "test_00001,10\n"
        "test_00002,181.25\n"
        "val_00007,45\n"
        "train_00010.png,47\n"
        "train_00011.png,365\n"
    )
    return root


def test_every_person_gets_its_own_orientation(tud_root: Path) -> None:
    ds = TudMultiview(tud_root, "test")
    assert len(ds) == 4
    phis = [float(s.body_orientation[1]) for s in ds]
    # the reference loader gave all three persons of image 00001 the first angle (100.5)
    assert phis == pytest.approx([100.5, 280.0, 10.0, 181.25])
    for s in ds:
        assert s.has_body_phi and not s.has_body_theta and not s.has_head_phi
        assert not s.has_2d and not s.has_3d
    assert [s.meta["tud_bin"] for s in ds] == [3, 7, 1, 5]
    assert [s.key for s in ds] == ["test/00001:0", "test/00001:1", "test/00001:2", "test/00002:0"]
    np.testing.assert_allclose(ds[1].bbox, [50, 4, 20, 46])
    assert ds[0].load_image().shape == (60, 80, 3)


def test_validate_and_train_splits(tud_root: Path) -> None:
    val = TudMultiview(tud_root, "val")
    assert len(val) == 1 and val[0].body_orientation[1] == pytest.approx(45.0)
    # train: eight .al files, one per viewpoint bin; missing ones are an error, so pass the two we wrote
    files = [tud_root / "viewpoints_train2.al", tud_root / "viewpoints_train6.al"]
    train = TudMultiview(tud_root, "train", annotation_files=files)
    assert [s.meta["tud_bin"] for s in train] == [2, 6]
    assert [float(s.body_orientation[1]) for s in train] == pytest.approx([47.0, 5.0])  # 365 wraps to 5
    with pytest.raises(FileNotFoundError, match="viewpoints_train1.al"):
        TudMultiview(tud_root, "train")


def test_errors_name_the_file_and_field(tud_root: Path) -> None:
    with pytest.raises(FileNotFoundError, match="other.csv"):
        TudMultiview(tud_root, "test", orientation_csv=tud_root / "other.csv")
    with pytest.raises(ValueError, match="unknown TUD split"):
        TudMultiview(tud_root, "extra")
    csv = tud_root / "finalMeanAnnotationTUD.csv"
    csv.write_text("image,orientation\ntest_00001,100\ntest_00002,4\n")
    with pytest.raises(ValueError, match="'test/00001.png' has 1 orientation rows but 3 boxes"):
        TudMultiview(tud_root, "test")
    csv.write_text("image,orientation\ntest_00001,100\ntest_00001,1\ntest_00001,2\n")
    with pytest.raises(ValueError, match="no orientation row for image 'test/00002.png'"):
        TudMultiview(tud_root, "test")
    assert not TudMultiview(tud_root, "test", require_orientation=False)[3].has_body_phi
    csv.write_text("image,orientation\ntest_00001,abc\n")
    with pytest.raises(ValueError, match="line 2: orientation 'abc'"):
        read_orientation_csv(csv)
    (tud_root / "viewpoints_test.al").write_text(_al([("test/00001.png", ["<annorect><x1>1</x1></annorect>"])]))
    with pytest.raises(ValueError, match="annorect 0 has no field 'y1'"):
        read_annotation_list(tud_root / "viewpoints_test.al")
    (tud_root / "viewpoints_test.al").write_text("<annotationlist><annotation>")
    with pytest.raises(ValueError, match="not valid XML"):
        read_annotation_list(tud_root / "viewpoints_test.al")
