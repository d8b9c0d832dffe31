"""Shared test fixtures. ../shared (beside the repo root) holds real data; tests that need it skip
only when it is absent (a user's clone), never otherwise."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

REPO_ROOT = Path(__file__).resolve().parents[1]
SHARED_DIR = (REPO_ROOT / ".." / "shared").resolve()


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Tests marked slow run first, the rest keep their order: with several workers (``make test``: pytest-xdist
    ``-n auto --dist loadfile``, files in the order of their first test) the longest tests start early instead of
    leaving one worker busy at the end."""
    items.sort(key=lambda item: item.get_closest_marker("slow") is None)


@pytest.fixture(scope="session", autouse=True)
def _private_precision_cache(tmp_path_factory):
    """The precision probe's cache (pedrec.train.precision) goes to a temporary folder, not the user's ~/.cache;
    subprocesses (the bench tests) inherit it."""
    old = os.environ.get("PEDREC_CACHE_DIR")
    os.environ["PEDREC_CACHE_DIR"] = str(tmp_path_factory.mktemp("pedrec_cache"))
    yield
    if old is None:
        os.environ.pop("PEDREC_CACHE_DIR", None)
    else:
        os.environ["PEDREC_CACHE_DIR"] = old


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The ../shared folder with real test data; skips when a user's clone has none."""
    if not SHARED_DIR.is_dir():
        pytest.skip(f"real test data not available: {SHARED_DIR} is absent (it ships beside the repo in CI)")
    return SHARED_DIR


@pytest.fixture(scope="session")
def shared_data(shared_dir: Path) -> Path:
    return shared_dir / "data"
