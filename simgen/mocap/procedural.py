"""Built-in procedural motions on the rig of `simgen.mocap.rig` (Z-up, metres, facing +x at rest); no files needed.

Every generator is ``fn(seed=0, duration=..., fps=30.0, **params) -> Clip`` and is listed in `MOTIONS`; the clip's
``action`` names what it shows. Legs are placed by analytic two-link IK so stance feet stay on the ground; the root
(Hips) yaw is exactly the walking direction (no pelvis twist), so the body heading of a frame is the root's yaw.
Run ``python -m simgen.mocap.procedural --out mocap/`` to write every motion as BVH.
"""

from __future__ import annotations

import argparse
import functools
from collections.abc import Callable
from pathlib import Path

import numpy as np

from simgen.mocap import quaternion as quat
from simgen.mocap import rig
from simgen.mocap.clip import Clip

_X = np.array([1.0, 0.0, 0.0])
_Y = np.array([0.0, 1.0, 0.0])
_Z = np.array([0.0, 0.0, 1.0])
_AXIS = {"x": _X, "y": _Y, "z": _Z}


def _rx(a) -> np.ndarray:
    return quat.from_axis_angle(_X, a)


def _ry(a) -> np.ndarray:
    return quat.from_axis_angle(_Y, a)


def _rz(a) -> np.ndarray:
    return quat.from_axis_angle(_Z, a)


def _mul(*qs: np.ndarray) -> np.ndarray:
    out = qs[0]
    for q in qs[1:]:
        out = quat.multiply(out, q)
    return out


def _inv(q: np.ndarray) -> np.ndarray:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _smooth(w: np.ndarray) -> np.ndarray:
    """Cosine ease 0 -> 1 on [0, 1] with zero slope at both ends."""
    return 0.5 - 0.5 * np.cos(np.pi * np.clip(w, 0.0, 1.0))


class _Pose:
    """Per-frame local rotations by joint name (identity unless set) and the root position."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.rot = np.tile(quat.IDENTITY, (n, len(rig.JOINT_NAMES), 1))
        self.root = np.tile([0.0, 0.0, rig.STANDING_ROOT_HEIGHT], (n, 1))

    def set(self, name: str, q: np.ndarray) -> None:
        self.rot[:, rig.JOINT_INDEX[name]] = np.broadcast_to(q, (self.n, 4))

    def then(self, name: str, q: np.ndarray) -> None:
        """Compose ``q`` after the joint's current local rotation (applied in the joint's frame)."""
        k = rig.JOINT_INDEX[name]
        self.rot[:, k] = quat.multiply(self.rot[:, k], np.broadcast_to(q, (self.n, 4)))

    def clip(self, fps: float, action: str, name: str, meta: dict | None = None) -> Clip:
        return Clip(
            joint_names=list(rig.JOINT_NAMES),
            parents=rig.PARENTS,
            offsets=rig.OFFSETS,
            rotations=quat.canonical(quat.normalize(self.rot)),
            root_translation=self.root,
            fps=fps,
            source_unit="m",
            up_axis="z",
            end_sites=rig.END_SITES,
            action=action,
            name=name,
            meta=dict(meta or {}, limits_deg=rig.limits(), generator=name),
        )


def _frames(duration: float, fps: float) -> np.ndarray:
    if not duration > 0 or not fps > 0:
        raise ValueError(f"duration and fps must be positive, got {duration}, {fps}")
    return np.arange(max(2, int(round(duration * fps)) + 1)) / fps


def _style(seed: int, style: float) -> dict[str, float]:
    """Per-person style factors drawn from the seed; ``style`` = 0 gives the neutral person."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=8) * float(style)
    return {
        "arm": 1.0 + 0.3 * u[0],
        "elbow": np.deg2rad(15.0 + 10.0 * u[1]),
        "lean": np.deg2rad(4.0 + 3.0 * u[2]),
        "width": 0.09 + 0.02 * u[3],
        "head_pitch": np.deg2rad(4.0 * u[4]),
        "twist": np.deg2rad(6.0 * (1.0 + 0.5 * u[5])),
        "phase": float(rng.uniform(0.0, 2 * np.pi)),
        "head_noise_seed": int(rng.integers(0, 2**31 - 1)),
        "abduct": np.deg2rad(5.0 + 3.0 * u[6]),
    }


