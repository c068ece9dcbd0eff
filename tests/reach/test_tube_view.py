"""The reach tube satisfies the typed view the other layers use (hybridverify.tube_view)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.tube_view import (CertifiedBoundary, OcpBoundary, PolicyView, SliceView,
                                    TubeView)


def test_tube_is_a_tube_view(docking_tube, kinematic_tube):
    assert isinstance(docking_tube, TubeView)
    assert isinstance(kinematic_tube, TubeView)      # no slices, no boundary solves
    assert all(isinstance(sl, SliceView) for sl in docking_tube.slices)
    assert isinstance(docking_tube.policy([-1.0, 0.1, 0.0, 0.0]), PolicyView)


def test_speeds_are_those_the_tube_was_computed_for(docking_tube):
    spec = docking_tube.spec
    assert docking_tube.lauv_surge == spec.model.surge
    assert docking_tube.rov_surge == spec.model.rov_surge
    other = spec.with_overrides(surge=spec.model.surge + 0.25, rov_surge=0.1)
    from hybridverify.reach.tube import Tube
    t = Tube(other)
    assert t.lauv_surge == pytest.approx(spec.model.surge + 0.25) and t.rov_surge == 0.1


def test_nothing_beyond_the_reach_radius_is_inside(docking_tube):
    R = docking_tube.reach_radius
    assert R > docking_tube.spec.target.radius
    angles = np.linspace(-math.pi, math.pi, 73)
    states = [[R * math.cos(a), R * math.sin(a), 0.0, 0.0] for a in angles]
    ins, margin = docking_tube.inside_many(states)
    assert not ins.any() and np.all(margin <= 0)


def test_boundary_data_are_frozen_dataclasses(docking_tube, kinematic_tube):
    b = docking_tube.ocp_boundary()
    assert isinstance(b, OcpBoundary) and b.size == b.x0.size == b.upper.size == b.lower.size
    assert b.size >= 5 and len(b.solutions) >= 2 * b.size
    c = docking_tube.certified_boundary(docking_tube.slices[-1].t)
    assert isinstance(c, CertifiedBoundary) and c.t == docking_tube.slices[-1].t
    assert c.size == c.upper.size == c.lower.size and np.all(c.upper >= c.lower)
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.t = 0.0          # type: ignore[misc]
    empty = kinematic_tube.ocp_boundary()
    assert empty.size == 0 and empty.solutions == ()
