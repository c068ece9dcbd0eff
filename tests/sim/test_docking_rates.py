"""The docking quantities' slopes and inter-sample bounds (sim/docking_rates.py) against a
real simulated trace: slopes against finite differences of the model, curvature and rate
bounds against the model evaluated at 16 points inside every checked sample, and the
acceleration assumption they rest on."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.automata.executor import Executor
from hybridverify.automata.properties import evaluate
from hybridverify.check.run import load_problem
from hybridverify.sim import docking_rates as dr
from hybridverify.sim.docking_system import DockingSystem
from hybridverify.vehicles.kinematics import J1

FINE = 16


@pytest.fixture(scope="module")
def run():
    automaton = load_problem("problem5")
    case = automaton.cases[1]                     # the ROV surges at 0.3 m/s under a current
    system = DockingSystem(automaton)
    trace = Executor(automaton, system).run(case, t_final=30.0)
    modes = {m.name: m for m in automaton.modes}
    return automaton, system, trace, modes


def _checked(trace, step=7):
    """Sample intervals (positive length) to check, every ``step``-th."""
    h = np.diff(trace.times)
    return [k for k in np.nonzero(h > 1e-6)[0][::step]]


def _fine(system, trace, modes, k):
    """States, times and quantities at FINE + 1 points of interval k (the held input)."""
    u = dr.interval_inputs(trace.times[k:k + 2], system._holds)[0]
    t0, h = float(trace.times[k]), float(trace.times[k + 1] - trace.times[k])
    mode = modes[trace.modes[k]]
    ts = t0 + h * np.arange(FINE + 1) / FINE
    xs = [trace.states[k]] + [system.plant.advance(trace.states[k], u, system.current, t0,
                                                   h * j / FINE) for j in range(1, FINE + 1)]
    qs = [system.quantities(mode, t, x) for t, x in zip(ts, xs)]
    return ts, np.array(xs), qs, u


def test_the_trace_carries_the_bounds(run):
    _, _, trace, _ = run
    b = trace.between
    assert b is not None and "6-DOF model" in b.assumes
    n = len(trace)
    for name in ("dist_rov", "dist_dock", "dock_offset", "latch_margin", "x_rel"):
        assert b.derivatives[name].shape == (n,) and b.curvature[name].shape == (n - 1, 2)
    assert b.rates["body_clearance"].shape == (n - 1,)
    assert {"safety_radius", "exempt_margin", "zone_allowed"} <= b.steady


def test_rotations_match_J1():
    att = np.random.default_rng(3).uniform(-3, 3, size=(6, 3))
    for a, R in zip(att, dr.rotations(att)):
        assert np.allclose(R, J1(a), atol=1e-14)


def test_slopes_match_finite_differences_of_the_model(run):
    _, system, trace, modes = run
    b = trace.between
    eps = 1e-6
    for k in _checked(trace):
        u = dr.interval_inputs(trace.times[k:k + 2], system._holds)[0]
        t0 = float(trace.times[k])
        x1 = system.plant.advance(trace.states[k], u, system.current, t0, eps)
        mode = modes[trace.modes[k]]
        q0 = system.quantities(mode, t0, trace.states[k])
        q1 = system.quantities(mode, t0 + eps, x1)
        for name in ("dist_rov", "dist_dock", "dock_offset", "x_rel", "y_rel", "z_rel"):
            fd = (q1[name] - q0[name]) / eps
            assert b.derivatives[name][k] == pytest.approx(fd, abs=1e-4), (name, k)


def test_curvature_and_rate_bounds_hold_inside_the_samples(run):
    _, system, trace, modes = run
    b = trace.between
    for k in _checked(trace):
        ts, xs, qs, _ = _fine(system, trace, modes, k)
        dt = ts[1] - ts[0]
        for name in ("dist_rov", "dist_dock", "dock_offset", "x_rel", "y_rel"):
            q = np.array([p[name] for p in qs])
            second = (q[2:] - 2 * q[1:-1] + q[:-2]) / dt ** 2
            lo, hi = b.curvature[name][k]
            assert np.all(second >= lo - 1e-3) and np.all(second <= hi + 1e-3), (name, k)
        clear = np.array([p["body_clearance"] for p in qs])
        assert np.all(np.abs(np.diff(clear)) / dt <= b.rates["body_clearance"][k] + 1e-9)


def test_the_acceleration_assumption_holds_inside_the_samples(run):
    # what the bounds rest on (docking_rates.ASSUMES): between the two ends of a sample the
    # relative and angular accelerations stay within ACCEL_FACTOR x the larger end value plus
    # the margins; checked at FINE points inside every checked sample of the run
    _, system, trace, modes = run
    rhs = system.plant.rhs
    worst = 0.0
    for k in _checked(trace, step=3):
        ts, xs, _, u = _fine(system, trace, modes, k)
        cur = np.array([system.current(float(t)) for t in ts])
        f = dr.plant_rates(rhs, xs, np.tile(u, (len(xs), 1)), cur)
        acc = dr._accelerations(f, xs, dr.rotations(xs[:, 3:6]), dr.rotations(xs[:, 15:18]))
        for a, margin in zip(acc, (dr.ACCEL_MARGIN, dr.ANGULAR_MARGIN, dr.ANGULAR_MARGIN)):
            bound = dr.ACCEL_FACTOR * max(a[0], a[-1]) + margin
            assert a.max() <= bound, (k, a.max(), bound)
            worst = max(worst, a.max() - max(a[0], a[-1]))
    assert worst < min(dr.ACCEL_MARGIN, dr.ANGULAR_MARGIN)   # the margins are not the limit


def test_the_docking_properties_are_judged_between_samples(run):
    # the run is cut at 30 s: judge the first 20 s of the problem's predicates
    _, _, trace, _ = run
    r = evaluate("always[0, 20] (latched or body_clearance > 0)", trace)
    assert r.status == "holds" and "between its samples" in r.reason
    assert "first-order (body_clearance)" in r.between_samples
    assert "second-order (latch_margin)" in r.between_samples
    zone = evaluate("always[0, 20] (zone_allowed or not in_safety_zone)", trace)
    assert zone.status == "holds"
    note = zone.between_samples
    assert "second-order (dist_rov)" in note and "steady (" in note and "Assumes:" in note