def _smooth_noise(t: np.ndarray, seed: int, amp: float, hz: float = 0.3) -> np.ndarray:
    """A smooth zero-mean signal (sum of three random sinusoids) with peak about ``amp``."""
    rng = np.random.default_rng(seed)
    f = hz * rng.uniform(0.5, 1.5, 3)
    ph = rng.uniform(0, 2 * np.pi, 3)
    return amp / 3.0 * np.sum(np.sin(2 * np.pi * f[:, None] * t[None] + ph[:, None]), axis=0)


def _leg_ik(pose: _Pose, side: str, hip: np.ndarray, ankle: np.ndarray, heading: np.ndarray) -> None:
    """Set hip, knee and ankle rotations so the ankle reaches ``ankle`` (world) with the foot flat along heading."""
    ch, sh = np.cos(heading), np.sin(heading)
    d = ankle - hip
    dx = ch * d[:, 0] + sh * d[:, 1]
    dy = -sh * d[:, 0] + ch * d[:, 1]
    dz = d[:, 2]
    h = np.hypot(dy, dz)
    roll = np.arctan2(dy, -dz)
    l1, l2 = rig.THIGH, rig.SHANK
    dist = np.clip(np.hypot(dx, h), abs(l1 - l2) + 1e-6, (l1 + l2) * (1 - 1e-9))
    alpha = np.arccos(np.clip((l1**2 + dist**2 - l2**2) / (2 * l1 * dist), -1, 1))
    knee = np.pi - np.arccos(np.clip((l1**2 + l2**2 - dist**2) / (2 * l1 * l2), -1, 1))
    beta = np.arctan2(-dx, h)
    pitch = beta - alpha
    root_q = pose.rot[:, 0]
    thigh_global = _mul(_rz(heading), _rx(roll), _ry(pitch))
    pose.set(f"{side}UpLeg", _mul(_inv(root_q), thigh_global))
    pose.set(f"{side}Leg", _ry(knee))
    pose.set(f"{side}Foot", _mul(_ry(-(pitch + knee)), _rx(-roll)))


def _hip_positions(pose: _Pose, heading: np.ndarray) -> dict[str, np.ndarray]:
    """World positions of the hip joints for a root yawed by ``heading`` (the root has no roll or pitch)."""
    out = {}
    for side in ("Left", "Right"):
        off = rig.OFFSETS[rig.JOINT_INDEX[f"{side}UpLeg"]]
        c, sn = np.cos(heading), np.sin(heading)
        world = np.stack([c * off[0] - sn * off[1], sn * off[0] + c * off[1], np.full_like(c, off[2])], 1)
        out[side] = pose.root + world
    return out


_BALL = rig.OFFSETS[rig.JOINT_INDEX["LeftToeBase"]]  # ankle -> ball of the foot (ToeBase joint), rest frame
_BALL_HEIGHT = rig.ANKLE_HEIGHT + _BALL[2]  # ball above the ground when the foot is flat
_LEAD = 0.4  # share of the stance excursion that the ankle lands ahead of the hip
_HEEL_OFF = 0.55  # share of stance after which the heel rises (the foot rolls over the ball)


