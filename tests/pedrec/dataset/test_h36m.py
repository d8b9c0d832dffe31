"""Human3.6M reader on a small fixture written in mmpose's preprocessing layout."""

from __future__ import annotations

import pickle
from pathlib import Path

import cv2
import numpy as np
import pytest

from pedrec.dataset.h36m import H36M, load_cameras, parse_imgname
from pedrec.dataset.testing import CANONICAL_POSE_MM
from pedrec.geometry import project
from pedrec.skeleton import H36M17_TO_PEDREC, JOINT_INDEX, PEDREC_FROM_H36M32, ROOT_JOINT, to_h36m17

F, C = (1145.0, 1143.8), (512.5, 515.4)
SEQUENCES = ("S1_Directions_1.54138969", "S9_Walking.55011271")


def _write_fixture(root: Path, frames: int = 4) -> dict:
    """Write images, annotation npz and cameras.pkl as mmpose's preprocess_h36m.py lays them out."""
    rng = np.random.default_rng(0)
    names, parts, S = [], [], []
    for seq in SEQUENCES:
        subject = seq.split("_")[0]
        d = root / "images" / subject / seq
        d.mkdir(parents=True)
        for i in range(frames):
            name = f"{subject}/{seq}/{seq}_{5 * i + 1:06d}.jpg"
            cv2.imwrite(str(root / "images" / name), np.full((40, 30, 3), 10 * i, np.uint8))
            # PedRec (y up, mm) -> H36M camera frame (y down, metres), person ~5 m away
            pose = to_h36m17(CANONICAL_POSE_MM) + np.array([rng.uniform(-300, 300), 0.0, 5000.0])
            cam = pose * np.array([1e-3, -1e-3, 1e-3])
            uv = np.stack([F[0] * cam[:, 0] / cam[:, 2] + C[0], F[1] * cam[:, 1] / cam[:, 2] + C[1]], axis=1)
            names.append(name)
            parts.append(np.concatenate([uv, np.ones((17, 1))], axis=1))
            S.append(np.concatenate([cam, np.ones((17, 1))], axis=1))
    ann = root / "annotation_body3d" / "fps10"
    ann.mkdir(parents=True)
    centers = np.array([p[:, :2].mean(axis=0) for p in parts])
    np.savez(
        ann / "h36m_train.npz",
        imgname=np.array(names),
        center=centers,
        scale=np.ones(len(names)),
        part=np.array(parts),
        S=np.array(S),
    )
    cams = {
        (s, c): {
            "R": np.eye(3),
            "T": np.zeros((3, 1)),
            "f": np.array(F)[:, None],
            "c": np.array(C)[:, None],
            "w": 1000,
            "h": 1002,
            "name": "camera1",
            "id": c,
        }
        for s in ("S1", "S9")
        for c in ("54138969", "55011271")
    }
    with open(root / "annotation_body3d" / "cameras.pkl", "wb") as f:
        pickle.dump(cams, f)
    return {"names": names, "part": np.array(parts), "S": np.array(S)}


@pytest.fixture()
def h36m_root(tmp_path: Path) -> tuple[Path, dict]:
    return tmp_path, _write_fixture(tmp_path)


def test_labels_in_pedrec_convention(h36m_root: tuple[Path, dict]) -> None:
    root, raw = h36m_root
    ds = H36M.from_root(root, "train", fps=10)
    assert len(ds) == 8
    s = ds[0]
    idx = list(H36M17_TO_PEDREC)
    # 17 joints labelled in 2D and 3D; face joints 0-4 and the foot/hand ends absent; no visibility
    assert s.joints_2d_valid.sum() == 17 and s.joints_3d_valid.sum() == 17
    assert not s.joints_2d_valid[:5].any() and not s.joints_3d_valid[:5].any()
    assert not s.visibility_supported.any() and not s.has_orientation
    np.testing.assert_allclose(s.joints_2d[idx], raw["part"][0, :, :2], atol=1e-3)
    # 3D: hip-relative mm, y up: the canonical pose comes back exactly
    np.testing.assert_allclose(s.joints_3d[idx], to_h36m17(CANONICAL_POSE_MM), atol=1e-2)
    assert s.joints_3d[JOINT_INDEX["head_upper"], 1] > 500  # head above the hip
    assert s.joints_3d[JOINT_INDEX["left_shoulder"], 0] > 0  # left shoulder at +x as in the source
    np.testing.assert_allclose(s.joints_3d[ROOT_JOINT], 0.0)
    np.testing.assert_allclose(s.env_position, raw["S"][0, 0, :3] * [1000, -1000, 1000], atol=1e-2)
    # intrinsics from cameras.pkl reproduce the 2D labels through pedrec.geometry.project
    uv = project(s.joints_3d[idx] + s.env_position, s.K)
    np.testing.assert_allclose(uv, s.joints_2d[idx], atol=1e-2)
    # box: the joint extent scaled by 1.2, so every joint lies inside it
    x, y, w, h = s.bbox
    j = s.joints_2d[idx]
    assert np.all((j[:, 0] > x) & (j[:, 0] < x + w) & (j[:, 1] > y) & (j[:, 1] < y + h))
    assert w == pytest.approx(1.2 * np.ptp(j[:, 0]), rel=1e-4)
    assert s.action == "Directions" and s.meta["subject"] == "S1" and s.meta["camera"] == "54138969"
    assert s.load_image().shape == (40, 30, 3)


