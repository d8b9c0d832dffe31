"""BVH (Biovision hierarchy) reader and writer for `Clip`.

Reader: any rig, any number and order of channels per joint (position channels on non-root joints add to the
OFFSET, as in Blender), End Sites, CRLF or LF. Rotation channels compose in file order: "Zrotation Xrotation
Yrotation" is R = Rz @ Rx @ Ry (intrinsic), applied to child offsets. The length unit is detected from the rest-pose
size unless given (see `simgen.mocap.clip.detect_unit`). Malformed input raises `MocapParseError`.
"""

from __future__ import annotations

import io
import re
import warnings
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from pedrec.atomic import atomic_write
from simgen.mocap import quaternion as quat
from simgen.mocap.clip import UNIT_SCALES, Clip, detect_unit
from simgen.mocap.errors import MocapParseError

_CHANNELS = {
    "xposition": ("pos", 0),
    "yposition": ("pos", 1),
    "zposition": ("pos", 2),
    "xrotation": ("rot", 0),
    "yrotation": ("rot", 1),
    "zrotation": ("rot", 2),
}
_AXES = np.eye(3)


class _Joint:
    __slots__ = ("name", "parent", "offset", "channels", "end_site", "line")

    def __init__(self, name: str, parent: int, line: int) -> None:
        self.name = name
        self.parent = parent
        self.offset: np.ndarray | None = None
        self.channels: list[tuple[str, int]] | None = None
        self.end_site: np.ndarray | None = None
        self.line = line


def decode_text(data: bytes, path: str) -> str:
    """UTF-8 text of a mocap file; an undecodable byte raises MocapParseError naming its line."""
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise MocapParseError(path, line, f"not UTF-8 text (byte 0x{data[e.start]:02x})") from None


def _float(tok: str, path: str, line: int, what: str) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise MocapParseError(path, line, f"bad number {tok!r} in {what}") from None
    if not np.isfinite(v):
        raise MocapParseError(path, line, f"non-finite number {tok!r} in {what}")
    return v


def _parse_hierarchy(tokens: list[tuple[str, int]], path: str) -> list[_Joint]:
    pos = 0

    def nxt(what: str) -> tuple[str, int]:
        nonlocal pos
        if pos >= len(tokens):
            last = tokens[-1][1] if tokens else 1
            raise MocapParseError(path, last, f"unexpected end of HIERARCHY, expected {what}")
        tok = tokens[pos]
        pos += 1
        return tok

    def expect(word: str) -> int:
        tok, line = nxt(repr(word))
        if tok != word:
            raise MocapParseError(path, line, f"expected {word!r}, got {tok!r}")
        return line

    def vec3(what: str) -> np.ndarray:
        out = []
        for _ in range(3):
            tok, line = nxt("a number")
            out.append(_float(tok, path, line, what))
        return np.array(out)

    tok, line = nxt("'HIERARCHY'")
    if tok.upper() != "HIERARCHY":
        raise MocapParseError(path, line, f"expected 'HIERARCHY', got {tok!r}")
    tok, line = nxt("'ROOT'")
    if tok.upper() != "ROOT":
        raise MocapParseError(path, line, f"expected 'ROOT', got {tok!r}")
    name, line = nxt("a joint name")
    expect("{")
    joints = [_Joint(name, -1, line)]
    stack = [0]  # open blocks: joint index
    names = {name}
    while stack:
        tok, line = nxt("'}'")
        j = joints[stack[-1]]
        key = tok.upper()
        if key == "OFFSET":
            if j.offset is not None:
                raise MocapParseError(path, line, f"second OFFSET in joint {j.name!r}")
            j.offset = vec3(f"OFFSET of {j.name!r}")
        elif key == "CHANNELS":
            if j.channels is not None:
                raise MocapParseError(path, line, f"second CHANNELS in joint {j.name!r}")
            ntok, nline = nxt("a channel count")
            if not re.fullmatch(r"[0-9]{1,2}", ntok):
                raise MocapParseError(path, nline, f"bad channel count {ntok!r} in joint {j.name!r}")
            chans = []
            for _ in range(int(ntok)):
                ctok, cline = nxt("a channel name")
                spec = _CHANNELS.get(ctok.lower())
                if spec is None:
                    raise MocapParseError(path, cline, f"unknown channel {ctok!r} in joint {j.name!r}")
                chans.append(spec)
            j.channels = chans
        elif key == "JOINT":
            if j.offset is None:
                raise MocapParseError(path, line, f"joint {j.name!r} needs its OFFSET before child joints")
            cname, cline = nxt("a joint name")
            if cname in names:
                raise MocapParseError(path, cline, f"duplicate joint name {cname!r}")
            if cname in ("{", "}"):
                raise MocapParseError(path, cline, f"missing joint name, got {cname!r}")
            names.add(cname)
            expect("{")
            joints.append(_Joint(cname, stack[-1], cline))
            stack.append(len(joints) - 1)
        elif key == "END":
            site_tok, site_line = nxt("'Site'")
            if site_tok.upper() != "SITE":
                raise MocapParseError(path, site_line, f"expected 'Site' after 'End', got {site_tok!r}")
            if j.end_site is not None:
                raise MocapParseError(path, line, f"second End Site in joint {j.name!r}")
            expect("{")
            otok, oline = nxt("'OFFSET'")
            if otok.upper() != "OFFSET":
                raise MocapParseError(path, oline, f"expected 'OFFSET' in End Site, got {otok!r}")
            j.end_site = vec3(f"End Site of {j.name!r}")
            expect("}")
        elif key == "}":
            if j.offset is None:
                raise MocapParseError(path, line, f"joint {j.name!r} has no OFFSET")
            stack.pop()
        else:
            raise MocapParseError(path, line, f"unknown keyword {tok!r} in HIERARCHY")
    if pos != len(tokens):
        tok, line = tokens[pos]
        raise MocapParseError(path, line, f"unexpected {tok!r} after the root joint (one ROOT per file is supported)")
    return joints