def _locomotion(
    t: np.ndarray,
    root_xy: np.ndarray,
    heading: np.ndarray,
    phase: np.ndarray,
    extent: float,
    duty: float,
    lift: float,
    st: dict[str, float],
    arm_deg: float,
    elbow_extra_deg: float = 0.0,
    lean_extra_deg: float = 0.0,
    heel_off_deg: float = 0.0,
    root_cap: float = rig.STANDING_ROOT_HEIGHT,
) -> _Pose:
    """Legs, pelvis height, torso and arms of a gait. ``phase`` (radians) advances 2 pi per stride; a stance foot
    travels ``extent`` metres backwards under the body, for the last 45% of stance rolling over the ball of the foot
    up to ``heel_off_deg``; swing lifts it by ``lift``. The pelvis is the highest (at most ``root_cap``) that lets
    both legs reach, which gives the gait's vertical bob."""
    n = t.size
    pose = _Pose(n)
    pose.set("Hips", _rz(heading))
    ch, sh = np.cos(heading), np.sin(heading)
    beta_max = np.deg2rad(heel_off_deg)
    legs = {}
    for side, off in (("Left", 0.0), ("Right", np.pi)):
        u = np.mod(phase + off, 2 * np.pi) / (2 * np.pi)
        stance = u < duty
        v = np.where(stance, u / duty, 0.0)  # stance progress
        w = np.where(stance, 0.0, (u - duty) / (1.0 - duty))  # swing progress
        fore = np.where(stance, 1.0 - 2.0 * v, -1.0 + 2.0 * _smooth(w))  # +1 front .. -1 back
        heel = _smooth((v - _HEEL_OFF) / (1 - _HEEL_OFF))
        beta = beta_max * np.where(stance, heel, 1 - _smooth(w / 0.5))
        toe = np.where(stance, beta, beta * (1 - _smooth(w / 0.3)))  # toes stay flat on the ground in stance
        ball_x = _BALL[0] + extent * (_LEAD - 0.5) + 0.5 * extent * fore
        ball_z = _BALL_HEIGHT + np.where(stance, 0.0, lift * np.sin(np.pi * w))
        ax = ball_x - (_BALL[0] * np.cos(beta) + _BALL[2] * np.sin(beta))
        az = ball_z - (-_BALL[0] * np.sin(beta) + _BALL[2] * np.cos(beta))
        legs[side] = (ax, az, beta, toe, fore)
    reach = 0.998 * (rig.THIGH + rig.SHANK)
    dy = st["width"] - abs(rig.OFFSETS[rig.JOINT_INDEX["LeftUpLeg"], 1])  # step width vs hip width
    root_z = np.full(n, float(root_cap))
    for ax, az, *_ in legs.values():
        root_z = np.minimum(root_z, az + np.sqrt(reach**2 - ax**2 - dy**2) + rig.HIP_DROP)
    pose.root = np.column_stack([root_xy, root_z])
    hips = _hip_positions(pose, heading)
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        ax, az, beta, toe, _ = legs[side]
        base = root_xy + s * st["width"] * np.column_stack([-sh, ch])
        ankle = np.column_stack([base + ax[:, None] * np.column_stack([ch, sh]), az])
        _leg_ik(pose, side, hips[side], ankle, heading)
        pose.then(f"{side}Foot", _ry(beta))
        pose.set(f"{side}ToeBase", _ry(-toe))
    # torso: forward lean and counter-rotation of the thorax against the legs; head keeps facing the heading
    twist = st["twist"] * legs["Left"][4] * (1 if extent > 0 else 0)
    lean = st["lean"] + np.deg2rad(lean_extra_deg)
    pose.set("Spine", _ry(np.full(n, lean)))
    pose.set("Spine1", _rz(twist))
    pose.set("Neck", _mul(_rz(-twist), _ry(np.full(n, -0.7 * lean))))
    pose.set("Head", _ry(st["head_pitch"] + _smooth_noise(t, st["head_noise_seed"], np.deg2rad(3))))
    amp = np.deg2rad(arm_deg) * st["arm"]
    for side, s, other in (("Left", 1.0, "Right"), ("Right", -1.0, "Left")):
        fwd = legs[other][4] if extent > 0 else np.zeros(n)  # the arm swings with the opposite leg
        pose.set(f"{side}Arm", _mul(_rx(np.full(n, s * st["abduct"])), _ry(-amp * fwd)))
        flex = st["elbow"] + np.deg2rad(elbow_extra_deg) + 0.5 * amp * np.clip(fwd, 0, None)
        pose.set(f"{side}ForeArm", _ry(-flex))
    return pose


def walk(
    seed: int = 0,
    duration: float = 4.0,
    fps: float = 30.0,
    speed: float = 1.3,
    stride_length: float | None = None,
    arm_swing: float = 1.0,
    style: float = 0.3,
    heading_deg: float = 0.0,
) -> Clip:
    """Straight walk at ``speed`` m/s along ``heading_deg`` (0 = +x, counter-clockwise positive).

    stride_length: metres per full gait cycle (two steps), default from speed (~1.4 m at 1.3 m/s);
    arm_swing: multiplies the 20 deg shoulder swing; style: 0..1 size of the seed's per-person variation."""
    return _walk_like(seed, duration, fps, speed, stride_length, arm_swing, style, heading_deg, run=False)


