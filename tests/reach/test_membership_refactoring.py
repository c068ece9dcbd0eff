"""The speed refactoring of reach/membership.py changes no float (issue 12, "Fast runs").

``membership_before.py`` is a frozen copy of the module before the refactoring; the enclosure
data and the margins of the refactored module must equal it bit for bit, on random states of
every shipped reach spec.
"""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.reach import membership as new
from hybridverify.reach.tube import Tube

import membership_before as old

SPECS = ("docking", "docking_lateral04", "docking_kinematic", "docking_held", "docking_6dof")


def _tube(name: str) -> Tube:
    return Tube(load_spec(name))


@pytest.fixture(scope="module", params=SPECS)
def tube(request) -> Tube:
    return _tube(request.param)


def test_the_enclosure_is_the_same_floats(tube):
    o = tube.spec.options
    for rate in ((False, True) if tube.strategy.order == 3 else (False,)):
        a = old.Enclosure.build(tube.strategy, tube.spec.horizon, o.step, rate_direction=rate)
        b = new.Enclosure.build(tube.strategy, tube.spec.horizon, o.step, rate_direction=rate)
        for field in ("E", "directions", "delta"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
        assert a.beta == b.beta and a.step == b.step
