"""Actors of an episode: a body, an appearance and a motion retargeted onto the body, placed in the world."""

from __future__ import annotations

import functools
import os
from pathlib import Path

import numpy as np

from simgen.humanoid.bodies import Body
from simgen.humanoid.joints import HINGE_NAMES
from simgen.mocap import quaternion as quat
from simgen.mocap.clip import Clip
from simgen.mocap.sources import read_clip_file

CLIP_SUFFIXES = (".bvh", ".amc")
RENDER_IK_STEPS = 2  # IK steps per rendered frame (warm-started from the previous one)
RENDER_IK_FIRST_STEPS = 12


def place(qpos: np.ndarray, yaw_deg: float, offset: np.ndarray) -> np.ndarray:
    """Rotate a trajectory (T, ACTOR_NQ) about world z by `yaw_deg` and then translate it by `offset` (m)."""
    q = np.array(qpos, dtype=np.float64, copy=True)
    a = np.radians(yaw_deg)
    c, s = np.cos(a), np.sin(a)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    q[:, :3] = q[:, :3] @ R.T + np.asarray(offset, dtype=np.float64)
    qz = np.array([np.cos(a / 2), 0.0, 0.0, np.sin(a / 2)])
    q[:, 3:7] = quat.multiply(qz, q[:, 3:7])
    return q


def find_clips(paths: list[str]) -> list[Path]:
    """Clip files named in `paths` (files, or folders searched recursively), sorted for determinism."""
    out: list[Path] = []
    for p in paths:
        path = Path(os.path.expanduser(p))
        if path.is_dir():
            out += sorted(f for f in path.rglob("*") if f.suffix.lower() in CLIP_SUFFIXES)
        elif path.is_file():
            if path.suffix.lower() not in CLIP_SUFFIXES:
                raise ValueError(f"{path}: not a BVH or AMC clip")
            out.append(path)
        else:
            raise FileNotFoundError(f"clip path not found: {path}")
    return out


@functools.lru_cache(maxsize=32)
def scenario_clip(path: str, fps: float) -> Clip:
    """A scenario's BVH or ASF/AMC clip file (``simgen.mocap.sources.read_clip_file``) resampled to ``fps``; read
    once per process."""
    clip = read_clip_file(path)
    return clip.resample(fps) if abs(clip.fps - fps) > 1e-6 else clip


def retarget_frames(clip: Clip, body: Body, frames: np.ndarray) -> np.ndarray:
    """qpos (T, ACTOR_NQ) of `body` following `clip` at the given clip frame indices (clip world, z up).

    Frames may repeat (a clip shorter than the episode holds its last pose): each distinct frame is solved once,
    in increasing order, as the IK warm start needs.
    """
    from simgen.retarget import retarget_clip

    frames = np.asarray(frames, dtype=np.int64)
    distinct = np.unique(frames)
    z_up = clip.to_z_up() if clip.up_axis != "z" else clip
    # Fewer IK steps than retarget_clip's defaults: the labels come from the humanoid's own pose, so a
    # millimetre more or less of fidelity to the clip does not change their exactness, only the render speed.
    qpos = retarget_clip(
        z_up, body, rig="auto", frames=distinct, iterations=RENDER_IK_STEPS, first_iterations=RENDER_IK_FIRST_STEPS
    ).qpos
    return qpos[np.searchsorted(distinct, frames)]


def add_head_motion(
    qpos: np.ndarray,
    rng: np.random.Generator,
    times: np.ndarray,
    yaw_deg: float = 60.0,
    pitch_down_deg: float = 40.0,
    pitch_up_deg: float = 25.0,
    limits: dict[str, tuple[float, float]] | None = None,
) -> np.ndarray:
    """Overlay looking around on a trajectory: smooth head yaw (checking traffic) and pitch (phone, sky).

    Keeps the body motion; only the neck and head hinges change, within their limits (degrees)."""
    q = np.array(qpos, copy=True)
    duration = max(float(times[-1] - times[0]), 1e-3)
    keys = np.linspace(times[0], times[-1], max(2, int(duration / 1.2) + 2))
    yaw = rng.uniform(-yaw_deg, yaw_deg, keys.size)
    pitch = rng.uniform(-pitch_up_deg, pitch_down_deg, keys.size)  # positive flexes forward (looks down)
    yaw_t = np.radians(np.interp(times, keys, yaw))
    pitch_t = np.radians(np.interp(times, keys, pitch))
    for name, value, share in (
        ("head_rot", yaw_t, 0.3),
        ("neck_rot", yaw_t, 0.7),
        ("head_flex", pitch_t, 0.5),
        ("neck_flex", pitch_t, 0.5),
    ):
        k = 7 + HINGE_NAMES.index(name)
        new = q[:, k] + share * value
        if limits and name in limits:
            lo, hi = np.radians(limits[name])
            new = np.clip(new, lo, hi)
        q[:, k] = new
    return q