def run(
    seed: int = 0,
    duration: float = 3.0,
    fps: float = 30.0,
    speed: float = 3.0,
    stride_length: float | None = None,
    arm_swing: float = 1.0,
    style: float = 0.3,
    heading_deg: float = 0.0,
) -> Clip:
    """Straight run (flight phase, duty factor 0.38) at ``speed`` m/s; parameters as `walk`."""
    return _walk_like(seed, duration, fps, speed, stride_length, arm_swing, style, heading_deg, run=True)


def _gait_params(speed: float, stride_length: float | None, run_: bool) -> tuple[float, float, float, float]:
    if not speed > 0:
        raise ValueError(f"speed must be positive, got {speed}")
    if stride_length is None:
        stride_length = (1.2 + 0.4 * speed) if run_ else 0.75 + 0.5 * speed
    if not stride_length > 0:
        raise ValueError(f"stride_length must be positive, got {stride_length}")
    duty = 0.38 if run_ else 0.6
    extent = min(duty * stride_length, 1.2)
    lift = 0.22 if run_ else 0.07
    return stride_length, duty, extent, lift


def _walk_like(seed, duration, fps, speed, stride_length, arm_swing, style, heading_deg, run) -> Clip:
    t = _frames(duration, fps)
    st = _style(seed, style)
    stride, duty, extent, lift = _gait_params(speed, stride_length, run)
    h = np.deg2rad(heading_deg)
    heading = np.full(t.size, h)
    root_xy = speed * t[:, None] * np.array([np.cos(h), np.sin(h)])
    phase = st["phase"] + 2 * np.pi * speed * t / stride
    arm = (35.0 if run else 20.0) * arm_swing
    pose = _locomotion(
        t, root_xy, heading, phase, extent, duty, lift, st, arm, elbow_extra_deg=70 if run else 0,
        lean_extra_deg=6 if run else 0, heel_off_deg=45 if run else 35, root_cap=0.955 if run else 0.975,
    )
    name = "run" if run else "walk"
    meta = {"speed": speed, "stride_length": stride, "heading_deg": heading_deg, "seed": seed}
    return pose.clip(fps, name, name, meta)


def walk_circle(
    seed: int = 0,
    duration: float = 6.0,
    fps: float = 30.0,
    radius: float = 3.0,
    speed: float = 1.2,
    clockwise: bool = False,
    arm_swing: float = 1.0,
    style: float = 0.3,
    start_angle_deg: float = 0.0,
) -> Clip:
    """Walk on a circle of ``radius`` m about the origin at uniform ``speed``; the root yaw is the tangent exactly.

    Seen from above (+z), counter-clockwise unless ``clockwise``; the walker starts at polar angle
    ``start_angle_deg``. Over a full lap the body heading covers every angle uniformly (SIM-Circle)."""
    if not radius > 0:
        raise ValueError(f"radius must be positive, got {radius}")
    t = _frames(duration, fps)
    st = _style(seed, style)
    stride, duty, extent, lift = _gait_params(speed, None, False)
    sign = -1.0 if clockwise else 1.0
    theta = np.deg2rad(start_angle_deg) + sign * speed * t / radius
    root_xy = radius * np.column_stack([np.cos(theta), np.sin(theta)])
    heading = theta + sign * np.pi / 2
    phase = st["phase"] + 2 * np.pi * speed * t / stride
    pose = _locomotion(
        t, root_xy, heading, phase, extent, duty, lift, st, 20.0 * arm_swing, heel_off_deg=35, root_cap=0.975
    )
    name = "walk_circle_cw" if clockwise else "walk_circle_ccw"
    meta = {"radius": radius, "speed": speed, "clockwise": clockwise, "seed": seed}
    return pose.clip(fps, "walk_circle", name, meta)


