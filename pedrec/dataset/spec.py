"""Dataset specs: one string names a dataset of any supported kind and opens it as a list of Samples.

Format: ``[NAME=][KIND:]PATH[:IMAGES][,key=value...]``

- ``DIR`` or ``pedrec:DIR``: a PedRec dataset directory (has manifest.json).
- ``coco:ANN.json[:IMAGES_DIR][,mebow=FILE]``: COCO person keypoints; images default to the JSON's folder;
  ``mebow=`` adds MEBOW body-orientation labels (``require_orientation=1`` keeps only labelled persons).
- ``h36m:ROOT_OR_NPZ[,split=test][,fps=10][,subsample=1][,subjects=S9+S11]``: mmpose-layout Human3.6M.
- ``tud:DIR[,split=test]``: TUD multiview pedestrians.
- ``real_persons:persons.json``: the real-photo check set.

KIND may be left out for a PedRec directory and for JSON files whose content tells the kind (a JSON list
is a persons.json, an object with ``annotations`` a COCO file). The kinds, their options and their readers
live in :mod:`pedrec.dataset.kinds` (shared with the training config and `simgen stats`). Torch-free.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from pedrec.dataset.kinds import KIND_NAMES, check_options, dataset_kind, open_kind
from pedrec.dataset.sample import Sample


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
_KIND_WORD = re.compile(r"[a-z][a-z0-9_]*")  # what a KIND: prefix looks like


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
        raise FileNotFoundError(f"{path}: dataset not found")
    if path.suffix.lower() != ".json":
        raise ValueError(f"{path}: cannot tell the dataset kind; prefix it with one of {', '.join(KIND_NAMES)}")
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
    if sep and first in KIND_NAMES:
        kind, body = first, rest
    elif sep and _KIND_WORD.fullmatch(first) and not Path(body).exists():
        dataset_kind(first)  # raises: an unknown kind, listing the known ones
    images = None
    if kind == "coco" and ":" in body:
        body, images_text = body.split(":", 1)
        images = Path(images_text)
    path = Path(body)
    kind = kind or detect_kind(path)
    check_options(kind, options, f"dataset spec {spec!r}")
    return DatasetSpec(kind=kind, path=path, images=images, name=name, options=options, text=spec)


def open_samples(spec: str | DatasetSpec) -> tuple[Sequence[Sample], DatasetSpec]:
    """Open a dataset spec -> (a sequence of Samples, the parsed spec), through :mod:`pedrec.dataset.kinds`."""
    s = parse_spec(spec) if isinstance(spec, str) else spec
    return open_kind(s.kind, s.path, s.images, s.options), s
