"""Rig maps: which source-skeleton points stand for the PedRec joints, and which source joints carry the pelvis,
torso and head frames. One YAML file per known rig in ``simgen/retarget/rigs``; users may pass their own file.

Point syntax in ``joints``: ``"A"`` is joint A's position, ``"A/end"`` the end site hanging from A, ``"A+B"`` the
mean of several points; a YAML list gives alternatives, the first one the clip has is used.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from pedrec.skeleton import JOINT_NAMES
from simgen.mocap.clip import Clip, FKResult

RIG_DIR = Path(__file__).resolve().parent / "rigs"

#: PedRec joints every rig map must define (they drive the IK position tasks).
REQUIRED_JOINTS: tuple[str, ...] = (
    "hip_center",
    "left_hip",
    "right_hip",
    "left_knee",
    "right_knee",
    "left_ankle",
    "right_ankle",
    "neck",
    "head_lower",
    "left_shoulder",
    "right_shoulder",
    "left_elbow",
    "right_elbow",
    "left_wrist",
    "right_wrist",
)
#: PedRec joints a rig map may define in addition.
OPTIONAL_JOINTS: tuple[str, ...] = ("left_foot_end", "right_foot_end", "left_hand_end", "right_hand_end")
FRAME_NAMES: tuple[str, ...] = ("pelvis", "torso", "head")
_TOP_KEYS = {"name", "description", "detect", "joints", "frames"}


class RigMapError(ValueError):
    """A rig map that does not parse, names unknown joints or does not fit a clip."""


@dataclass(frozen=True)
class RigMap:
    """A parsed rig map. ``joints``: PedRec joint -> alternatives, each a list of (source joint, is_end_site) terms
    to average; ``frames``: frame name -> source joint; ``source``: the file it came from."""

    name: str
    joints: dict[str, list[list[tuple[str, bool]]]]
    frames: dict[str, str]
    detect: tuple[str, ...] = ()
    description: str = ""
    source: str = "<dict>"
    raw: dict = field(default_factory=dict, compare=False, repr=False)

    def resolve(self, clip: Clip) -> ResolvedRig:
        """Bind this map to a clip's joint indices; RigMapError naming every missing source joint."""
        names = set(clip.joint_names)
        missing: list[str] = []
        points: dict[str, list[tuple[int, bool]]] = {}
        for joint, alternatives in self.joints.items():
            chosen = None
            for terms in alternatives:
                ok = all(n in names and (not end or clip.index(n) in clip.end_sites) for n, end in terms)
                if ok:
                    chosen = [(clip.index(n), end) for n, end in terms]
                    break
            if chosen is None:
                alts = [" + ".join(n + ("/end" if e else "") for n, e in terms) for terms in alternatives]
                missing.append(f"{joint} -> {' | '.join(alts)}")
            else:
                points[joint] = chosen
        frames: dict[str, int] = {}
        for fname, src in self.frames.items():
            if src not in names:
                missing.append(f"frames.{fname} -> {src}")
            else:
                frames[fname] = clip.index(src)
        if missing:
            raise RigMapError(
                f"rig map {self.name!r} ({self.source}) does not fit clip {clip.name!r}: source joint(s) missing: "
                f"{'; '.join(missing)}. The clip's joints: {', '.join(clip.joint_names)}"
            )
        return ResolvedRig(self, points, frames)


@dataclass(frozen=True)
class ResolvedRig:
    """A rig map bound to one clip: PedRec joint -> [(source joint index, is_end_site)], frame -> joint index."""

    rig: RigMap
    points: dict[str, list[tuple[int, bool]]]
    frames: dict[str, int]

    def positions(self, fk: FKResult, clip: Clip) -> dict[str, np.ndarray]:
        """(T, 3) source position of every mapped PedRec joint, from forward kinematics of ``clip``."""
        out = {}
        for joint, terms in self.points.items():
            acc = np.zeros_like(fk.positions[:, 0])
            for k, end in terms:
                p = fk.positions[:, k]
                if end:
                    p = p + fk.rotations[:, k] @ clip.end_sites[k]
                acc = acc + p
            out[joint] = acc / len(terms)
        return out


def _parse_point(value: object, where: str) -> list[tuple[str, bool]]:
    if not isinstance(value, str) or not value.strip():
        raise RigMapError(f"{where}: a point must be a non-empty string like 'Joint', 'Joint/end' or 'A+B'")
    terms = []
    for part in value.split("+"):
        part = part.strip()
        end = part.endswith("/end")
        name = part[:-4] if end else part
        if not name or "/" in name:
            raise RigMapError(f"{where}: bad point term {part!r} (use 'Joint' or 'Joint/end')")
        terms.append((name, end))
    return terms


