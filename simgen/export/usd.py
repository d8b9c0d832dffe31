"""`simgen export usd`: one episode (scene) of a PedRec dataset as a USD stage.

World: the dataset's world frame (z up) in metres (``metersPerUnit = 1``, ``upAxis = Z``). Time codes are the
frames' ``frame_index`` at the dataset's fps (``manifest["config"]["fps"]``, else 30).

Per track ``/World/People/track_<id>`` (a UsdSkel.Root) holds:
- ``Skeleton``: the 26 PedRec joints as a UsdSkel.Skeleton whose hierarchy is the PedRec limb tree rooted at
  hip_center (joint order: breadth first from the root, so parents precede children; the custom attribute
  ``pedrec:jointIndices`` gives each USD joint's PedRec index),
- ``Animation``: a UsdSkel.Animation bound to it; every joint's local transform is a pure translation (the offset
  from its parent), so the joint's skeleton-space (= world) position is exactly its labelled 3D position,
- ``Joints`` (UsdGeom.Points, in PedRec joint order) and ``Limbs`` (UsdGeom.BasisCurves) with the same positions,
  for viewers that do not draw skeletons.
Frames where a track is absent make its root invisible. ``/World/Camera`` is a UsdGeom.Camera with the frame's
pose and the focal length, apertures and aperture offsets that reproduce K.
"""

from __future__ import annotations

import os
import uuid
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pedrec.atomic import check_output_file
from pedrec.dataset.reader import DatasetReader
from pedrec.geometry import MUJOCO_CAM_TO_PEDREC
from pedrec.skeleton import JOINT_NAMES, LIMBS, NUM_JOINTS, ROOT_JOINT
from simgen.export.common import open_reader

DEFAULT_FPS = 30.0
#: Sensor width the USD camera apertures are expressed on (a 36 mm full-frame back); only ratios matter.
SENSOR_WIDTH = 36.0


@dataclass(frozen=True)
class UsdExportResult:
    path: Path
    scene_id: int
    frames: int
    tracks: tuple[int, ...]
    fps: float
    time_codes: tuple[int, int]


def joint_tree() -> tuple[list[int], list[int]]:
    """(order, parents): PedRec joint indices breadth first from hip_center over LIMBS, and each one's parent
    position in `order` (-1 for the root)."""
    neighbours: dict[int, list[int]] = {j: [] for j in range(NUM_JOINTS)}
    for a, b in LIMBS:
        neighbours[a].append(b)
        neighbours[b].append(a)
    order, parent_of = [ROOT_JOINT], {ROOT_JOINT: -1}
    queue = deque([ROOT_JOINT])
    while queue:
        j = queue.popleft()
        for k in sorted(neighbours[j]):
            if k not in parent_of:
                parent_of[k] = j
                order.append(k)
                queue.append(k)
    if len(order) != NUM_JOINTS:
        raise ValueError("the PedRec limbs do not connect all joints into one tree")
    pos = {j: i for i, j in enumerate(order)}
    return order, [-1 if parent_of[j] < 0 else pos[parent_of[j]] for j in order]


def joint_paths() -> list[str]:
    """UsdSkel joint paths (e.g. 'hip_center/spine_center/neck'), in :func:`joint_tree` order."""
    order, parents = joint_tree()
    paths: list[str] = []
    for j, p in zip(order, parents, strict=True):
        paths.append(JOINT_NAMES[j] if p < 0 else f"{paths[p]}/{JOINT_NAMES[j]}")
    return paths


def dataset_fps(manifest: dict, source: str | os.PathLike = "manifest.json") -> float:
    """The frame rate frame_index counts at: manifest config 'fps' when present, else 30."""
    fps = (manifest.get("config") or {}).get("fps")
    if fps is None:
        return DEFAULT_FPS
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 0 < fps < float("inf"):
        raise ValueError(f"{source}: config.fps must be a positive number (got {fps!r})")
    return float(fps)


def camera_to_world_m(cam_to_world_mm: np.ndarray) -> np.ndarray:
    """PedRec cam_to_world (mm; camera z forward) -> 4x4 pose of a USD camera (looks along -z) in metres."""
    m = np.eye(4)
    m[:3, :3] = np.asarray(cam_to_world_mm, float)[:3, :3] @ MUJOCO_CAM_TO_PEDREC
    m[:3, 3] = np.asarray(cam_to_world_mm, float)[:3, 3] / 1000.0
    return m


