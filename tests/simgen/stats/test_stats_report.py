"""`simgen stats`: report files, PNG figures, stats.json, comparison, the CLI and the H36M path."""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from simgen.cli import main
from simgen.stats.labels import from_pedrec, open_labels
from simgen.stats.report import write_report

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _check_png(path: Path) -> np.ndarray:
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE, path
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert img is not None and img.shape[0] >= 64 and img.shape[1] >= 64, path
    assert img.std() > 1.0, f"{path} is a blank image"
    return img


@pytest.fixture(scope="module")
def report(tmp_path_factory, constructed_dataset, circle_dataset, shared_data):
    out = tmp_path_factory.mktemp("report")
    datasets = [
        from_pedrec(circle_dataset, "sim_circle"),
        from_pedrec(constructed_dataset, "known"),
        open_labels(f"coco_sample=coco:{shared_data / 'coco_sample' / 'test_coco.json'}"),
    ]
    result = write_report(datasets, out, thumbnails=4, seed=3)
    return out, result


@pytest.mark.slow
def test_report_files_and_pngs(report):
    out, result = report
    for name in ("report.md", "report.html", "stats.json"):
        assert (out / name).stat().st_size > 0
    figures = [rel for rels in result["figures"].values() for rel in rels]
    expected = {
        "plots/sim_circle_phi_polar.png",
        "plots/sim_circle_theta.png",
        "plots/sim_circle_sizes.png",
        "plots/sim_circle_joints.png",
        "plots/sim_circle_actions.png",
        "plots/sim_circle_body_height.png",
        "plots/sim_circle_thumbnails.png",
        "plots/coco_sample_thumbnails.png",
        "plots/coco_sample_joints.png",
        "plots/compare_body_phi.png",
        "plots/compare_b2d.png",
        "plots/compare_overlap.png",
        "plots/compare_box_h.png",
        "plots/box_heights.png",
    }
    assert expected <= set(figures)
    assert "plots/coco_sample_phi_polar.png" not in figures  # COCO has no orientation labels
    for rel in figures:
        _check_png(out / rel)
    thumbs = _check_png(out / "plots/coco_sample_thumbnails.png")
    assert thumbs.shape[:2] == (128, 4 * 128)
    md = (out / "report.md").read_text()
    for rel in figures:
        assert f"]({rel})" in md
    html = (out / "report.html").read_text()
    assert html.count("data:image/png;base64,") == len(figures)


def test_stats_json_numbers(report):
    out, result = report
    stats = json.loads((out / "stats.json").read_text())
    assert stats == json.loads(json.dumps(result))
    known = stats["datasets"]["known"]
    for key in (
        "n",
        "b2d_mean",
        "b2d_std",
        "b2d_min",
        "b2d_max",
        "b3d_mean",
        "b3d_std",
        "b3d_min",
        "b3d_max",
        "d_mean",
        "d_std",
        "d_min",
        "d_max",
        "body_phi_entropy",
        "head_phi_entropy",
    ):
        assert key in known
    assert known["b2d_mean"] == pytest.approx(125.0) and known["d_max"] == pytest.approx(10000.0)
    assert stats["datasets"]["sim_circle"]["body_phi_entropy"] >= 0.99
    assert stats["datasets"]["coco_sample"]["n"] == 12
    assert stats["datasets"]["coco_sample"]["b3d_mean"] is None
    overlap = stats["comparison"]["b2d"]["overlap"]
    assert set(overlap) == {"sim_circle vs known", "sim_circle vs coco_sample", "known vs coco_sample"}
    assert all(0.0 <= v <= 1.0 for v in overlap.values())
    assert "coco_sample" not in stats["comparison"]["body_phi"]["counts"]
    md = (out / "report.md").read_text()
    assert "| b2d [px] mean / std / min / max | " in md
    assert "| n | 360 | 4 | 12 |" in md
    assert "| box_h [px] p10 / median / p90 | " in md and " 52 / 100 / 148 |" in md