def parse_bvh(text: str, path: str | Path = "<string>", unit: str = "auto", up_axis: str = "y") -> Clip:
    """A `Clip` from BVH text. ``unit``: "auto" or a key of `UNIT_SCALES`; ``up_axis``: the file's vertical axis."""
    path = str(path)
    if unit != "auto" and unit not in UNIT_SCALES:
        raise ValueError(f"unknown unit {unit!r}; expected 'auto' or one of {sorted(UNIT_SCALES)}")
    lines = text.splitlines()
    if not any(ln.strip() for ln in lines):
        raise MocapParseError(path, 1, "empty file")
    tokens: list[tuple[str, int]] = []
    motion_line = None
    for i, ln in enumerate(lines):
        parts = ln.split()
        if parts and parts[0].upper() == "MOTION":
            if len(parts) > 1:
                raise MocapParseError(path, i + 1, f"unexpected {parts[1]!r} after MOTION")
            motion_line = i
            break
        tokens.extend((p, i + 1) for p in parts)
    if motion_line is None:
        raise MocapParseError(path, len(lines), "no MOTION section")
    joints = _parse_hierarchy(tokens, path)

    # ---- MOTION header
    def header(idx: int, key: str) -> tuple[str, int]:
        while idx < len(lines) and not lines[idx].strip():
            idx += 1
        if idx >= len(lines):
            raise MocapParseError(path, len(lines), f"truncated MOTION: missing '{key}'")
        ln = lines[idx].strip()
        if not ln.lower().startswith(key.lower()):
            raise MocapParseError(path, idx + 1, f"expected '{key}', got {ln[:40]!r}")
        return ln[len(key) :].strip(), idx

    value, idx = header(motion_line + 1, "Frames:")
    if not re.fullmatch(r"[0-9]{1,9}", value):
        raise MocapParseError(path, idx + 1, f"bad frame count {value!r}")
    n_frames = int(value)
    if n_frames < 1:
        raise MocapParseError(path, idx + 1, "Frames must be at least 1")
    value, idx = header(idx + 1, "Frame Time:")
    frame_time = _float(value, path, idx + 1, "Frame Time")
    if frame_time < 1e-9:
        raise MocapParseError(path, idx + 1, f"Frame Time must be positive, got {value!r}")
    first = idx + 1
    data = lines[first:]
    while data and not data[-1].strip():
        data.pop()

    layout = [(k, ch) for k, j in enumerate(joints) for ch in (j.channels or [])]
    n_chan = len(layout)
    if n_chan == 0:
        raise MocapParseError(path, motion_line + 1, "the hierarchy declares no channels")
    if len(data) < n_frames:
        raise MocapParseError(
            path, first + len(data), f"truncated MOTION: Frames: {n_frames} but {len(data)} frame lines"
        )
    if len(data) > n_frames:
        raise MocapParseError(
            path, first + n_frames + 1, f"frame count mismatch: Frames: {n_frames} but {len(data)} frame lines"
        )
    counts = np.fromiter((len(ln.split()) for ln in data), dtype=np.int64, count=len(data))
    bad = np.nonzero(counts != n_chan)[0]
    if bad.size:
        b = int(bad[0])
        raise MocapParseError(path, first + b + 1, f"frame line has {counts[b]} values, expected {n_chan}")
    try:
        values = np.array(" ".join(data).split(), dtype=np.float64).reshape(n_frames, n_chan)
    except ValueError:
        for i, ln in enumerate(data):
            for tok in ln.split():
                _float(tok, path, first + i + 1, "frame data")
        raise MocapParseError(path, first + 1, "bad number in frame data") from None
    if not np.all(np.isfinite(values)):
        b = int(np.nonzero(~np.all(np.isfinite(values), axis=1))[0][0])
        raise MocapParseError(path, first + b + 1, "non-finite number in frame data")
    return _build_clip(joints, layout, values, frame_time, path, unit, up_axis)