def test_subsample_and_subject_filter(h36m_root: tuple[Path, dict]) -> None:
    root, raw = h36m_root
    npz = root / "annotation_body3d" / "fps10" / "h36m_train.npz"
    assert [s.key for s in H36M(npz, root / "images", subsample=3)] == raw["names"][::3]
    test = H36M(npz, root / "images", subjects=("S9",))
    assert len(test) == 4 and {s.meta["subject"] for s in test} == {"S9"}
    assert {s.action for s in test} == {"Walking"} and test[0].K is None


def test_parse_imgname() -> None:
    info = parse_imgname("S11/S11_WalkDog_1.60457274/S11_WalkDog_1.60457274_000123.jpg")
    assert info == {"subject": "S11", "action": "WalkDog", "subaction": "1", "camera": "60457274", "frame": 123}
    with pytest.raises(ValueError, match="not '<S>"):
        parse_imgname("frame_0001.jpg")


def test_missing_files_and_fields(h36m_root: tuple[Path, dict], tmp_path_factory: pytest.TempPathFactory) -> None:
    root, raw = h36m_root
    with pytest.raises(FileNotFoundError, match="h36m_test.npz"):
        H36M.from_root(root, "test")
    with pytest.raises(FileNotFoundError, match="no_images"):
        H36M(root / "annotation_body3d" / "fps10" / "h36m_train.npz", root / "no_images")
    bad = tmp_path_factory.mktemp("bad") / "h36m_train.npz"
    np.savez(bad, imgname=np.array(raw["names"]), part=raw["part"])
    with pytest.raises(ValueError, match="missing field 'S'"):
        H36M(bad, root / "images")
    with pytest.raises(FileNotFoundError, match="cams.pkl"):
        H36M(root / "annotation_body3d" / "fps10" / "h36m_train.npz", root / "images", cameras_file=root / "cams.pkl")


class _Evil:
    def __reduce__(self):
        return (print, ("pwned",))


def test_camera_pickle_refuses_code(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    p = tmp_path / "cameras.pkl"
    with open(p, "wb") as f:
        pickle.dump({("S1", "1"): {"f": _Evil(), "c": np.zeros(2)}}, f)
    with pytest.raises(ValueError, match="builtins.print is not allowed"):
        load_cameras(p)
    assert "pwned" not in capsys.readouterr().out
    with open(p, "wb") as f:
        pickle.dump({("S1", "1"): {"c": np.zeros(2)}}, f)
    with pytest.raises(ValueError, match="has no field 'f'"):
        load_cameras(p)


def test_32_joint_annotations_add_hand_and_foot_ends(h36m_root: tuple[Path, dict], tmp_path: Path) -> None:
    root, raw = h36m_root
    n = len(raw["names"])
    rng = np.random.default_rng(1)
    S = np.concatenate([rng.uniform(-1, 1, (n, 32, 2)), rng.uniform(4, 6, (n, 32, 1)), np.ones((n, 32, 1))], axis=2)
    part = np.concatenate([rng.uniform(0, 1000, (n, 32, 2)), np.ones((n, 32, 1))], axis=2)
    npz = tmp_path / "h36m_32.npz"
    np.savez(npz, imgname=np.array(raw["names"]), part=part, S=S)
    s = H36M(npz, root / "images")[2]
    assert s.joints_3d_valid.sum() == len(PEDREC_FROM_H36M32) == 21
    foot = JOINT_INDEX["left_foot_end"]
    src = PEDREC_FROM_H36M32[foot]
    np.testing.assert_allclose(s.joints_3d[foot], (S[2, src, :3] - S[2, 0, :3]) * [1000, -1000, 1000], atol=1e-3)
    np.testing.assert_allclose(s.joints_2d[foot], part[2, src, :2], atol=1e-3)
    bad = tmp_path / "obj.npz"
    np.savez(bad, imgname=np.array(raw["names"], dtype=object), part=part, S=S)
    with pytest.raises(ValueError, match="field 'imgname' cannot be read"):
        H36M(bad, root / "images")
