"""experiments/write_results.py: a run's orientation frame, from its config.yaml as written now or before the frame
moved into the model settings (read as a checkpoint's legacy frame is)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
import yaml

EXPERIMENTS = Path(__file__).resolve().parents[1] / "experiments"


@pytest.fixture
def write_results(monkeypatch):
    monkeypatch.syspath_prepend(str(EXPERIMENTS))
    sys.modules.pop("write_results", None)
    import write_results

    return write_results


@pytest.mark.parametrize(("config", "frame"), [
    ({"model": {"orientation_frame": "allocentric"}}, "allocentric"),
    ({"orientation_frame": "allocentric", "model": {"backbone": "resnet18"}}, "allocentric"),  # before it moved
    ({"model": {"backbone": "resnet18"}}, "camera"),
    ({}, "camera"),
])
def test_orientation_frame_of_a_run(tmp_path, write_results, config, frame):
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    assert write_results._orientation_frame(tmp_path) == frame
    assert write_results._orientation_frame(tmp_path / "no_run") == "camera"