def _build_clip(joints, layout, values, frame_time, path, unit, up_axis) -> Clip:
    n_frames, n_j = values.shape[0], len(joints)
    offsets = np.stack([j.offset for j in joints])
    rot = np.tile(quat.IDENTITY, (n_frames, n_j, 1))
    trans = np.zeros((n_frames, n_j, 3))
    moved = np.zeros(n_j, dtype=bool)
    per_joint: dict[int, list[tuple[int, int]]] = {}
    for col, (k, (kind, axis)) in enumerate(layout):
        if kind == "pos":
            trans[:, k, axis] += values[:, col]
            moved[k] = True
        else:
            per_joint.setdefault(k, []).append((axis, col))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for k, chans in per_joint.items():
            axes = [a for a, _ in chans]
            ang = np.deg2rad(values[:, [c for _, c in chans]])
            if len(chans) == 3 and len(set(axes)) == 3:
                order = "".join("XYZ"[a] for a in axes)
                rot[:, k] = quat.from_scipy(Rotation.from_euler(order, ang))
            else:  # any other count/order: compose one axis at a time, in file order
                q = np.tile(quat.IDENTITY, (n_frames, 1))
                for i, a in enumerate(axes):
                    q = quat.multiply(q, quat.from_axis_angle(_AXES[a], ang[:, i]))
                rot[:, k] = quat.canonical(quat.normalize(q))
    root_translation = offsets[0] + trans[:, 0]
    offsets = offsets.copy()
    offsets[0] = 0.0
    trans[:, 0] = 0.0
    end_sites = {k: j.end_site for k, j in enumerate(joints) if j.end_site is not None}
    clip = Clip(
        joint_names=[j.name for j in joints],
        parents=[j.parent for j in joints],
        offsets=offsets,
        rotations=rot,
        root_translation=root_translation,
        fps=1.0 / frame_time,
        source_unit="m",
        up_axis=up_axis,
        end_sites=end_sites,
        joint_translations=trans if moved[1:].any() else None,
        name=Path(path).stem,
        meta={"frame_time": frame_time, "channels": [j.channels or [] for j in joints]},
    )
    if unit == "auto":
        pts = clip.rest_points()
        unit = detect_unit(float(np.max(pts.max(0) - pts.min(0))))
    clip = clip.scaled(UNIT_SCALES[unit])
    clip.source_unit = unit
    return clip


