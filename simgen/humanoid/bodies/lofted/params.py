"""Body parameters of a parametric humanoid: size, proportions, girth and joint limits.

``BodyParams`` holds ratios relative to the standing height; ``dimensions()`` turns them into the
segment lengths and radii (metres) that the MJCF builder and the mesh generator use. The vertical
chain is exact: ankle height + shin + thigh (= leg_ratio * height), torso, neck and head add up to
the height, so the rest pose stands with its soles at z = 0 and the top of the head at z = height.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from simgen.humanoid.joints import DEFAULT_JOINT_LIMITS, sample_joint_limits, validate_joint_limits

#: Allowed range of each scalar parameter (inclusive).
PARAM_RANGES: dict[str, tuple[float, float]] = {
    "height": (1.0, 2.1),
    "leg_ratio": (0.40, 0.58),
    "torso_ratio": (0.24, 0.36),
    "arm_ratio": (0.36, 0.50),
    "shoulder_width": (0.17, 0.28),
    "hip_width": (0.07, 0.15),
    "head_ratio": (0.10, 0.22),
    "foot_ratio": (0.12, 0.18),
    "bmi": (13.0, 45.0),
}
#: Neck length (shoulder joints to chin) as a share of the height: derived, but must stay plausible.
NECK_RATIO_RANGE: tuple[float, float] = (0.02, 0.09)
_REFERENCE_BMI = 22.0


@dataclass(frozen=True)
class BodyParams:
    """A humanoid body. Ratios are shares of ``height`` (metres); widths are between joint centres.

    leg_ratio: hip joint height; torso_ratio: hip joints to shoulder joints; arm_ratio: shoulder joint to
    finger tips; head_ratio: chin to top of the head; foot_ratio: heel to toe tip. The neck fills the rest.
    bmi sets the mass (bmi * height^2 kg) and the girth of every segment. joint_limits maps side-less hinge
    names (``simgen.humanoid.joints``) to (lower, upper) degrees.
    """

    height: float = 1.75
    leg_ratio: float = 0.52
    torso_ratio: float = 0.295
    arm_ratio: float = 0.44
    shoulder_width: float = 0.215
    hip_width: float = 0.10
    head_ratio: float = 0.13
    foot_ratio: float = 0.15
    bmi: float = 22.0
    joint_limits: dict[str, tuple[float, float]] = field(default_factory=lambda: dict(DEFAULT_JOINT_LIMITS))

    def __post_init__(self) -> None:
        validate_body(self)

    @property
    def neck_ratio(self) -> float:
        return 1.0 - self.leg_ratio - self.torso_ratio - self.head_ratio

    @property
    def mass(self) -> float:
        """Total mass in kg (bmi * height^2)."""
        return self.bmi * self.height**2

    @property
    def girth(self) -> float:
        """Radius scale relative to a BMI-22 body of the same height (1.0 = average)."""
        return math.sqrt(self.bmi / _REFERENCE_BMI)


def validate_body(params: BodyParams) -> None:
    """Raise ValueError naming the offending field when a parameter is out of range or inconsistent."""
    for name, (lo, hi) in PARAM_RANGES.items():
        value = getattr(params, name)
        if not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ValueError(f"BodyParams.{name} must be a finite number, got {value!r}")
        if not lo <= value <= hi:
            raise ValueError(f"BodyParams.{name}={value} is outside the allowed range [{lo}, {hi}]")
    neck = params.neck_ratio
    if not NECK_RATIO_RANGE[0] <= neck <= NECK_RATIO_RANGE[1]:
        raise ValueError(
            f"BodyParams: leg_ratio + torso_ratio + head_ratio = {1.0 - neck:.3f} leaves a neck ratio of {neck:.3f}, "
            f"outside [{NECK_RATIO_RANGE[0]}, {NECK_RATIO_RANGE[1]}]"
        )
    validate_joint_limits(params.joint_limits, "BodyParams")


def params_to_dict(params: BodyParams) -> dict[str, object]:
    """Plain-data form (for manifests): scalars plus joint limits as lists; ``params_from_dict`` reads it back."""
    out: dict[str, object] = {f.name: getattr(params, f.name) for f in fields(params) if f.name != "joint_limits"}
    out["joint_limits"] = {k: [float(a), float(b)] for k, (a, b) in sorted(params.joint_limits.items())}
    return out


def params_from_dict(data: dict) -> BodyParams:
    """The body written by ``params_to_dict``."""
    d = dict(data)
    if "joint_limits" in d:
        d["joint_limits"] = {k: tuple(v) for k, v in d["joint_limits"].items()}
    return BodyParams(**d)


def sample_body(seed: int | np.random.Generator) -> BodyParams:
    """Draw a realistic body: ~18% children (1.0-1.55 m) with larger heads and shorter legs, adults 1.45-2.1 m.

    Deterministic for an integer seed.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    child = rng.random() < 0.18
    if child:
        height = float(rng.uniform(1.0, 1.55))
        m = (height - 1.0) / 0.55  # 0 for a toddler-sized child, 1 for a young teenager
        head = float(np.clip(rng.normal(0.185 - 0.045 * m, 0.006), 0.12, 0.21))
        leg = float(np.clip(rng.normal(0.445 + 0.06 * m, 0.012), 0.41, 0.54))
        arm = float(np.clip(rng.normal(0.41 + 0.025 * m, 0.01), 0.37, 0.47))
        shoulder = float(np.clip(rng.normal(0.205, 0.01), 0.18, 0.24))
        hip = float(np.clip(rng.normal(0.095, 0.008), 0.075, 0.12))
        bmi = float(np.clip(rng.lognormal(math.log(16.8), 0.12), 13.5, 26.0))
    else:
        female = rng.random() < 0.5
        height = float(np.clip(rng.normal(1.63 if female else 1.77, 0.075), 1.45, 2.08))
        head = float(np.clip(rng.normal(0.13, 0.006), 0.115, 0.15))
        leg = float(np.clip(rng.normal(0.52, 0.014), 0.48, 0.56))
        arm = float(np.clip(rng.normal(0.44, 0.012), 0.40, 0.48))
        shoulder = float(np.clip(rng.normal(0.205 if female else 0.222, 0.01), 0.18, 0.26))
        hip = float(np.clip(rng.normal(0.108 if female else 0.098, 0.008), 0.08, 0.135))
        bmi = float(np.clip(rng.lognormal(math.log(25.0), 0.17), 16.5, 42.0))
    neck = float(rng.uniform(0.042, 0.058))
    torso = float(np.clip(1.0 - leg - head - neck, 0.25, 0.35))
    leg = 1.0 - torso - head - neck  # the chain must add up to the height; leg absorbs the clip
    limits = sample_joint_limits(rng, child)
    return BodyParams(
        height=height,
        leg_ratio=leg,
        torso_ratio=torso,
        arm_ratio=arm,
        shoulder_width=shoulder,
        hip_width=hip,
        head_ratio=head,
        foot_ratio=float(np.clip(rng.normal(0.152, 0.006), 0.13, 0.17)),
        bmi=bmi,
        joint_limits=limits,
    )