def parse_rig_map(data: object, source: str = "<dict>") -> RigMap:
    """Validate a rig map's plain data (as loaded from YAML); RigMapError naming the file and key on any problem."""
    if not isinstance(data, dict):
        raise RigMapError(f"{source}: a rig map must be a mapping with keys {sorted(_TOP_KEYS)}")
    unknown_keys = sorted(set(data) - _TOP_KEYS)
    if unknown_keys:
        raise RigMapError(f"{source}: unknown top-level key(s) {unknown_keys}; allowed: {sorted(_TOP_KEYS)}")
    name = str(data.get("name") or Path(source).stem)
    joints_raw = data.get("joints")
    if not isinstance(joints_raw, dict):
        raise RigMapError(f"{source}: 'joints' must map PedRec joint names to source points")
    unknown = sorted(set(joints_raw) - set(JOINT_NAMES))
    if unknown:
        raise RigMapError(f"{source}: joints: unknown PedRec joint name(s) {unknown}; known: {', '.join(JOINT_NAMES)}")
    allowed = set(REQUIRED_JOINTS) | set(OPTIONAL_JOINTS)
    unsupported = sorted(set(joints_raw) - allowed)
    if unsupported:
        raise RigMapError(
            f"{source}: joints: {unsupported} cannot be mapped (they follow the head/torso frames); "
            f"mappable: {sorted(allowed)}"
        )
    missing = [j for j in REQUIRED_JOINTS if j not in joints_raw]
    if missing:
        raise RigMapError(f"{source}: joints: missing required PedRec joint(s) {missing}")
    joints: dict[str, list[list[tuple[str, bool]]]] = {}
    for j, v in joints_raw.items():
        alts = v if isinstance(v, list) else [v]
        if not alts:
            raise RigMapError(f"{source}: joints.{j}: empty list of alternatives")
        joints[j] = [_parse_point(a, f"{source}: joints.{j}") for a in alts]
    frames_raw = data.get("frames")
    if not isinstance(frames_raw, dict):
        raise RigMapError(f"{source}: 'frames' must map {list(FRAME_NAMES)} to source joint names")
    bad = sorted(set(frames_raw) - set(FRAME_NAMES))
    if bad:
        raise RigMapError(f"{source}: frames: unknown frame name(s) {bad}; known: {list(FRAME_NAMES)}")
    missing_f = [f for f in FRAME_NAMES if f not in frames_raw]
    if missing_f:
        raise RigMapError(f"{source}: frames: missing {missing_f}")
    for f, v in frames_raw.items():
        if not isinstance(v, str) or not v:
            raise RigMapError(f"{source}: frames.{f} must be a source joint name")
    detect = data.get("detect", [])
    if not isinstance(detect, list) or not all(isinstance(d, str) for d in detect):
        raise RigMapError(f"{source}: 'detect' must be a list of source joint names")
    return RigMap(
        name=name,
        joints=joints,
        frames={k: str(v) for k, v in frames_raw.items()},
        detect=tuple(detect),
        description=str(data.get("description", "")),
        source=source,
        raw=data,
    )


def load_rig_map(path: str | Path) -> RigMap:
    """Read a user-supplied rig map YAML file (yaml.safe_load)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FileNotFoundError(f"rig map file not found: {path}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise RigMapError(f"{path}: not valid YAML: {exc}") from None
    return parse_rig_map(data, str(path))


def known_rigs() -> dict[str, RigMap]:
    """The built-in rig maps, by name (parsed once per process)."""
    return dict(_known_rigs())


@functools.lru_cache(maxsize=1)
def _known_rigs() -> dict[str, RigMap]:
    out = {}
    for p in sorted(RIG_DIR.glob("*.yaml")):
        rig = load_rig_map(p)
        out[rig.name] = rig
    return out


def detect_rig(clip: Clip) -> RigMap:
    """The known rig whose ``detect`` joints the clip has (the most specific one if several fit)."""
    names = set(clip.joint_names)
    fits = [r for r in known_rigs().values() if r.detect and set(r.detect) <= names]
    if not fits:
        raise RigMapError(
            f"clip {clip.name!r}: no known rig matches its joint names ({', '.join(clip.joint_names)}); known rigs: "
            f"{', '.join(known_rigs())}. Pass --rig with a rig map YAML file."
        )
    return max(fits, key=lambda r: len(r.detect))


def get_rig(rig: str | RigMap, clip: Clip) -> RigMap:
    """``"auto"``, a known rig name, or a path to a rig map YAML file -> RigMap."""
    if isinstance(rig, RigMap):
        return rig
    if rig == "auto":
        return detect_rig(clip)
    known = known_rigs()
    if rig in known:
        return known[rig]
    if rig.endswith((".yaml", ".yml")) or Path(rig).exists():
        return load_rig_map(rig)
    raise RigMapError(f"unknown rig {rig!r}: use 'auto', one of {', '.join(known)}, or a rig map YAML path")
