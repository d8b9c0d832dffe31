"""Fixtures of the export tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from .hand_data import build


@pytest.fixture(scope="session")
def hand_dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return build(tmp_path_factory.mktemp("export") / "hand")