def turn_in_place(
    seed: int = 0, duration: float = 4.0, fps: float = 30.0, rate_deg: float = 90.0, style: float = 0.3
) -> Clip:
    """Turn on the spot at ``rate_deg`` deg/s (positive = counter-clockwise, to the left), stepping in place."""
    t = _frames(duration, fps)
    st = _style(seed, style)
    heading = np.deg2rad(rate_deg) * t
    phase = st["phase"] + 2 * np.pi * 0.8 * t  # 0.8 strides/s = 1.6 steps/s
    pose = _locomotion(t, np.zeros((t.size, 2)), heading, phase, 0.0, 0.6, 0.06, st, 0.0)
    return pose.clip(fps, "turn", "turn_in_place", {"rate_deg": rate_deg, "seed": seed})


def _standing(t: np.ndarray, st: dict[str, float], sway: float = 0.01) -> _Pose:
    """Standing on both feet with a slight weight shift of ``sway`` metres."""
    pose = _locomotion(t, np.zeros((t.size, 2)), np.zeros(t.size), np.zeros(t.size), 0.0, 0.6, 0.0, st, 0.0)
    pose.root[:, 1] += _smooth_noise(t, st["head_noise_seed"] + 1, sway, hz=0.2)  # weight shift; legs follow by IK
    hips = _hip_positions(pose, np.zeros(t.size))
    for side, s in (("Left", 1.0), ("Right", -1.0)):
        ankle = np.column_stack([np.zeros(t.size), np.full(t.size, s * st["width"]), np.full(t.size, rig.ANKLE_HEIGHT)])
        _leg_ik(pose, side, hips[side], ankle, np.zeros(t.size))
    pose.set("Spine", _ry(np.full(t.size, 0.3 * st["lean"])))
    pose.set("Spine1", quat.IDENTITY)
    pose.set("Neck", quat.IDENTITY)
    pose.set("Head", quat.IDENTITY)
    return pose


def stand(seed: int = 0, duration: float = 4.0, fps: float = 30.0, sway_m: float = 0.01, style: float = 0.3) -> Clip:
    """Stand idle: a slow weight shift of about ``sway_m`` metres, relaxed arms, small head movements (< 15 deg)."""
    t = _frames(duration, fps)
    st = _style(seed, style)
    pose = _standing(t, st, sway=sway_m)
    yaw = _smooth_noise(t, st["head_noise_seed"] + 2, np.deg2rad(10.0), hz=0.15)
    pitch = st["head_pitch"] + _smooth_noise(t, st["head_noise_seed"] + 3, np.deg2rad(4.0), hz=0.2)
    pose.set("Neck", _mul(_rz(0.4 * yaw), _ry(0.4 * pitch)))
    pose.set("Head", _mul(_rz(0.6 * yaw), _ry(0.6 * pitch)))
    return pose.clip(fps, "stand", "stand", {"sway_m": sway_m, "seed": seed})


def _keyframes(t: np.ndarray, keys: np.ndarray) -> np.ndarray:
    """Values (T, D) moving with cosine ease between ``keys`` (K, D) spread evenly over the clip."""
    k = np.linspace(0.0, t[-1], len(keys))
    i = np.clip(np.searchsorted(k, t, side="right") - 1, 0, len(keys) - 2)
    w = _smooth((t - k[i]) / (k[i + 1] - k[i]))[:, None]
    return (1 - w) * keys[i] + w * keys[i + 1]


