"""MEBOW orientation files: parsing, key format and the MEBOW -> PedRec phi mapping."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pedrec.dataset.mebow import load_mebow_orientations, mebow_key, mebow_phi


def _write(tmp_path: Path, data: dict, name: str) -> Path:
    p = tmp_path / name
    p.write_text(json.dumps(data))
    return p


def test_reads_keys_and_degrees(tmp_path: Path) -> None:
    p = _write(tmp_path, {"785_442619": 0, "197388_531914": 272.5}, "val_hoe.json")
    assert load_mebow_orientations(p) == {"785_442619": 0.0, "197388_531914": 272.5}
    assert mebow_key(785, 442619) == "785_442619"
    # MEBOW 0 deg faces away from the camera = PedRec phi 90; 90 -> 180 (facing image-left), 270 -> 0
    assert mebow_phi({"a": 0.0, "b": 90.0, "c": 270.0, "d": 355.0}) == pytest.approx(
        {"a": 90.0, "b": 180.0, "c": 0.0, "d": 85.0}
    )


def test_mebow_file_errors(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="missing_hoe.json"):
        load_mebow_orientations(tmp_path / "missing_hoe.json")
    with pytest.raises(ValueError, match="'785-442619'"):
        load_mebow_orientations(_write(tmp_path, {"785-442619": 10}, "bad.json"))
    with pytest.raises(ValueError, match="'785_1'"):
        load_mebow_orientations(_write(tmp_path, {"785_1": "north"}, "bad2.json"))
    assert mebow_phi({"1_2": 300.0}) == {"1_2": pytest.approx(30.0)}