def joints_world_m(joints_3d_cam_mm: np.ndarray, cam_to_world_mm: np.ndarray) -> np.ndarray:
    """Camera-frame joints (..., 3) in mm -> world positions in metres."""
    c = np.asarray(cam_to_world_mm, float)
    return (np.asarray(joints_3d_cam_mm, float) @ c[:3, :3].T + c[:3, 3]) / 1000.0


def camera_lens(K: np.ndarray, width: int, height: int) -> dict[str, float]:
    """USD camera focal length, apertures and aperture offsets (one unit: the SENSOR_WIDTH back) for K."""
    K = np.asarray(K, float)
    pitch = SENSOR_WIDTH / width  # sensor units per pixel along x
    fx, fy, cx, cy = K[0, 0], K[1, 1], K[0, 2], K[1, 2]
    focal = fx * pitch
    pitch_y = focal / fy  # non-square pixels: the vertical pitch keeps fy
    return {
        "focalLength": focal,
        "horizontalAperture": width * pitch,
        "verticalAperture": height * pitch_y,
        # The principal point (cx, cy) sits on the optical axis; the film window shifts to put it there.
        "horizontalApertureOffset": (width / 2.0 - cx) * pitch,
        "verticalApertureOffset": (cy - height / 2.0) * pitch_y,
    }


def _scene_frames(reader: DatasetReader, scene_id: int) -> np.ndarray:
    scenes = reader.read_field("frames/scene_id")
    frames = np.flatnonzero(scenes == scene_id)
    if len(frames) == 0:
        known = sorted(int(s) for s in np.unique(scenes))
        shown = ", ".join(map(str, known[:20])) + (" ..." if len(known) > 20 else "")
        raise ValueError(f"scene {scene_id} not found in {reader.root}; scenes: {shown or 'none'}")
    return frames


