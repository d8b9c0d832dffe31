"""MEBOW body-orientation labels for COCO persons.

MEBOW (Wu et al., CVPR 2020) ships ``train_hoe.json`` / ``val_hoe.json``: one JSON object mapping
``"<image_id>_<annotation_id>"`` (COCO ids) to the body orientation in degrees. MEBOW's 0 deg is a
person facing away from the camera; :func:`pedrec.geometry.mebow_to_phi` turns it into PedRec body
phi. MEBOW labels body phi only (no theta, no head).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from pedrec.dataset.files import load_json
from pedrec.geometry import mebow_to_phi

_KEY = re.compile(r"^\d+_\d+$")


def mebow_key(image_id: int, annotation_id: int) -> str:
    """The MEBOW key of a COCO person annotation."""
    return f"{int(image_id)}_{int(annotation_id)}"


def load_mebow_orientations(path: str | Path) -> dict[str, float]:
    """Read a MEBOW orientation JSON: ``{"<image_id>_<annotation_id>": degrees}`` -> the same dict (floats).

    Raises FileNotFoundError for a missing file and ValueError naming the file and the bad key.
    """
    data = load_json(path, "MEBOW orientation file")
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a JSON object mapping '<image_id>_<annotation_id>' to degrees")
    out: dict[str, float] = {}
    for key, value in data.items():
        if not _KEY.match(key):
            raise ValueError(f"{path}: key {key!r} is not '<image_id>_<annotation_id>'")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise ValueError(f"{path}: key {key!r} has a non-numeric orientation {value!r}")
        out[key] = float(value)
    return out


def mebow_phi(orientations: dict[str, float]) -> dict[str, float]:
    """MEBOW degrees -> PedRec body phi (degrees), per key."""
    if not orientations:
        return {}
    keys = list(orientations)
    phi = mebow_to_phi(np.array([orientations[k] for k in keys], dtype=np.float64))
    return dict(zip(keys, phi.tolist(), strict=True))
