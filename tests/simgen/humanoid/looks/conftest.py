"""Fixtures for looks: two Anny bodies built by the dev stand-in (tools/anny_standin.py, not the production
converter, which the bodies side owns). Session-scoped: the Anny model builds once (~10 s)."""

from __future__ import annotations

import pytest

from tools.anny_standin import anny_body_mesh


@pytest.fixture(scope="session")
def adult_mesh():
    return anny_body_mesh(gender=0.5, age=0.667, muscle=0.5, weight=0.5, height=0.5, proportions=0.5)


@pytest.fixture(scope="session")
def child_mesh():
    return anny_body_mesh(gender=0.2, age=0.25, muscle=0.4, weight=0.6, height=0.3, proportions=0.5)