def look_around(
    seed: int = 0,
    duration: float = 8.0,
    fps: float = 30.0,
    yaw_range_deg: float = 70.0,
    pitch_down_deg: float = 45.0,
    pitch_up_deg: float = 30.0,
    style: float = 0.3,
) -> Clip:
    """Stand and move the head: check traffic left and right (yaw +-``yaw_range_deg``), look down at a phone held in
    the right hand (pitch -``pitch_down_deg``), look up (+``pitch_up_deg``). Head yaw + = left, pitch + = up; the
    seed picks which side is checked first. Yaw and pitch are split 40/60 between Neck and Head."""
    t = _frames(duration, fps)
    st = _style(seed, style)
    y, dn, up = yaw_range_deg, -abs(pitch_down_deg), abs(pitch_up_deg)
    first = 1.0 if np.random.default_rng(seed).integers(0, 2) else -1.0
    keys = np.deg2rad(
        np.array(
            [
                [0, 0], [first * y, 0], [first * y, 0], [-first * y, 0], [-first * y, 0], [first * y, 0], [0, 0],
                [0, dn], [0, dn], [0, 0], [0, up], [0, up], [0, 0],
            ],
            dtype=float,
        )
    )
    yp = _keyframes(t, keys)
    pose = _standing(t, st)
    pose.set("Spine", quat.IDENTITY)
    pose.set("Neck", _mul(_rz(0.4 * yp[:, 0]), _ry(-0.4 * yp[:, 1])))
    pose.set("Head", _mul(_rz(0.6 * yp[:, 0]), _ry(-0.6 * yp[:, 1])))
    phone = np.clip(yp[:, 1] / np.deg2rad(dn), 0.0, 1.0) if dn < 0 else np.zeros(t.size)
    pose.set("RightArm", _mul(_rx(-st["abduct"]), _ry(-np.deg2rad(25) * phone)))
    pose.set("RightForeArm", _ry(-(st["elbow"] + np.deg2rad(85) * phone)))
    pose.set("LeftArm", _rx(st["abduct"]))
    pose.set("LeftForeArm", _ry(-st["elbow"]))
    meta = {"yaw_range_deg": y, "pitch_down_deg": -dn, "pitch_up_deg": up, "seed": seed}
    return pose.clip(fps, "look_around", "look_around", meta)


def _arm_names(side: str) -> tuple[str, float]:
    if side not in ("left", "right"):
        raise ValueError(f"side must be 'left' or 'right', got {side!r}")
    return ("Left", 1.0) if side == "left" else ("Right", -1.0)


def hitchhike(seed: int = 0, duration: float = 4.0, fps: float = 30.0, side: str = "right", style: float = 0.3) -> Clip:
    """Stand at the roadside with one arm held out sideways, thumb up, looking toward that side (oncoming traffic);
    the arm rises over the first 0.8 s and then pumps gently."""
    t = _frames(duration, fps)
    st = _style(seed, style)
    name, s = _arm_names(side)
    pose = _standing(t, st)
    raise_w = _smooth(t / 0.8)
    pump = np.deg2rad(8.0) * np.sin(2 * np.pi * 0.7 * t) * raise_w
    pose.set(f"{name}Arm", _mul(_rz(-s * np.deg2rad(20) * raise_w), _rx(s * np.deg2rad(80) * raise_w), _ry(pump)))
    pose.set(f"{name}ForeArm", _rz(s * np.deg2rad(90) * raise_w))  # twist the forearm so the thumb points up
    other = "Left" if name == "Right" else "Right"
    pose.set(f"{other}Arm", _rx(-s * st["abduct"]))
    pose.set(f"{other}ForeArm", _ry(-st["elbow"]))
    look = np.deg2rad(45.0) * s * raise_w
    pose.set("Neck", _rz(0.4 * look))
    pose.set("Head", _rz(0.6 * look))
    return pose.clip(fps, "hitchhike", "hitchhike", {"side": side, "seed": seed})


def wave(
    seed: int = 0, duration: float = 4.0, fps: float = 30.0, side: str = "right", wave_hz: float = 2.0,
    style: float = 0.3,
) -> Clip:
    """Raise one hand above the head and wave it side to side at ``wave_hz`` Hz (forearm swings +-25 deg)."""
    if not wave_hz > 0:
        raise ValueError(f"wave_hz must be positive, got {wave_hz}")
    t = _frames(duration, fps)
    st = _style(seed, style)
    name, s = _arm_names(side)
    pose = _standing(t, st)
    raise_w = _smooth(t / 0.6)
    osc = np.deg2rad(25.0) * np.sin(2 * np.pi * wave_hz * t) * _smooth((t - 0.4) / 0.4)
    pose.set(f"{name}Arm", _rx(s * np.deg2rad(140) * raise_w))
    pose.set(f"{name}ForeArm", _rx(s * (np.deg2rad(40) * raise_w + osc)))
    other = "Left" if name == "Right" else "Right"
    pose.set(f"{other}Arm", _rx(-s * st["abduct"]))
    pose.set(f"{other}ForeArm", _ry(-st["elbow"]))
    return pose.clip(fps, "wave", "wave", {"side": side, "wave_hz": wave_hz, "seed": seed})


