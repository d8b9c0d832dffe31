"""CMU / Acclaim ASF (skeleton) and AMC (motion) readers producing a `Clip`.

ASF semantics used (the Acclaim convention the CMU viewer follows):
- ``:units length L`` means file lengths are inches x L, so metres = value * 0.0254 / L (CMU: L = 0.45);
  ``angle deg|rad`` applies to ``axis``, ``orientation`` and ``limits`` (AMC's ``:DEGREES``/``:RADIANS`` override it
  for motion values).
- Each bone has a rest ``direction`` (unit, world frame), ``length`` and ``axis ax ay az ORDER``: the bone's local
  axes C (world frame), rotations applied in ORDER (XYZ: R = Rz Ry Rx). A frame's dof values build M the same way,
  applied in ``dof`` order, and the bone's rotation relative to its parent is L = C M C^-1.
- The root's ``order`` lists the AMC root channels (TX TY TZ RX RY RZ in any order); ``axis`` and ``orientation``
  give its C; ``position`` adds to the AMC translation.
Clip joint k is bone k's start point (its parent's end); its offset is the parent bone's vector (zero under the
root); leaf bones get an End Site at their end. Joint 0 is named "root". The clip is Y-up like the files.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from simgen.mocap import quaternion as quat
from simgen.mocap.bvh import decode_text
from simgen.mocap.clip import UNIT_SCALES, Clip
from simgen.mocap.errors import MocapParseError

_ROT_DOFS = ("rx", "ry", "rz")
_ROOT_CHANNELS = ("tx", "ty", "tz", "rx", "ry", "rz")
_LIMIT_RE = re.compile(r"\(\s*([^\s()]+)\s+([^\s()]+)\s*\)")


@dataclass
class AsfBone:
    """One ASF bone. Angles in radians; length in file units; limits per dof in radians."""

    name: str
    direction: np.ndarray
    length: float
    axis: np.ndarray
    axis_order: str
    dofs: list[str] = field(default_factory=list)
    limits: list[tuple[float, float]] = field(default_factory=list)
    line: int = 0


@dataclass
class AsfSkeleton:
    """A parsed ASF: units, root setup, bones and hierarchy (``children``: name -> child names, root is "root")."""

    path: str
    name: str
    mass_unit: float
    length_unit: float
    angle_unit: str
    root_order: list[str]
    root_axis_order: str
    root_position: np.ndarray
    root_orientation: np.ndarray
    bones: dict[str, AsfBone]
    children: dict[str, list[str]]
    order: list[str]

    @property
    def metres_per_unit(self) -> float:
        return 0.0254 / self.length_unit


def _lines(text: str) -> list[tuple[int, str]]:
    """(1-based line number, stripped text) for non-blank, non-comment lines."""
    out = []
    for i, ln in enumerate(text.splitlines()):
        s = ln.strip()
        if s and not s.startswith("#"):
            out.append((i + 1, s))
    return out


def _num(tok: str, path: str, line: int, what: str, allow_inf: bool = False) -> float:
    try:
        v = float(tok)
    except ValueError:
        raise MocapParseError(path, line, f"bad number {tok!r} in {what}") from None
    if np.isnan(v) or (not allow_inf and not np.isfinite(v)):
        raise MocapParseError(path, line, f"non-finite number {tok!r} in {what}")
    return v


def _order(tok: str, path: str, line: int) -> str:
    if sorted(tok.upper()) != ["X", "Y", "Z"]:
        raise MocapParseError(path, line, f"bad axis order {tok!r} (expected a permutation of XYZ)")
    return tok.upper()


def parse_asf(text: str, path: str | Path = "<string>") -> AsfSkeleton:
    """Parse ASF text; malformed input raises `MocapParseError`."""
    path = str(path)
    lines = _lines(text)
    if not lines:
        raise MocapParseError(path, 1, "empty file")
    units = {"mass": 1.0, "length": 1.0, "angle": "deg"}
    root: dict[str, object] = {}
    bones: dict[str, AsfBone] = {}
    hier: list[tuple[int, list[str]]] = []
    name = ""
    i = 0
    n = len(lines)
    seen: set[str] = set()
    while i < n:
        line, s = lines[i]
        if not s.startswith(":"):
            raise MocapParseError(path, line, f"expected a ':section', got {s[:40]!r}")
        parts = s.split()
        sec = parts[0].lower()
        if sec in seen:
            raise MocapParseError(path, line, f"second {sec} section")
        seen.add(sec)
        i += 1
        body_start = i
        while i < n and not lines[i][1].startswith(":"):
            i += 1
        body = lines[body_start:i]
        if sec == ":version" or sec == ":skin":
            continue
        if sec == ":name":
            name = " ".join(parts[1:])
        elif sec == ":documentation":
            continue
        elif sec == ":units":
            for bl, bs in body:
                kv = bs.split()
                if len(kv) != 2 or kv[0].lower() not in units:
                    raise MocapParseError(path, bl, f"bad :units entry {bs[:40]!r}")
                key = kv[0].lower()
                if key == "angle":
                    if kv[1].lower() not in ("deg", "rad"):
                        raise MocapParseError(path, bl, f"angle unit must be deg or rad, got {kv[1]!r}")
                    units["angle"] = kv[1].lower()
                else:
                    v = _num(kv[1], path, bl, f"{key} unit")
                    if v <= 0:
                        raise MocapParseError(path, bl, f"{key} unit must be positive")
                    units[key] = v
        elif sec == ":root":
            root = _parse_root(body, path, line)
        elif sec == ":bonedata":
            bones = _parse_bones(body, path, units["angle"] == "deg")
        elif sec == ":hierarchy":
            items = [(bl, bs.split()) for bl, bs in body]
            if not items or items[0][1] != ["begin"]:
                raise MocapParseError(path, line, ":hierarchy must start with 'begin'")
            if items[-1][1] != ["end"]:
                raise MocapParseError(path, items[-1][0], ":hierarchy must end with 'end'")
            hier = [(bl, toks) for bl, toks in items[1:-1]]
        else:
            raise MocapParseError(path, line, f"unknown section {parts[0]!r}")
    for req in (":root", ":bonedata", ":hierarchy"):
        if req not in seen:
            raise MocapParseError(path, lines[-1][0], f"missing {req} section")
    deg = units["angle"] == "deg"
    children, order = _resolve_hierarchy(hier, bones, path)
    ang = np.deg2rad if deg else (lambda v: np.asarray(v, dtype=float))
    return AsfSkeleton(
        path=path,
        name=name,
        mass_unit=float(units["mass"]),
        length_unit=float(units["length"]),
        angle_unit=str(units["angle"]),
        root_order=root["order"],
        root_axis_order=root["axis"],
        root_position=np.asarray(root["position"], dtype=float),
        root_orientation=ang(np.asarray(root["orientation"], dtype=float)),
        bones=bones,
        children=children,
        order=order,
    )


def _parse_root(body: list[tuple[int, str]], path: str, line: int) -> dict[str, object]:
    root: dict[str, object] = {}
    for bl, bs in body:
        kv = bs.split()
        key = kv[0].lower()
        if key == "order":
            chans = [c.lower() for c in kv[1:]]
            if any(c not in _ROOT_CHANNELS for c in chans) or len(set(chans)) != len(chans):
                raise MocapParseError(path, bl, f"bad root order {' '.join(kv[1:])!r}")
            root["order"] = chans
        elif key == "axis":
            if len(kv) != 2:
                raise MocapParseError(path, bl, "root axis needs one order such as XYZ")
            root["axis"] = _order(kv[1], path, bl)
        elif key in ("position", "orientation"):
            if len(kv) != 4:
                raise MocapParseError(path, bl, f"root {key} needs 3 numbers")
            root[key] = [_num(t, path, bl, f"root {key}") for t in kv[1:]]
        else:
            raise MocapParseError(path, bl, f"unknown keyword {kv[0]!r} in :root")
    for req in ("order", "axis", "position", "orientation"):
        if req not in root:
            raise MocapParseError(path, line, f":root lacks {req!r}")
    return root


def _parse_bones(body: list[tuple[int, str]], path: str, deg: bool) -> dict[str, AsfBone]:
    bones: dict[str, AsfBone] = {}
    cur: dict[str, object] | None = None
    limits_text: list[tuple[int, str]] = []
    in_limits = False
    for bl, bs in body:
        kv = bs.split()
        key = kv[0].lower()
        if cur is None:
            if kv != ["begin"]:
                raise MocapParseError(path, bl, f"expected 'begin' in :bonedata, got {bs[:40]!r}")
            cur = {"line": bl}
            limits_text = []
            in_limits = False
            continue
        if in_limits and bs.startswith("("):
            limits_text.append((bl, bs))
            continue
        in_limits = False
        if key == "end":
            bone = _finish_bone(cur, limits_text, path, deg)
            if bone.name in bones or bone.name == "root":
                raise MocapParseError(path, bone.line, f"duplicate bone name {bone.name!r}")
            bones[bone.name] = bone
            cur = None
        elif key in cur:
            raise MocapParseError(path, bl, f"second {key!r} in a bone")
        elif key == "id" or key == "name":
            if len(kv) != 2:
                raise MocapParseError(path, bl, f"{key} needs one value")
            cur[key] = kv[1]
        elif key == "direction":
            if len(kv) != 4:
                raise MocapParseError(path, bl, "direction needs 3 numbers")
            cur[key] = np.array([_num(t, path, bl, "direction") for t in kv[1:]])
        elif key == "length":
            if len(kv) != 2:
                raise MocapParseError(path, bl, "length needs one number")
            cur[key] = _num(kv[1], path, bl, "length")
        elif key == "axis":
            if len(kv) != 5:
                raise MocapParseError(path, bl, "axis needs 3 angles and an order, e.g. 'axis 0 0 20 XYZ'")
            cur[key] = (np.array([_num(t, path, bl, "axis") for t in kv[1:4]]), _order(kv[4], path, bl))
        elif key == "dof":
            dofs = [d.lower() for d in kv[1:]]
            for d in dofs:
                if d in ("tx", "ty", "tz", "l"):
                    raise MocapParseError(path, bl, f"translation dof {d!r} on a bone is not supported")
                if d not in _ROT_DOFS:
                    raise MocapParseError(path, bl, f"unknown dof {d!r}")
            if len(set(dofs)) != len(dofs) or not dofs:
                raise MocapParseError(path, bl, "dof needs distinct rx/ry/rz entries")
            cur[key] = dofs
        elif key == "limits":
            cur[key] = True
            limits_text.append((bl, bs[len(kv[0]) :].strip()))
            in_limits = True
        elif key in ("bodymass", "cofmass"):
            cur[key] = kv[1:]
        else:
            raise MocapParseError(path, bl, f"unknown keyword {kv[0]!r} in a bone")
    if cur is not None:
        raise MocapParseError(path, body[-1][0] if body else 1, "bone block without 'end'")
    return bones


def _finish_bone(cur: dict, limits_text: list[tuple[int, str]], path: str, deg: bool) -> AsfBone:
    line = int(cur["line"])
    for req in ("name", "direction", "length", "axis"):
        if req not in cur:
            raise MocapParseError(path, line, f"bone lacks {req!r}")
    dofs = cur.get("dof", [])
    limits: list[tuple[float, float]] = []
    for bl, txt in limits_text:
        pairs = _LIMIT_RE.findall(txt)
        if not pairs or _LIMIT_RE.sub("", txt).strip():
            raise MocapParseError(path, bl, f"bad limits {txt[:40]!r}")
        for lo, hi in pairs:
            a, b = _num(lo, path, bl, "limits", True), _num(hi, path, bl, "limits", True)
            limits.append((np.deg2rad(a), np.deg2rad(b)) if deg else (a, b))
    if limits_text and len(limits) != len(dofs):
        raise MocapParseError(path, limits_text[0][0], f"{len(limits)} limits for {len(dofs)} dofs")
    direction = np.asarray(cur["direction"], dtype=float)
    norm = float(np.linalg.norm(direction))
    if norm < 1e-12 and cur["length"] != 0:
        raise MocapParseError(path, line, "zero bone direction")
    axis, order = cur["axis"]
    return AsfBone(
        name=str(cur["name"]),
        direction=direction / norm if norm > 0 else direction,
        length=float(cur["length"]),
        axis=np.deg2rad(axis) if deg else axis,
        axis_order=order,
        dofs=list(dofs),
        limits=limits,
        line=line,
    )


def _resolve_hierarchy(
    hier: list[tuple[int, list[str]]], bones: dict[str, AsfBone], path: str
) -> tuple[dict[str, list[str]], list[str]]:
    children: dict[str, list[str]] = {}
    parent_of: dict[str, str] = {}
    for bl, toks in hier:
        if len(toks) < 2:
            raise MocapParseError(path, bl, "hierarchy line needs a parent and at least one child")
        parent, kids = toks[0], toks[1:]
        if parent != "root" and parent not in bones:
            raise MocapParseError(path, bl, f"undefined parent {parent!r} in :hierarchy")
        for k in kids:
            if k not in bones:
                raise MocapParseError(path, bl, f"undefined bone {k!r} in :hierarchy")
            if k in parent_of:
                raise MocapParseError(path, bl, f"bone {k!r} has two parents")
            parent_of[k] = parent
            children.setdefault(parent, []).append(k)
    order: list[str] = []
    stack = ["root"]
    visited = {"root"}
    while stack:
        b = stack.pop()
        order.append(b)
        for k in reversed(children.get(b, [])):
            if k in visited:  # unreachable with single parents, kept as a guard
                raise MocapParseError(path, bones[k].line, f"hierarchy cycle at bone {k!r}")
            visited.add(k)
            stack.append(k)
    for b in bones.values():
        if b.name not in visited:
            raise MocapParseError(path, b.line, f"bone {b.name!r} is not connected to root (cycle or no parent)")
    return children, order


def read_asf(path: str | Path) -> AsfSkeleton:
    path = Path(path)
    return parse_asf(decode_text(path.read_bytes(), str(path)), path)


def _rot(angles: np.ndarray, order: str) -> Rotation:
    """Rotations applied in ``order`` (first letter first) by ``angles`` (..., len(order)) radians."""
    return Rotation.from_euler(order.lower(), angles)


def parse_amc(text: str, skeleton: AsfSkeleton, path: str | Path = "<string>", fps: float = 120.0) -> Clip:
    """A `Clip` (metres, Y-up) from AMC text on a parsed ASF skeleton. CMU captured at 120 fps (not in the file)."""
    path = str(path)
    lines = _lines(text)
    if not lines:
        raise MocapParseError(path, 1, "empty file")
    deg = skeleton.angle_unit == "deg"
    i = 0
    while i < len(lines) and lines[i][1].startswith(":"):
        line, s = lines[i]
        key = s.split()[0].upper()
        if key == ":DEGREES":
            deg = True
        elif key == ":RADIANS":
            deg = False
        elif key != ":FULLY-SPECIFIED":
            raise MocapParseError(path, line, f"unknown keyword {s.split()[0]!r} in AMC header")
        i += 1
    ndof = {"root": len(skeleton.root_order)}
    ndof.update({b.name: len(b.dofs) for b in skeleton.bones.values() if b.dofs})
    start: dict[str, int] = {}
    c = 0
    for b in skeleton.order:
        if b in ndof:
            start[b] = c
            c += ndof[b]
    n_cols = c
    toks: list[str] = []
    cols: list[int] = []
    tok_lines: list[int] = []
    frame_of: list[int] = []
    n_frames = 0
    expected = None
    names_in_frame: set[str] = set()

    def close_frame(line: int) -> None:
        missing = set(ndof) - names_in_frame
        if missing:
            raise MocapParseError(path, line, f"frame {expected} lacks {sorted(missing)[0]!r} (truncated?)")

    for line, s in lines[i:]:
        parts = s.split()
        if len(parts) == 1 and re.fullmatch(r"[0-9]+", parts[0]):
            num = int(parts[0])
            if n_frames:
                close_frame(line)
            if expected is not None and num != expected + 1:
                raise MocapParseError(path, line, f"frame number {num} after {expected}: frames must be consecutive")
            expected = num
            n_frames += 1
            names_in_frame = set()
            continue
        if expected is None:
            raise MocapParseError(path, line, f"expected a frame number, got {s[:40]!r}")
        name, vals = parts[0], parts[1:]
        if name not in ndof:
            raise MocapParseError(path, line, f"unknown bone {name!r} (or a bone without dofs)")
        if name in names_in_frame:
            raise MocapParseError(path, line, f"bone {name!r} twice in frame {expected}")
        if len(vals) != ndof[name]:
            raise MocapParseError(path, line, f"{name} has {len(vals)} values, expected {ndof[name]}")
        names_in_frame.add(name)
        s0 = start[name]
        toks.extend(vals)
        cols.extend(range(s0, s0 + len(vals)))
        tok_lines.extend([line] * len(vals))
        frame_of.extend([n_frames - 1] * len(vals))
    if n_frames == 0:
        raise MocapParseError(path, lines[-1][0], "no frames")
    close_frame(lines[-1][0])
    try:
        flat = np.array(toks, dtype=np.float64)
    except ValueError:
        for t, ln in zip(toks, tok_lines, strict=True):
            _num(t, path, ln, "frame data")
        raise MocapParseError(path, lines[-1][0], "bad number in frame data") from None
    if not np.all(np.isfinite(flat)):
        k = int(np.nonzero(~np.isfinite(flat))[0][0])
        raise MocapParseError(path, tok_lines[k], f"non-finite number {toks[k]!r} in frame data")
    values = np.zeros((n_frames, n_cols))
    values[np.asarray(frame_of), np.asarray(cols)] = flat
    return _build(skeleton, values, start, deg, fps, path)


def _build(sk: AsfSkeleton, values: np.ndarray, start: dict[str, int], deg: bool, fps: float, path: str) -> Clip:
    n = values.shape[0]
    scale = sk.metres_per_unit
    names = sk.order
    index = {b: k for k, b in enumerate(names)}
    parents = [-1] + [index[_parent(sk, b)] for b in names[1:]]
    offsets = np.zeros((len(names), 3))
    end_sites = {}
    for k, b in enumerate(names[1:], start=1):
        p = _parent(sk, b)
        if p != "root":
            bp = sk.bones[p]
            offsets[k] = bp.direction * bp.length * scale
        if not sk.children.get(b):
            bone = sk.bones[b]
            end_sites[k] = bone.direction * bone.length * scale
    to_rad = np.deg2rad if deg else (lambda v: v)
    rot = np.tile(quat.IDENTITY, (n, len(names), 1))
    # root: translation channels + rotation channels in `order`
    s0 = start["root"]
    root_vals = values[:, s0 : s0 + len(sk.root_order)]
    trans = np.zeros((n, 3))
    rot_axes, rot_cols = [], []
    for col, ch in enumerate(sk.root_order):
        if ch[0] == "t":
            trans[:, "xyz".index(ch[1])] = root_vals[:, col]
        else:
            rot_axes.append(ch[1])
            rot_cols.append(col)
    c_root = _rot(sk.root_orientation, sk.root_axis_order)
    if rot_axes:
        m = _rot(to_rad(root_vals[:, rot_cols]), "".join(rot_axes))
        rot[:, 0] = quat.from_scipy(c_root * m * c_root.inv())
    root_translation = (trans + sk.root_position) * scale
    for k, b in enumerate(names[1:], start=1):
        bone = sk.bones[b]
        if not bone.dofs:
            continue
        c = _rot(bone.axis, bone.axis_order)
        s0 = start[b]
        m = _rot(to_rad(values[:, s0 : s0 + len(bone.dofs)]), "".join(d[1] for d in bone.dofs))
        rot[:, k] = quat.from_scipy(c * m * c.inv())
    limits = {
        b.name: {d: tuple(np.rad2deg(lim)) for d, lim in zip(b.dofs, b.limits, strict=False)}
        for b in sk.bones.values()
        if b.limits
    }
    unit = "cmu" if abs(scale - UNIT_SCALES["cmu"]) < 1e-12 else f"asf length {sk.length_unit:g}"
    return Clip(
        joint_names=names,
        parents=parents,
        offsets=offsets,
        rotations=rot,
        root_translation=root_translation,
        fps=fps,
        source_unit=unit,
        up_axis="y",
        end_sites=end_sites,
        name=Path(path).stem,
        meta={"limits_deg": limits, "asf": sk.path, "mass_unit": sk.mass_unit},
    )


def _parent(sk: AsfSkeleton, bone: str) -> str:
    for p, kids in sk.children.items():
        if bone in kids:
            return p
    raise KeyError(bone)


def read_amc(amc_path: str | Path, asf: AsfSkeleton | str | Path, fps: float = 120.0) -> Clip:
    """Read an AMC file on an ASF skeleton (a parsed `AsfSkeleton` or the .asf path) into a `Clip`."""
    sk = asf if isinstance(asf, AsfSkeleton) else read_asf(asf)
    amc_path = Path(amc_path)
    return parse_amc(decode_text(amc_path.read_bytes(), str(amc_path)), sk, amc_path, fps=fps)