@dataclass(frozen=True)
class Dimensions:
    """Metric segment sizes (metres) derived from BodyParams; z values are in the rest pose, world frame."""

    height: float
    ankle_z: float  # ankle joint height above the soles
    hip_z: float  # hip joint (pelvis origin) height
    thigh: float
    shin: float
    lumbar_dz: float  # pelvis origin -> lumbar joint
    chest_dz: float  # lumbar joint -> chest joint
    shoulder_dz: float  # chest joint -> shoulder joints (= neck base)
    neck: float  # neck base -> head joint (chin level)
    head: float  # chin -> top of the head
    upper_arm: float
    forearm: float
    hand: float
    foot: float
    shoulder_half: float  # half the distance between the shoulder joints
    hip_half: float
    girth: float
    mass: float

    @property
    def torso(self) -> float:
        return self.lumbar_dz + self.chest_dz + self.shoulder_dz


def dimensions(params: BodyParams) -> Dimensions:
    """Segment lengths of a body. The vertical chain sums to the height exactly."""
    h = params.height
    ankle = 0.045 * h
    leg = params.leg_ratio * h
    torso = params.torso_ratio * h
    arm = params.arm_ratio * h
    return Dimensions(
        height=h,
        ankle_z=ankle,
        hip_z=leg,
        thigh=0.5 * (leg - ankle),
        shin=0.5 * (leg - ankle),
        lumbar_dz=0.18 * torso,
        chest_dz=0.42 * torso,
        shoulder_dz=0.40 * torso,
        neck=params.neck_ratio * h,
        head=params.head_ratio * h,
        upper_arm=0.425 * arm,
        forearm=0.33 * arm,
        hand=0.245 * arm,
        foot=params.foot_ratio * h,
        shoulder_half=0.5 * params.shoulder_width * h,
        hip_half=0.5 * params.hip_width * h,
        girth=params.girth,
        mass=params.mass,
    )