@pytest.mark.slow
def test_cli_stats(tmp_path, circle_dataset, capsys):
    out = tmp_path / "cli"
    rc = main(["stats", f"circle={circle_dataset}", "--out", str(out), "--thumbnails", "2"])
    assert rc == 0
    stats = json.loads((out / "stats.json").read_text())
    assert stats["datasets"]["circle"]["body_phi_entropy"] >= 0.99
    assert stats["comparison"] == {}
    assert "circle: n=360" in capsys.readouterr().out
    _check_png(out / "plots" / "circle_thumbnails.png")
    rc = main(["stats", str(tmp_path / "missing"), "--out", str(tmp_path / "x")])
    assert rc == 1
    assert "dataset not found" in capsys.readouterr().err


def _write_h36m(root: Path) -> None:
    """Two frames in mmpose's H36M layout; the hip is 5 m away, one joint spans a 300x400x1200 mm box."""
    ann = root / "annotation_body3d" / "fps10"
    ann.mkdir(parents=True)
    (root / "images").mkdir()
    names = [f"S9/S9_Walking_1.54138969/S9_Walking_1.54138969_{i:06d}.jpg" for i in (1, 2)]
    S = np.zeros((2, 17, 4))
    S[:, :, :3] = (0.0, 0.0, 5.0)
    S[:, 10, :3] += (0.3, -0.4, 1.2)
    S[:, :, 3] = 1.0
    part = np.zeros((2, 17, 3))
    part[:, :, :2] = 100.0
    part[:, 10, :2] = (130.0, 140.0)
    part[:, :, 2] = 1.0
    np.savez(ann / "h36m_train.npz", imgname=np.array(names), part=part, S=S)


def test_h36m_layout(tmp_path):
    _write_h36m(tmp_path)
    npz = tmp_path / "annotation_body3d" / "fps10" / "h36m_train.npz"
    for spec in (f"h36m:{tmp_path}", f"h36m:{npz}"):
        labels = open_labels(spec)
        assert labels.kind == "h36m" and labels.n == 2
        np.testing.assert_allclose(labels.d, 5000.0)
        np.testing.assert_allclose(labels.b3d, 1300.0)
        np.testing.assert_allclose(labels.b2d, 1.2 * math.hypot(30.0, 40.0))
        assert labels.actions.tolist() == ["Walking", "Walking"]
    with pytest.raises(FileNotFoundError):
        open_labels(f"h36m:{tmp_path / 'nothing.npz'}")


def test_tud_layout(tmp_path):
    """Three persons in two test images; boxes 30x40, 60x80, 90x120 and continuous orientations."""
    rects = {"test/00001.png": [(0, 0, 30, 40), (10, 10, 70, 90)], "test/00002.png": [(5, 5, 95, 125)]}
    xml = ["<annotationlist>"]
    for name, boxes in rects.items():
        xml.append(f"<annotation><image><name>{name}</name></image>")
        for x1, y1, x2, y2 in boxes:
            xml.append(f"<annorect><x1>{x1}</x1><y1>{y1}</y1><x2>{x2}</x2><y2>{y2}</y2></annorect>")
        xml.append("</annotation>")
    xml.append("</annotationlist>")
    (tmp_path / "viewpoints_test.al").write_text("".join(xml))
    (tmp_path / "finalMeanAnnotationTUD.csv").write_text(
        "image,orientation\ntest_00001,10\ntest_00001,100\ntest_00002,190\n"
    )
    labels = open_labels(f"tud:{tmp_path}")
    assert labels.kind == "tud" and labels.n == 3
    np.testing.assert_allclose(labels.b2d, [50.0, 100.0, 150.0])
    np.testing.assert_allclose(labels.body_phi, [10.0, 100.0, 190.0])
    assert np.isnan(labels.body_theta).all() and np.isnan(labels.d).all()
