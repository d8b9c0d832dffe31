"""Retargeting of mocap clips onto the parametric humanoid: rig maps, bone-length scaling, mink IK, ground contact.

traj = retarget_clip(clip, body, rig="auto", frames=np.arange(0, clip.num_frames, 4))
traj.qpos  # (T, ACTOR_NQ) for one actor, Z up, metres, feet on z = 0
"""

from __future__ import annotations

import time

import numpy as np

from pedrec.skeleton import JOINT_NAMES
from simgen.humanoid.bodies import Body, body_to_dict
from simgen.mocap.clip import Clip
from simgen.retarget.ground import ground_offsets
from simgen.retarget.mapping import RigMap, RigMapError, detect_rig, get_rig, known_rigs, load_rig_map
from simgen.retarget.trajectory import Trajectory

__all__ = [
    "RigMap",
    "RigMapError",
    "Trajectory",
    "detect_rig",
    "get_rig",
    "known_rigs",
    "load_rig_map",
    "retarget_clip",
    "REPORT_KEYS",
]

#: Keys every retargeting report has.
REPORT_KEYS: tuple[str, ...] = (
    "frames",
    "fps",
    "mean_joint_error_mm",
    "max_joint_error_mm",
    "foot_penetration_mm",
    "pelvis_orientation_error_deg",
    "head_orientation_error_deg",
    "frames_per_second",
)


def _rotation_angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Geodesic angle (degrees) between rotation matrices a and b, (T, 3, 3) each."""
    tr = np.einsum("tij,tij->t", a, b)  # trace(a^T b)
    return np.degrees(np.arccos(np.clip((tr - 1.0) / 2.0, -1.0, 1.0)))


def _vector_angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    cos = np.einsum("ti,ti->t", a, b) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))


def _check_frames(frames: np.ndarray | None, n: int) -> np.ndarray:
    if frames is None:
        return np.arange(n)
    f = np.asarray(frames)
    if f.ndim != 1 or f.size == 0 or not np.issubdtype(f.dtype, np.integer):
        raise ValueError("frames must be a non-empty 1-D array of integer clip frame indices")
    if f.min() < 0 or f.max() >= n:
        raise ValueError(f"frames must lie in [0, {n - 1}], got [{f.min()}, {f.max()}]")
    if np.any(np.diff(f) <= 0):
        raise ValueError("frames must be strictly increasing (each solve warm-starts from the previous frame)")
    return f.astype(np.int64)


def retarget_clip(
    clip: Clip,
    body: Body,
    rig: str | RigMap = "auto",
    frames: np.ndarray | None = None,
    iterations: int = 3,
    first_iterations: int = 25,
) -> Trajectory:
    """Retarget ``clip`` onto a humanoid with ``body`` (lofted ``BodyParams`` or an ``AnnyBody``).

    rig: "auto" (detect by joint names), a known rig name (`known_rigs`), a rig map YAML path or a `RigMap`;
    frames: clip frame indices to solve (strictly increasing), default all; iterations: IK steps per frame after
    the first, which gets ``first_iterations``. Returns the `Trajectory` with its quality report.
    """
    from simgen.retarget import ik
    from simgen.retarget.targets import source_targets

    if iterations < 1 or first_iterations < 1:
        raise ValueError("iterations and first_iterations must be >= 1")
    rig_map = get_rig(rig, clip)
    resolved = rig_map.resolve(clip)
    idx = _check_frames(frames, clip.num_frames)
    t_build = time.perf_counter()
    model = ik.ik_model(body)
    human = ik.humanoid_rest(model)
    t0 = time.perf_counter()
    targets = source_targets(clip.to_z_up(), resolved, human, idx)
    res = ik.solve(model, targets, iterations=iterations, first_iterations=first_iterations)
    times = idx / clip.fps
    base, lift = ground_offsets(res.lowest_z, times)
    offsets = base + lift
    qpos = res.qpos.copy()
    qpos[:, 2] += offsets
    sites = res.sites.copy()
    sites[:, :, 2] += offsets[:, None]
    elapsed = time.perf_counter() - t0

    mapped = [j for j in JOINT_NAMES if j in targets.positions]
    cols = [JOINT_NAMES.index(j) for j in mapped]
    # the source's own floor (base) moves the targets too; only the anti-penetration lift counts as error
    shift = np.zeros((len(idx), 1, 3))
    shift[:, 0, 2] = base
    tgt = np.stack([targets.positions[j] for j in mapped], axis=1) + shift
    err = np.linalg.norm(sites[:, cols] - tgt, axis=-1) * 1000.0
    uni = np.stack([targets.uniform[j] for j in mapped], axis=1) + shift
    err_uniform = np.linalg.norm(sites[:, cols] - uni, axis=-1) * 1000.0
    pel_err = _rotation_angle_deg(res.pelvis, targets.frames["pelvis"])
    head_err = _rotation_angle_deg(res.head, targets.frames["head"])
    step = float(np.median(np.diff(idx))) if len(idx) > 1 else 1.0
    report = {
        "frames": int(len(idx)),
        "fps": float(clip.fps / step),
        "mean_joint_error_mm": float(err.mean()),
        "max_joint_error_mm": float(err.max()),
        "foot_penetration_mm": float(max(0.0, -float((res.lowest_z + offsets).min())) * 1000.0),
        "pelvis_orientation_error_deg": float(pel_err.mean()),
        "head_orientation_error_deg": float(head_err.mean()),
        "frames_per_second": float(len(idx) / max(elapsed, 1e-9)),
        "clip": clip.name,
        "rig": rig_map.name,
        "source_fps": float(clip.fps),
        "source_frames": int(clip.num_frames),
        "mapped_joints": mapped,
        "per_joint_mean_error_mm": {j: float(err[:, i].mean()) for i, j in enumerate(mapped)},
        "mean_joint_error_uniform_scale_mm": float(err_uniform.mean()),
        "scale": targets.scale,
        "ground_offset_mm": float(base.mean() * 1000.0),
        "ground_offset_range_mm": float(np.ptp(base) * 1000.0),
        "max_ground_lift_mm": float(lift.max() * 1000.0),
        "body_forward_error_deg": float(
            _vector_angle_deg(res.pelvis[:, :, 0], targets.frames["pelvis"][:, :, 0]).mean()
        ),
        "head_forward_error_deg": float(_vector_angle_deg(res.head[:, :, 0], targets.frames["head"][:, :, 0]).mean()),
        "max_pelvis_orientation_error_deg": float(pel_err.max()),
        "max_head_orientation_error_deg": float(head_err.max()),
        "ik_iterations": [int(first_iterations), int(iterations)],
        "model_build_s": float(t0 - t_build),
    }
    return Trajectory(
        qpos=qpos,
        fps=report["fps"],
        times=times,
        rig=rig_map.name,
        report=report,
        frames=idx,
        landmarks=sites,
        body=body_to_dict(body),
    )
