"""Shared test fixtures. ../shared (beside the repo root) holds real data; tests that need it skip
only when it is absent (a user's clone), never otherwise."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED_DIR = (REPO_ROOT / ".." / "shared").resolve()


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The ../shared folder with real test data; skips when a user's clone has none."""
    if not SHARED_DIR.is_dir():
        pytest.skip(f"real test data not available: {SHARED_DIR} is absent (it ships beside the repo in CI)")
    return SHARED_DIR


@pytest.fixture(scope="session")
def shared_data(shared_dir: Path) -> Path:
    return shared_dir / "data"
