"""Fixtures for looks: two Anny bodies' rest surfaces from the production provider (simgen.humanoid.bodies.anny,
built from the shipped basis: no Anny model build). Session-scoped."""

from __future__ import annotations

import pytest

from simgen.humanoid.bodies.anny import AnnyBody, build_anny


@pytest.fixture(scope="session")
def adult_mesh():
    return build_anny(AnnyBody(gender=0.5, age=0.667, muscle=0.5, weight=0.5, stature=0.5, proportions=0.5)).body_mesh


@pytest.fixture(scope="session")
def child_mesh():
    return build_anny(AnnyBody(gender=0.2, age=0.25, muscle=0.4, weight=0.6, stature=0.3, proportions=0.5)).body_mesh
