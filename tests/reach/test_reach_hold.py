"""The zero-order hold (membership.py, step 6): the law sampled at the control period and held.

The certificate with ``[hold]`` covers the reduced model (5.5)-(5.8) when the law is evaluated
only at the samples k h and held in between.  Falsification here: the hardest inside states,
simulated with the held law against corner-valued piecewise-constant currents, reach the target,
and the rudder held never differs from the law at the present state by more than the declared
step before entry (the assumption the certificate checks on its boxes).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.reach.reach_spec import HoldSpec
from hybridverify.reach.tube import Tube
from hybridverify.reach.validate import simulate

CASE5 = np.array([-2.0, 0.0, -0.29, 0.0])   # problem 4 case 5 in the ROV frame


def _specs():
    base = load_spec("docking").with_overrides(current_nominal=(0.0, 0.3),
                                               surge=math.hypot(1.0, 0.3))
    return base, dataclasses.replace(base, hold=HoldSpec(0.05, math.radians(1.5)))


@pytest.fixture(scope="module")
def tubes():
    base, held = _specs()
    return Tube(base), Tube(held)


def _states(n, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-3.6, 0.2, n), rng.uniform(-1.2, 1.0, n),
                            rng.uniform(-0.6, 0.1, n), rng.uniform(-0.06, 0.06, n)])


def test_hold_only_shrinks_the_tube_and_keeps_case5(tubes):
    cont, held = tubes
    S = _states(2000, 3)
    ic, mc = cont.inside_many(S, -5.0)
    ih, mh = held.inside_many(S, -5.0)
    assert np.all(mh <= mc + 1e-12)
    assert not np.any(ih & ~ic)
    assert 0 < ih.sum() < ic.sum()
    assert held.inside(CASE5, -5.0)[0]
    assert "0.05 s" in held.claim and "continuous" in cont.claim


def test_held_law_reaches_the_target_and_respects_the_checked_step(tubes):
    _, tube = tubes
    m = tube.model
    step = tube.spec.hold.rudder_step
    S = _states(1500, 4)
    ins, mar = tube.inside_many(S, -5.0)
    idx = np.where(ins)[0]
    chosen = S[idx[np.argsort(mar[idx])][:5]]
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    rng = np.random.default_rng(9)
    pieces = np.concatenate([np.repeat(corners[:, None], 20, axis=1),
                             corners[rng.integers(0, 4, size=(8, 20))]])
    worst = 0.0
    dt, h = 0.005, tube.spec.hold.period
    per = int(round(h / dt))
    for s0 in chosen:
        pol = tube.policy(s0, -5.0)
        _, traj = simulate(pol, s0, pieces, 5.0, dt=dt, hold=h)
        d = m.distance(traj)
        worst = max(worst, float(d.min(axis=1).max()))
        for k in range(0, pieces.shape[0], 3):
            entered = int(np.argmax(d[k] <= m.rho))
            for i in range(0, entered, 2):
                i0 = (i // per) * per
                held_u = pol.control(traj[k, i0], i0 * dt, saturate=False)
                now_u = pol.control(traj[k, i], i * dt, saturate=False)
                assert abs(held_u) <= m.control_limit * (1 + 1e-9)
                assert abs(held_u - now_u) <= step * (1 + 1e-9)
    assert worst <= m.rho


def test_the_step_check_is_what_rejects_a_too_small_declared_step():
    """A declared rudder step of 0.01 deg adds almost nothing to channel 3, yet the law moves
    the rudder faster than 0.01 deg per 50 ms: the box check (step 6c) must refuse every state
    that needs steering, while the same spec with the check removed would certify them."""
    base, _ = _specs()
    tiny = Tube(dataclasses.replace(base, hold=HoldSpec(0.05, math.radians(0.01))))
    S = _states(1500, 5)
    ins, _ = tiny.inside_many(S, -5.0)
    assert not np.any(ins & (tiny.model.distance(S) > tiny.model.rho))
    tiny.certifier._hold_slack = lambda rate: np.ones_like(rate)   # the check removed
    unchecked, _ = tiny.inside_many(S, -5.0)
    assert np.sum(unchecked & (tiny.model.distance(S) > tiny.model.rho)) > 50