def read_bvh(path: str | Path, unit: str = "auto", up_axis: str = "y") -> Clip:
    """Read a BVH file into a `Clip` in metres (still in the file's axes; call ``.to_z_up()`` for MuJoCo)."""
    path = Path(path)
    data = path.read_bytes()
    return parse_bvh(decode_text(data, str(path)), path, unit=unit, up_axis=up_axis)


def bvh_text(
    clip: Clip, unit: str = "cm", order: str = "ZXY", decimals: int | None = None, y_up: bool = True
) -> str:
    """BVH text for a clip: root with 6 channels, 3 rotation channels per joint in ``order`` (intrinsic), plus
    position channels on joints that have ``joint_translations``. ``y_up`` writes the conventional Y-up axes.
    ``decimals`` defaults to enough digits for 1e-8 m length resolution (and at least 6 for degrees)."""
    if unit not in UNIT_SCALES:
        raise ValueError(f"unknown unit {unit!r}; expected one of {sorted(UNIT_SCALES)}")
    if sorted(order.upper()) != ["X", "Y", "Z"]:
        raise ValueError(f"rotation order must be a permutation of XYZ, got {order!r}")
    order = order.upper()
    if decimals is None:
        decimals = max(6, int(np.ceil(np.log10(UNIT_SCALES[unit] / 1e-8))))
    c = clip.to_y_up() if y_up else clip
    s = 1.0 / UNIT_SCALES[unit]
    moved = np.zeros(c.num_joints, dtype=bool)
    if c.joint_translations is not None:
        moved = np.any(c.joint_translations != 0, axis=(0, 2))
    rot_names = " ".join(f"{a}rotation" for a in order)

    def num(v: float) -> str:
        txt = f"{v:.{decimals}f}".rstrip("0").rstrip(".")
        return "0" if txt == "-0" else txt
    out: list[str] = ["HIERARCHY"]
    columns: list[np.ndarray] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gimbal-lock warnings: the angles still give the same rotation
        euler = np.rad2deg(quat.to_scipy(c.rotations).as_euler(order)).reshape(c.num_frames, c.num_joints, 3)

    def emit(k: int, depth: int) -> None:
        ind = "\t" * depth
        kw = "ROOT" if k == 0 else "JOINT"
        off = np.zeros(3) if k == 0 else c.offsets[k] * s
        out.append(f"{ind}{kw} {c.joint_names[k]}")
        out.append(f"{ind}{{")
        out.append(f"{ind}\tOFFSET " + " ".join(num(v) for v in off))
        if k == 0:
            out.append(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition {rot_names}")
            columns.append(c.root_translation * s)
        elif moved[k]:
            out.append(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition {rot_names}")
            columns.append(c.joint_translations[:, k] * s)
        else:
            out.append(f"{ind}\tCHANNELS 3 {rot_names}")
        columns.append(euler[:, k])
        kids = c.children(k)
        for ch in kids:
            emit(ch, depth + 1)
        if k in c.end_sites or not kids:
            end = c.end_sites.get(k, np.zeros(3)) * s
            out.append(f"{ind}\tEnd Site")
            out.append(f"{ind}\t{{")
            out.append(f"{ind}\t\tOFFSET " + " ".join(num(v) for v in end))
            out.append(f"{ind}\t}}")
        out.append(f"{ind}}}")

    emit(0, 0)
    out += ["MOTION", f"Frames: {c.num_frames}", f"Frame Time: {1.0 / c.fps:.10g}"]
    buf = io.StringIO()
    np.savetxt(buf, np.concatenate(columns, axis=1), fmt=f"%.{decimals}f", delimiter=" ")
    motion = re.sub(r"(\d)\.?0+(?= |$)", r"\1", buf.getvalue(), flags=re.M)
    motion = re.sub(r"(?<![\d.])-0(?= |$)", "0", motion, flags=re.M)
    return "\n".join(out) + "\n" + motion


def write_bvh(
    clip: Clip, path: str | Path, unit: str = "cm", order: str = "ZXY", decimals: int | None = None
) -> Path:
    """Write a clip as a Y-up BVH file atomically (temporary name, then os.replace); returns the path."""
    path = Path(path)
    text = bvh_text(clip, unit=unit, order=order, decimals=decimals)
    atomic_write(path, text)
    return path