def export_usd(root: str | os.PathLike, scene_id: int, out: str | os.PathLike) -> UsdExportResult:
    """Write scene `scene_id` of the dataset at `root` as a USD stage `out` (.usda or .usdc/.usd), atomically."""
    from pxr import Gf, Sdf, Usd, UsdGeom, UsdSkel, Vt

    check_output_file(out, "USD stage")
    reader = open_reader(root)
    try:
        frames = _scene_frames(reader, int(scene_id))
        fps = dataset_fps(reader.manifest, reader.root / "manifest.json")
        frame_index = reader.read_field("frames/frame_index")[frames].astype(np.int64)
        if len(np.unique(frame_index)) != len(frame_index):
            raise ValueError(f"{reader.root}: scene {scene_id} has repeated frame_index values")
        K = reader.read_field("frames/K")[frames]
        c2w = reader.read_field("frames/cam_to_world")[frames]
        width = reader.read_field("frames/width")[frames]
        height = reader.read_field("frames/height")[frames]
        rec_frame = reader.read_field("persons/frame")
        keep = np.isin(rec_frame, frames)
        rec_frame = rec_frame[keep]
        tracks = reader.read_field("persons/track_id")[keep]
        joints_cam = reader.read_field("persons/joints_3d_cam")[keep]
        actions = reader.read_field("persons/action")[keep]
        action_names = [reader.action_name(int(a)) for a in actions]
        dataset_name = reader.root.name
    finally:
        reader.close()
    slot = {int(f): i for i, f in enumerate(frames)}  # global frame -> position in the scene
    times = [float(t) for t in frame_index]

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    # A unique temporary name: Sdf keeps saved layers registered by path for the life of the process.
    tmp = out.with_name(f".{out.stem}.tmp{os.getpid()}_{uuid.uuid4().hex[:8]}{out.suffix}")
    stage = Usd.Stage.CreateNew(str(tmp))
    try:
        UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
        UsdGeom.SetStageMetersPerUnit(stage, 1.0)
        stage.SetTimeCodesPerSecond(fps)
        stage.SetFramesPerSecond(fps)
        stage.SetStartTimeCode(min(times))
        stage.SetEndTimeCode(max(times))
        world = UsdGeom.Xform.Define(stage, "/World")
        stage.SetDefaultPrim(world.GetPrim())
        stage.GetRootLayer().customLayerData = {
            "pedrec:dataset": dataset_name,
            "pedrec:sceneId": int(scene_id),
            "pedrec:fps": fps,
        }

        cam = UsdGeom.Camera.Define(stage, "/World/Camera")
        cam.CreateClippingRangeAttr(Gf.Vec2f(0.05, 1000.0))
        xf = cam.AddTransformOp()
        lens_attrs = {name: cam.GetPrim().GetAttribute(name) for name in camera_lens(K[0], width[0], height[0])}
        for i, t in enumerate(times):
            xf.Set(Gf.Matrix4d(camera_to_world_m(c2w[i]).T.tolist()), t)
            for name, value in camera_lens(K[i], int(width[i]), int(height[i])).items():
                lens_attrs[name].Set(float(value), t)

        UsdGeom.Scope.Define(stage, "/World/People")
        order, parent_list = joint_tree()
        parents = np.array(parent_list)
        paths = Vt.TokenArray(joint_paths())
        limb_idx = np.array(LIMBS, dtype=np.int64).ravel()
        for track in sorted(int(t) for t in np.unique(tracks)):
            rows = np.flatnonzero(tracks == track)
            rows = rows[np.argsort([slot[int(rec_frame[r])] for r in rows])]
            base = f"/World/People/track_{track}"
            skel_root = UsdSkel.Root.Define(stage, base)
            skel_root.GetPrim().CreateAttribute("pedrec:trackId", Sdf.ValueTypeNames.Int).Set(track)
            skel = UsdSkel.Skeleton.Define(stage, f"{base}/Skeleton")
            skel.CreateJointsAttr(paths)
            skel.GetPrim().CreateAttribute("pedrec:jointIndices", Sdf.ValueTypeNames.IntArray).Set(Vt.IntArray(order))
            anim = UsdSkel.Animation.Define(stage, f"{base}/Animation")
            anim.CreateJointsAttr(paths)
            UsdSkel.BindingAPI.Apply(skel.GetPrim()).CreateAnimationSourceRel().SetTargets([anim.GetPath()])
            points = UsdGeom.Points.Define(stage, f"{base}/Joints")
            points.CreateWidthsAttr(Vt.FloatArray([0.04] * NUM_JOINTS))
            curves = UsdGeom.BasisCurves.Define(stage, f"{base}/Limbs")
            curves.CreateTypeAttr(UsdGeom.Tokens.linear)
            curves.CreateCurveVertexCountsAttr(Vt.IntArray([2] * len(LIMBS)))
            curves.CreateWidthsAttr(Vt.FloatArray([0.02]))
            curves.SetWidthsInterpolation(UsdGeom.Tokens.constant)
            action_attr = skel_root.GetPrim().CreateAttribute("pedrec:action", Sdf.ValueTypeNames.String)
            vis = skel_root.CreateVisibilityAttr()
            translations, rotations, scales = (
                anim.CreateTranslationsAttr(),
                anim.CreateRotationsAttr(),
                anim.CreateScalesAttr(),
            )
            identity_rot = Vt.QuatfArray([Gf.Quatf(1.0, 0.0, 0.0, 0.0)] * NUM_JOINTS)
            scales.Set(Vt.Vec3hArray([Gf.Vec3h(1.0, 1.0, 1.0)] * NUM_JOINTS))
            rotations.Set(identity_rot)
            present = set()
            first_local = None
            for r in rows:
                i = slot[int(rec_frame[r])]
                t = times[i]
                present.add(i)
                pw = joints_world_m(joints_cam[r], c2w[i])[order]  # (26, 3) world metres, USD joint order
                local = pw.copy()
                local[1:] = pw[1:] - pw[parents[1:]]
                if first_local is None:
                    first_local, first_world = local, pw
                translations.Set(Vt.Vec3fArray.FromNumpy(local.astype(np.float32)), t)
                pedrec_order = joints_world_m(joints_cam[r], c2w[i]).astype(np.float32)
                points.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(pedrec_order), t)
                curves.GetPointsAttr().Set(Vt.Vec3fArray.FromNumpy(pedrec_order[limb_idx]), t)
                action_attr.Set(action_names[r], t)
                vis.Set(UsdGeom.Tokens.inherited, t)
            for i, t in enumerate(times):
                if i not in present:
                    vis.Set(UsdGeom.Tokens.invisible, t)
            skel.CreateRestTransformsAttr(Vt.Matrix4dArray([_translation(Gf, p) for p in first_local]))
            skel.CreateBindTransformsAttr(Vt.Matrix4dArray([_translation(Gf, p) for p in first_world]))
        stage.GetRootLayer().Save()
        del stage
        os.replace(tmp, out)
    finally:
        if tmp.exists():
            tmp.unlink()
    return UsdExportResult(
        out,
        int(scene_id),
        len(frames),
        tuple(sorted(int(t) for t in np.unique(tracks))),
        fps,
        (int(min(times)), int(max(times))),
    )


def _translation(Gf, p: np.ndarray):  # noqa: ANN001, ANN202 - pxr types are imported lazily
    m = Gf.Matrix4d(1.0)
    m.SetTranslateOnly(Gf.Vec3d(*map(float, p)))
    return m
