"""Clips shared by the retargeting tests (read once per session)."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def cmu(shared_data: Path) -> Path:
    return shared_data / "cmu_mocap"


@pytest.fixture(scope="session")
def clip_02_01(cmu: Path):
    from simgen.mocap.bvh import read_bvh

    return read_bvh(cmu / "mb_friendly" / "02_01.bvh")


@pytest.fixture(scope="session")
def clip_16_36(cmu: Path):
    from simgen.mocap.bvh import read_bvh

    return read_bvh(cmu / "daz_friendly" / "16_36.bvh")


@pytest.fixture(scope="session")
def walk_clip():
    from simgen.mocap.procedural import MOTIONS

    return MOTIONS["walk"](seed=1, duration=2.0, heading_deg=60.0)
