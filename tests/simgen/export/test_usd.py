"""`simgen export usd`: pxr loads the stage; prims, time samples, skeleton joint positions and camera projection
match the dataset."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pxr import Gf, Usd, UsdGeom, UsdSkel

from pedrec.dataset.reader import DatasetReader
from pedrec.dataset.testing import make_dataset
from pedrec.skeleton import JOINT_NAMES, LIMBS, NUM_JOINTS, ROOT_JOINT
from simgen.cli import main
from simgen.export.usd import camera_lens, export_usd, joint_paths, joint_tree

from .hand_data import FPS, HEIGHT, SCENE0_FRAME_INDEX, SCENE1_ID, WIDTH, cam_to_world


@pytest.fixture(scope="module")
def stage_path(hand_dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("usd") / "scene0.usda"
    result = export_usd(hand_dataset, 0, out)
    assert result.frames == 4 and result.tracks == (0, 1) and result.fps == FPS
    assert result.time_codes == (0, 6)
    return out


def _world_m(p_cam_mm: np.ndarray, frame: int) -> np.ndarray:
    c = cam_to_world(frame)
    return (c @ np.append(p_cam_mm, 1.0))[:3] / 1000.0


def _scene0_records(ds: Path, track: int) -> list[dict]:
    r = DatasetReader(ds)
    return [
        rec
        for rec in (r.record(i) for i in range(len(r)))
        if rec["frames/scene_id"] == 0 and rec["persons/track_id"] == track
    ]


def test_joint_tree_is_the_limb_tree() -> None:
    order, parents = joint_tree()
    assert sorted(order) == list(range(NUM_JOINTS)) and order[0] == ROOT_JOINT and parents[0] == -1
    assert all(0 <= p < i for i, p in enumerate(parents[1:], start=1))  # parents precede children
    limbs = {frozenset(limb) for limb in LIMBS}
    assert all(frozenset((order[i], order[p])) in limbs for i, p in enumerate(parents) if p >= 0)
    paths = joint_paths()
    assert paths[order.index(JOINT_NAMES.index("neck"))] == "hip_center/spine_center/neck"


def test_stage_metadata_and_prims(stage_path: Path) -> None:
    stage = Usd.Stage.Open(str(stage_path))
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == FPS
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 6)
    assert stage.GetPrimAtPath("/World/Camera").GetTypeName() == "Camera"
    for track in (0, 1):
        base = f"/World/People/track_{track}"
        assert stage.GetPrimAtPath(base).IsA(UsdSkel.Root)
        skel = UsdSkel.Skeleton(stage.GetPrimAtPath(f"{base}/Skeleton"))
        assert len(skel.GetJointsAttr().Get()) == NUM_JOINTS
        assert UsdSkel.Topology(skel.GetJointsAttr().Get()).Validate()[0]
        anim = UsdSkel.Animation(stage.GetPrimAtPath(f"{base}/Animation"))
        assert UsdSkel.BindingAPI(skel.GetPrim()).GetAnimationSourceRel().GetTargets() == [anim.GetPath()]
        assert stage.GetPrimAtPath(f"{base}/Joints").IsA(UsdGeom.Points)
        assert stage.GetPrimAtPath(f"{base}/Limbs").IsA(UsdGeom.BasisCurves)
    samples = UsdSkel.Animation(stage.GetPrimAtPath("/World/People/track_0/Animation")).GetTranslationsAttr()
    assert samples.GetTimeSamples() == [float(t) for t in SCENE0_FRAME_INDEX]
    track1 = UsdSkel.Animation(stage.GetPrimAtPath("/World/People/track_1/Animation")).GetTranslationsAttr()
    assert track1.GetTimeSamples() == [0.0, 2.0, 6.0]  # absent from the third frame (frame_index 4)
    vis = UsdGeom.Imageable(stage.GetPrimAtPath("/World/People/track_1")).GetVisibilityAttr()
    assert vis.Get(4) == UsdGeom.Tokens.invisible and vis.Get(2) == UsdGeom.Tokens.inherited
    assert UsdGeom.Camera(stage.GetPrimAtPath("/World/Camera")).GetPrim().GetAttribute(
        "xformOp:transform"
    ).GetTimeSamples() == [float(t) for t in SCENE0_FRAME_INDEX]


def test_skeleton_joint_world_positions_match_dataset(stage_path: Path, hand_dataset: Path) -> None:
    stage = Usd.Stage.Open(str(stage_path))
    cache = UsdSkel.Cache()
    root = UsdSkel.Root(stage.GetPrimAtPath("/World/People/track_0"))
    cache.Populate(root, Usd.TraverseInstanceProxies())
    query = cache.GetSkelQuery(UsdSkel.Skeleton(stage.GetPrimAtPath("/World/People/track_0/Skeleton")))
    order, _ = joint_tree()
    records = _scene0_records(hand_dataset, 0)
    assert len(records) == 4
    for frame, rec in enumerate(records):
        t = float(SCENE0_FRAME_INDEX[frame])
        xforms = query.ComputeJointWorldTransforms(UsdGeom.XformCache(t))
        got = np.array([list(m.ExtractTranslation()) for m in xforms])
        want = np.array([_world_m(p, frame) for p in rec["persons/joints_3d_cam"][order]])
        np.testing.assert_allclose(got, want, atol=1e-3)
        points = UsdGeom.Points(stage.GetPrimAtPath("/World/People/track_0/Joints")).GetPointsAttr().Get(t)
        np.testing.assert_allclose(
            np.array(points), [_world_m(p, frame) for p in rec["persons/joints_3d_cam"]], atol=1e-3
        )
    # z up: the head is above the hip, about 0.78 m (canonical pose)
    head = want[order.index(JOINT_NAMES.index("head_upper"))]
    assert head[2] - want[0][2] == pytest.approx(0.78, abs=1e-3)


def test_camera_projects_joints_to_their_pixels(stage_path: Path, hand_dataset: Path) -> None:
    stage = Usd.Stage.Open(str(stage_path))
    cam = UsdGeom.Camera(stage.GetPrimAtPath("/World/Camera"))
    for rec in _scene0_records(hand_dataset, 1):
        t = float(rec["frames/frame_index"])
        frustum = cam.GetCamera(t).frustum
        view, proj = frustum.ComputeViewMatrix(), frustum.ComputeProjectionMatrix()
        slot = SCENE0_FRAME_INDEX.index(int(t))
        for p_cam, uv in zip(rec["persons/joints_3d_cam"], rec["persons/joints_2d"], strict=True):
            ndc = proj.Transform(view.Transform(Gf.Vec3d(*_world_m(p_cam, slot))))
            pix = ((ndc[0] + 1) / 2 * WIDTH, (1 - ndc[1]) / 2 * HEIGHT)
            np.testing.assert_allclose(pix, uv, atol=1e-3)


def test_camera_lens_keeps_fov_and_principal_point() -> None:
    K = np.array([[500.0, 0, 300.0], [0, 450.0, 260.0], [0, 0, 1]])
    lens = camera_lens(K, 640, 480)
    assert lens["horizontalAperture"] / lens["focalLength"] == pytest.approx(640 / 500)
    assert lens["verticalAperture"] / lens["focalLength"] == pytest.approx(480 / 450)
    assert lens["horizontalApertureOffset"] / lens["horizontalAperture"] == pytest.approx(20 / 640)
    assert lens["verticalApertureOffset"] / lens["verticalAperture"] == pytest.approx(20 / 480)


def test_second_scene_and_binary_output(hand_dataset: Path, tmp_path: Path) -> None:
    out = tmp_path / "s.usdc"
    result = export_usd(hand_dataset, SCENE1_ID, out)
    assert result.frames == 2 and result.tracks == (0,)
    stage = Usd.Stage.Open(str(out))
    assert UsdSkel.Animation(
        stage.GetPrimAtPath("/World/People/track_0/Animation")
    ).GetTranslationsAttr().GetTimeSamples() == [0.0, 1.0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.usdc"]  # no temporary file left


def test_cli_default_fps_and_errors(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    ds = make_dataset(tmp_path / "ds", frames=4, persons_per_frame=1, shards=2)  # manifest config has no fps
    assert main(["export", "usd", str(ds), "--scene", "1", "--out", str(tmp_path / "a.usda")]) == 0
    assert "30 fps" in capsys.readouterr().out
    assert Usd.Stage.Open(str(tmp_path / "a.usda")).GetTimeCodesPerSecond() == 30.0
    assert main(["export", "usd", str(ds), "--scene", "7", "--out", str(tmp_path / "b.usda")]) == 1
    err = capsys.readouterr().err
    assert "scene 7 not found" in err and "scenes: 0, 1" in err
    assert not (tmp_path / "b.usda").exists()
    assert main(["export", "usd", str(tmp_path / "nope"), "--scene", "0", "--out", str(tmp_path / "c.usda")]) == 1
    assert "dataset directory not found" in capsys.readouterr().err
    assert main(["export", "usd", str(ds), "--scene", "0", "--out", str(tmp_path / "c.txt")]) == 1
    assert ".usda" in capsys.readouterr().err


def test_stage_passes_usd_validators(stage_path: Path) -> None:
    from pxr import UsdValidation

    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    names = {v.GetMetadata().name for v in validators}
    assert {"usdSkelValidators:SkelBindingApiAppliedValidator", "usdGeomValidators:StageMetadataChecker"} <= names
    errors = UsdValidation.ValidationContext(validators).Validate(Usd.Stage.Open(str(stage_path)))
    assert [e.GetMessage() for e in errors] == []