def trip_and_fall(
    seed: int = 0,
    duration: float = 4.0,
    fps: float = 30.0,
    speed: float = 1.3,
    trip_time: float = 1.5,
    fall_time: float = 0.9,
    style: float = 0.3,
    heading_deg: float = 0.0,
) -> Clip:
    """A kinematic trip-and-fall seed: walk (as `walk`) until ``trip_time`` s, pitch forward over ``fall_time`` s
    with the arms thrown forward, then lie prone. Momentum carries the root on, decaying to rest; the root is raised
    wherever a joint or end site would go below the ground, so the body ends resting on it."""
    if not (0 < trip_time and 0 < fall_time):
        raise ValueError("trip_time and fall_time must be positive")
    t = _frames(duration, fps)
    st = _style(seed, style)
    stride, duty, extent, lift = _gait_params(speed, None, False)
    h = np.deg2rad(heading_deg)
    direction = np.array([np.cos(h), np.sin(h)])
    tw = np.minimum(t, trip_time)  # the walk freezes at the trip; the fall blends away from it
    pose = _locomotion(
        t, speed * tw[:, None] * direction, np.full(t.size, h), st["phase"] + 2 * np.pi * speed * tw / stride,
        extent, duty, lift, st, 20.0, heel_off_deg=35, root_cap=0.975,
    )
    final = _Pose(1)
    final.set("Hips", _mul(_rz(h), _ry(np.pi / 2)))  # face down
    final.set("Neck", _ry(np.deg2rad(-35.0)))  # head lifted off the ground
    final.set("Head", _ry(np.deg2rad(-15.0)))
    for side, sgn in (("Left", 1.0), ("Right", -1.0)):
        final.set(f"{side}Arm", _mul(_rx(sgn * np.deg2rad(25.0)), _ry(np.deg2rad(-160.0))))
        final.set(f"{side}ForeArm", _ry(np.deg2rad(-20.0)))
        final.set(f"{side}Leg", _ry(np.deg2rad(10.0)))
        final.set(f"{side}Foot", _ry(np.deg2rad(45.0)))
    s = np.clip((t - trip_time) / fall_time, 0.0, 1.0)
    blend = _smooth(s)
    pose.rot = quat.slerp(pose.rot, final.rot, np.repeat(blend[:, None], len(rig.JOINT_NAMES), 1))
    trip_xy = speed * trip_time * direction
    z0 = float(pose.root[np.searchsorted(t, trip_time - 1e-9).clip(0, t.size - 1), 2])
    falling = t >= trip_time
    travel = speed * fall_time * (s - 0.5 * s**2)  # walking speed at the trip, at rest when down
    pose.root[falling, :2] = trip_xy + travel[falling, None] * direction
    pose.root[falling, 2] = z0 + (0.05 - z0) * s[falling] ** 2  # gravity-like: slow start, fast end
    clip = pose.clip(fps, "trip", "trip_and_fall", {"trip_time": trip_time, "fall_time": fall_time, "seed": seed})
    fk = clip.forward_kinematics()
    ends = clip.end_site_positions(fk)
    low = np.minimum(fk.positions[..., 2].min(1), np.min([e[:, 2] for e in ends.values()], axis=0))
    clip.root_translation[falling, 2] += np.maximum(0.0, -low[falling])
    return clip


#: Joint groups of the range-of-motion sweep; bilateral arm groups move together, legs one side at a time.
ROM_GROUPS: dict[str, list[list[str]]] = {
    "head": [["Neck", "Head"]],
    "spine": [["Spine", "Spine1"]],
    "clavicles": [["LeftShoulder", "RightShoulder"]],
    "shoulders": [["LeftArm", "RightArm"]],
    "elbows": [["LeftForeArm", "RightForeArm"]],
    "wrists": [["LeftHand", "RightHand"]],
    "hips": [["LeftUpLeg"], ["RightUpLeg"]],
    "knees": [["LeftLeg"], ["RightLeg"]],
    "ankles": [["LeftFoot"], ["RightFoot"]],
    "toes": [["LeftToeBase"], ["RightToeBase"]],
}


