"""The simulation layer asks a tube only what hybridverify.tube_view.TubeView declares.

A minimal fake (a disc of radius ``inner`` around the dock, no reach layer behind it) drives
the docking system: its membership feeds ``inside_brs``/``brs_margin`` and the start-zone
guard of problem 4, and its ``reach_radius`` decides when the query is skipped.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridverify.automata.executor import Executor
from hybridverify.check.run import load_problem, run_case
from hybridverify.sim.docking_system import DockingSystem
from hybridverify.tube_view import CertifiedBoundary, OcpBoundary, TubeView


class FakePolicy:
    def control(self, state, s):
        return 0.0


class DiscTube:
    """Inside iff the (x, y) distance to the dock is below ``inner``; margin inner - d."""

    horizon = 5.0
    semantics = "by"
    lauv_surge = 1.0
    rov_surge = 0.3
    cone_heading = 0.0
    slices: list = []
    slice_psi = 0.0
    slice_r = 0.0

    def __init__(self, inner: float, reach_radius: float = 50.0) -> None:
        self.inner = inner
        self.reach_radius = reach_radius
        self.queries: list[np.ndarray] = []

    def inside(self, state, t=None, semantics=None):
        s = np.asarray(state, dtype=float)
        self.queries.append(s)
        margin = self.inner - math.hypot(s[0], s[1])
        return margin > 0, margin

    def inside_many(self, states, times=None, semantics=None):
        s = np.atleast_2d(np.asarray(states, dtype=float))
        margin = self.inner - np.hypot(s[:, 0], s[:, 1])
        return margin > 0, margin

    def policy(self, state, t=None, semantics=None):
        return FakePolicy() if self.inside(state, t)[0] else None

    def ocp_boundary(self):
        return OcpBoundary(np.zeros(0), np.zeros(0), np.zeros(0))

    def certified_boundary(self, t=None):
        return CertifiedBoundary(-self.horizon, np.zeros(0), np.zeros(0), np.zeros(0))

    def summary(self):
        return {"name": "disc", "semantics": self.semantics, "horizon": self.horizon}


@pytest.fixture(scope="module")
def problem4():
    return load_problem("problem4")


def start_quantities(automaton, tube):
    case = automaton.cases[0]          # AUV at (-2, 0, 0) in the ROV frame
    system = DockingSystem(automaton, tube=tube)
    x0 = system.initial_state(case)
    return system.quantities(automaton.modes[0], 0.0, x0)


def test_the_fake_is_a_tube_view_and_one_without_speeds_is_not():
    assert isinstance(DiscTube(3.0), TubeView)
    members = {k: v for k, v in vars(DiscTube).items()
               if k != "lauv_surge" and (not k.startswith("__") or k == "__init__")}
    assert not isinstance(type("NoSpeed", (), members)(3.0), TubeView)


def test_fake_membership_feeds_the_tube_quantities(problem4):
    tube = DiscTube(3.0)
    q = start_quantities(problem4, tube)
    assert q["inside_brs"] is True and q["brs_margin"] == pytest.approx(1.0, abs=1e-6)
    assert tube.queries and tube.queries[-1].shape == (4,)
    q = start_quantities(problem4, DiscTube(1.0))
    assert q["inside_brs"] is False and q["brs_margin"] == pytest.approx(-1.0, abs=1e-6)


def test_beyond_the_reach_radius_the_query_is_skipped(problem4):
    tube = DiscTube(3.0, reach_radius=0.5)
    q = start_quantities(problem4, tube)
    assert tube.queries == []
    assert q["inside_brs"] is False and q["brs_margin"] == pytest.approx(0.5 - 2.0, abs=1e-6)


def test_a_case_runs_on_the_fake_tube(problem4):
    case = problem4.cases[0]
    inside = Executor(problem4, DockingSystem(problem4, tube=DiscTube(3.0))).run(case)
    outside = Executor(problem4, DockingSystem(problem4, tube=DiscTube(1.0))).run(case)
    assert inside.modes[0] == "direct_dock"
    assert outside.modes[0] != "direct_dock"
    result = run_case(problem4, case, tube=DiscTube(3.0))
    s = result.series
    rel = np.asarray(s["rel"])
    assert len(s["t"]) > 10 and s["modes"][0] == "direct_dock"
    np.testing.assert_allclose(s["brs_margin"], 3.0 - np.hypot(rel[:, 0], rel[:, 1]), atol=1e-9)
    assert np.array_equal(s["inside_brs"], np.asarray(s["brs_margin"]) > 0)
