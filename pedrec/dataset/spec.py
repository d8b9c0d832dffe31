"""Dataset specs: one string names a dataset of any supported kind and opens it as a list of Samples.

Format: ``[NAME=][KIND:]PATH[:IMAGES][,key=value...]``

- ``DIR`` or ``pedrec:DIR``: a PedRec dataset directory (has manifest.json).
- ``coco:ANN.json[:IMAGES_DIR][,mebow=FILE]``: COCO person keypoints; images default to the JSON's folder;
  ``mebow=`` adds MEBOW body-orientation labels (``require_orientation=1`` keeps only labelled persons).
- ``h36m:ROOT_OR_NPZ[,split=test][,fps=10][,subsample=1][,subjects=S9+S11]``: mmpose-layout Human3.6M.
- ``tud:DIR[,split=test]``: TUD multiview pedestrians.
- ``real_persons:persons.json``: the real-photo check set.

KIND may be left out for a PedRec directory and for JSON files whose content tells the kind (a JSON list
is a persons.json, an object with ``annotations`` a COCO file). Torch-free.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pedrec.dataset.sample import Sample

KINDS: tuple[str, ...] = ("pedrec", "coco", "mebow", "real_persons", "h36m", "tud")
#: Options each kind accepts after the path (``,key=value``).
KIND_OPTIONS: dict[str, tuple[str, ...]] = {
    "pedrec": (),
    "coco": ("mebow", "require_orientation", "min_keypoints"),
    "mebow": ("coco",),
    "real_persons": (),
    "h36m": ("split", "fps", "subsample", "subjects"),
    "tud": ("split",),
}


@dataclass
class DatasetSpec:
    """A parsed dataset spec."""

    kind: str
    path: Path
    images: Path | None = None
    name: str | None = None
    options: dict[str, str] = field(default_factory=dict)
    text: str = ""


_MEBOW_KEY = re.compile(r"\d+_\d+")  # "<image_id>_<annotation_id>"


def detect_kind(path: Path) -> str:
    """Guess the dataset kind of a path from its layout or its first bytes (JSON files)."""
    if path.is_dir():
        if (path / "manifest.json").is_file():
            return "pedrec"
        raise ValueError(
            f"{path}: a directory without manifest.json; prefix it with its kind (h36m:DIR, tud:DIR) "
            "or give a PedRec dataset directory"
        )
    if not path.is_file():
        raise FileNotFoundError(f"dataset not found: {path}")
    if path.suffix.lower() != ".json":
        raise ValueError(f"{path}: cannot tell the dataset kind; prefix it with one of {', '.join(KINDS)}")
    with open(path, encoding="utf-8", errors="replace") as f:
        head = f.read(1 << 16).lstrip()
    if head.startswith("["):
        return "real_persons"
    if '"annotations"' in head or '"images"' in head:
        return "coco"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not valid JSON (line {exc.lineno}): {exc.msg}") from None
    if isinstance(data, dict) and "annotations" in data:
        return "coco"
    if (
        isinstance(data, dict)
        and data
        and all(isinstance(v, (int, float)) and _MEBOW_KEY.fullmatch(str(k)) for k, v in data.items())
    ):
        return "mebow"
    raise ValueError(f"{path}: not a COCO keypoints, MEBOW or persons.json file")


def parse_spec(spec: str) -> DatasetSpec:
    """Parse ``[NAME=][KIND:]PATH[:IMAGES][,key=value...]`` (see the module doc); checks option names."""
    text = spec.strip()
    if not text:
        raise ValueError("empty dataset spec")
    name = None
    head = text.split(",", 1)[0]
    if "=" in head and not head.startswith(("/", ".")):
        name, text = text.split("=", 1)
    parts = text.split(",")
    # Options are the trailing key=value parts; anything before them belongs to the path.
    n_path = len(parts)
    while n_path > 1 and "=" in parts[n_path - 1]:
        n_path -= 1
    body, options = ",".join(parts[:n_path]), {}
    for opt in parts[n_path:]:
        key, _, value = opt.partition("=")
        options[key.strip()] = value.strip()
    kind = None
    first, sep, rest = body.partition(":")
    if sep and first in KINDS:
        kind, body = first, rest
    images = None
    if kind == "coco" and ":" in body:
        body, images_text = body.split(":", 1)
        images = Path(images_text)
    path = Path(body)
    kind = kind or detect_kind(path)
    bad = sorted(set(options) - set(KIND_OPTIONS[kind]))
    if bad:
        allowed = ", ".join(KIND_OPTIONS[kind]) or "none"
        raise ValueError(f"dataset spec {spec!r}: unknown option(s) {bad} for kind {kind!r} (allowed: {allowed})")
    return DatasetSpec(kind=kind, path=path, images=images, name=name, options=options, text=spec)


def _int_option(spec: DatasetSpec, key: str, default: int) -> int:
    value = spec.options.get(key)
    if value is None:
        return default
    try:
        return int(value)
    except ValueError:
        raise ValueError(f"dataset spec {spec.text!r}: option {key}={value!r} is not an integer") from None


def open_samples(spec: str | DatasetSpec) -> tuple[Sequence[Sample], DatasetSpec]:
    """Open a dataset spec -> (a sequence of Samples, the parsed spec)."""
    s = parse_spec(spec) if isinstance(spec, str) else spec
    if s.kind == "pedrec":
        from pedrec.dataset.reader import DatasetReader

        return DatasetReader(s.path), s
    if s.kind in ("coco", "mebow"):
        from pedrec.dataset.coco import CocoKeypoints

        if s.kind == "mebow":
            if "coco" not in s.options:
                raise ValueError(f"dataset spec {s.text!r}: a MEBOW file needs ,coco=ANN.json (its COCO annotations)")
            ann, orient = Path(s.options["coco"]), s.path
            require = True
        else:
            ann, orient = s.path, s.options.get("mebow")
            require = bool(_int_option(s, "require_orientation", 0))
        images = s.images or ann.parent
        ds = CocoKeypoints(
            ann,
            images,
            orientations=orient,
            require_orientation=require,
            min_keypoints=_int_option(s, "min_keypoints", 1),
        )
        return ds, s
    if s.kind == "real_persons":
        from pedrec.dataset.real_persons import RealPersons

        return RealPersons(s.path), s
    if s.kind == "h36m":
        return _open_h36m(s), s
    if s.kind == "tud":
        from pedrec.dataset.tud import TudMultiview

        return TudMultiview(s.path, split=s.options.get("split", "test")), s
    raise ValueError(f"unknown dataset kind {s.kind!r}; expected one of {', '.join(KINDS)}")


def _open_h36m(s: DatasetSpec) -> Sequence[Sample]:
    """H36M from a root folder (split/fps options) or one annotation npz; cameras.pkl is optional."""
    from pedrec.dataset.h36m import H36M

    subjects = s.options.get("subjects")
    return H36M.open(
        s.path,
        split=s.options.get("split", "test"),
        fps=_int_option(s, "fps", 10),
        subsample=_int_option(s, "subsample", 1),
        subjects=subjects.split("+") if subjects else None,
    )