def rom(
    seed: int = 0,
    duration: float | None = None,
    fps: float = 30.0,
    seconds_per_sweep: float = 1.0,
    groups: list[str] | None = None,
) -> Clip:
    """Range-of-motion sweeps for SIM-ROM: each joint set of each group in `ROM_GROUPS` sweeps each of its axes
    0 -> lower limit -> upper limit -> 0 (limits: `rig.LIMITS`), standing. ``duration`` (if given) overrides
    ``seconds_per_sweep``. ``meta["segments"]`` lists (joints, axis, first frame, last frame) per sweep; the limits
    are reached exactly on frames first + (n-1)/4 and first + 3(n-1)/4. The sweep is the same for every seed."""
    names = list(ROM_GROUPS) if groups is None else list(groups)
    for g in names:
        if g not in ROM_GROUPS:
            raise ValueError(f"unknown ROM group {g!r}; expected some of {list(ROM_GROUPS)}")
    sweeps = []
    for g in names:
        for joints in ROM_GROUPS[g]:
            axes = [a for a in "xyz" if any(a in rig.LIMITS[j] for j in joints)]
            sweeps += [(g, joints, a) for a in axes]
    if duration is not None:
        seconds_per_sweep = float(duration) / len(sweeps)
    if not seconds_per_sweep > 0:
        raise ValueError("seconds_per_sweep must be positive")
    per = 4 * max(1, int(round(seconds_per_sweep * fps / 4))) + 1
    n = per * len(sweeps)
    pose = _Pose(n)  # the rest pose: standing straight, arms hanging; every sweep is the joint's whole rotation
    u = np.linspace(0.0, 1.0, per)
    segments = []
    for s_i, (g, joints, axis) in enumerate(sweeps):
        sl = slice(s_i * per, (s_i + 1) * per)
        for j in joints:
            lim = rig.LIMITS[j].get(axis)
            if lim is None:
                continue
            lo, hi = np.deg2rad(lim)
            ang = np.where(
                u < 0.25, lo * _smooth(u / 0.25), np.where(u < 0.75, lo + (hi - lo) * _smooth((u - 0.25) / 0.5),
                                                           hi * (1 - _smooth((u - 0.75) / 0.25)))
            )
            k = rig.JOINT_INDEX[j]
            pose.rot[sl, k] = quat.multiply(pose.rot[sl, k], quat.from_axis_angle(_AXIS[axis], ang))
        segments.append({"group": g, "joints": joints, "axis": axis, "first": s_i * per, "last": (s_i + 1) * per - 1})
    return pose.clip(fps, "rom", "rom", {"segments": segments, "seed": seed})


#: name -> generator(seed, duration, fps, **params) -> Clip
MOTIONS: dict[str, Callable[..., Clip]] = {
    "walk": walk,
    "run": run,
    "walk_circle_ccw": functools.partial(walk_circle, clockwise=False),
    "walk_circle_cw": functools.partial(walk_circle, clockwise=True),
    "turn_in_place": turn_in_place,
    "stand": stand,
    "look_around": look_around,
    "hitchhike": hitchhike,
    "wave": wave,
    "rom": rom,
    "trip_and_fall": trip_and_fall,
}


def write_builtin(out_dir: str | Path, fps: float = 30.0, seed: int = 0) -> list[Path]:
    """Write every motion of `MOTIONS` at its default duration as ``<out_dir>/<name>.bvh`` (cm, Y-up)."""
    from simgen.mocap.bvh import write_bvh

    out = []
    for name, fn in MOTIONS.items():
        clip = fn(seed=seed, fps=fps)
        out.append(write_bvh(clip, Path(out_dir) / f"{name}.bvh", unit="cm", decimals=4))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Write the built-in procedural motions as BVH files.")
    ap.add_argument("--out", default="mocap", help="output folder (default: mocap)")
    ap.add_argument("--fps", type=float, default=30.0)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    for p in write_builtin(args.out, fps=args.fps, seed=args.seed):
        print(p)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
