"""Shared fixtures for the reach tests: the built-in tubes are computed once per session."""

from __future__ import annotations

import pytest

from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.tube import Tube


@pytest.fixture(scope="session")
def docking_tube() -> Tube:
    return compute_tube(load_spec("docking"), cache=False)


@pytest.fixture(scope="session")
def lateral_tube() -> Tube:
    return compute_tube(load_spec("docking_lateral04"), cache=False)


@pytest.fixture(scope="session")
def kinematic_tube() -> Tube:
    return Tube(load_spec("docking_kinematic"))
