"""The certificate behind `inside`: soundness by falsification, exactness, invariants."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach.validate import simulate


def random_states(n: int, seed: int, lateral: float = 1.2) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.uniform(-3.6, 0.4, n), rng.uniform(-lateral, lateral, n),
                            rng.uniform(-0.35, 0.35, n), rng.uniform(-0.06, 0.06, n)])


def histories(model, pieces: int, count: int, seed: int) -> np.ndarray:
    """Constant corners, zero and random corner-valued piecewise-constant deviations."""
    bx, by = model.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    rng = np.random.default_rng(seed)
    const = np.repeat(corners[:, None, :], pieces, axis=1)
    rnd = corners[rng.integers(0, 4, size=(count, pieces))]
    return np.concatenate([const, np.zeros((1, pieces, 2)), rnd], axis=0)


def hardest_inside(tube, S, t, count):
    ins, mar = tube.inside_many(S, t)
    idx = np.where(ins)[0]
    assert idx.size > count, "the tube should certify a good share of these states"
    return S[idx[np.argsort(mar[idx])][:count]]


@pytest.mark.parametrize("fixture", ["docking_tube", "lateral_tube"])
def test_inside_states_reach_the_target_under_sampled_currents(fixture, request):
    tube = request.getfixturevalue(fixture)
    m = tube.model
    S = random_states(3000, 1, lateral=1.5 if fixture == "lateral_tube" else 1.0)
    if fixture == "lateral_tube":
        S[:, 1] -= 0.5
    worst = 0.0
    for s0 in hardest_inside(tube, S, -5.0, 12):
        pol = tube.policy(s0, -5.0)
        _, traj = simulate(pol, s0, histories(m, 10, 24, 7), 5.0, dt=0.01)
        closest = m.distance(traj).min(axis=1)
        worst = max(worst, float(closest.max()))
        # until it first enters the target the certified law never saturates the rudder
        for k in (0, 3, 7):
            entered = np.argmax(m.distance(traj[k]) <= m.rho)
            for i in range(0, entered, 10):
                u = pol.control(traj[k, i], i * 0.01, saturate=False)
                assert abs(u) <= m.control_limit * (1 + 1e-9)
    assert worst <= m.rho


def test_fixed_time_states_are_in_the_target_at_time_zero(docking_tube):
    tube = docking_tube
    m = tube.model
    S = random_states(3000, 2, lateral=0.8)
    ins, mar = tube.inside_many(S, -2.0, semantics="at")
    idx = np.where(ins)[0]
    assert idx.size > 10
    for s0 in S[idx[np.argsort(mar[idx])][:8]]:
        pol = tube.policy(s0, -2.0, semantics="at")
        _, traj = simulate(pol, s0, histories(m, 8, 16, 3), 2.0, dt=0.01)
        assert m.distance(traj[:, -1]).max() <= m.rho


def test_fixed_time_set_at_minus_5_is_empty_as_the_issue_says(docking_tube):
    """+/-0.1 m/s along track over 5 s spreads x(0) by +/-0.5 m = rho: BRS_at(-5) is empty."""
    S = random_states(4000, 3, lateral=0.6)
    assert not docking_tube.inside_many(S, -5.0, semantics="at")[0].any()
    assert docking_tube.inside_many(S, -2.0, semantics="at")[0].any()
    # ... while the tube (by) is not empty at -5
    assert docking_tube.inside_many(S, -5.0)[0].sum() > 100


def test_time_zero_is_the_target_itself(docking_tube):
    S = random_states(2000, 4, lateral=0.7)
    S[:, 0] = np.random.default_rng(5).uniform(-0.7, 0.7, len(S))
    d = docking_tube.model.distance(S)
    for sem in ("at", "by"):
        ins, _ = docking_tube.inside_many(S, 0.0, semantics=sem)
        assert np.array_equal(ins, d < docking_tube.model.rho)


def test_tube_grows_with_the_time_left(docking_tube):
    S = random_states(3000, 6)
    prev = np.zeros(len(S), dtype=bool)
    for t in (0.0, -1.0, -2.5, -4.0, -5.0, -7.0):
        ins, _ = docking_tube.inside_many(S, t)
        assert not (prev & ~ins).any()          # BRS_by(t) contains BRS_by(t') for t < t'
        prev = ins


def test_no_current_tube_is_mirror_symmetric(docking_tube):
    S = random_states(3000, 8)
    M = S * np.array([1, -1, -1, -1])
    a, ma = docking_tube.inside_many(S, -5.0)
    b, mb = docking_tube.inside_many(M, -5.0)
    assert np.array_equal(a, b)
    assert ma == pytest.approx(mb, abs=1e-9)


def test_disturbance_envelope_bounds_the_exact_worst_case(docking_tube):
    """Delta_i(s) >= by int_0^s |e_i^T e^{Aq} e1| dq (bang-bang worst case), and is tight."""
    from scipy.linalg import expm
    enc = docking_tube.enclosure
    A = docking_tube.strategy.A
    by = docking_tube.model.bound[1]
    q = np.linspace(0.0, enc.horizon, 20001)
    g = np.array([expm(A * s)[:, 0] for s in q[::10]])     # coarse for speed
    qq = q[::10]
    D = enc.directions
    exact = by * np.array([np.trapezoid(np.abs(g[: i + 1] @ D.T), qq[: i + 1], axis=0)
                           for i in range(0, len(qq), 200)])
    bound = enc.delta[::5]
    assert np.all(bound >= exact - 1e-6)
    # tight: the Lipschitz correction adds by * L * eta / 2 per second (a few millimetres)
    assert np.all(bound <= exact + 0.005)


def test_lateral_current_turns_the_cone_upstream(lateral_tube, docking_tube):
    # the far end of the certified slice lies upstream (-y) of the dock; the axis heads to +y
    sl = lateral_tube.slices[0]
    ins = sl.inside
    cols = np.where(ins.any(axis=1) & (sl.xs < -1.5))[0]
    assert cols.size
    far_mid = np.mean([sl.ys[ins[i]].mean() for i in cols])
    assert far_mid < -0.2
    assert lateral_tube.cone_heading > np.radians(10)
    assert lateral_tube.certified_cone_heading > np.radians(10)
    assert abs(docking_tube.cone_heading) < np.radians(1)


@pytest.mark.parametrize("fixture", ["docking_tube", "lateral_tube"])
def test_certified_slice_lies_inside_the_optimal_control_outer_estimate(fixture, request):
    """Evidence for soundness: the inner set must not exceed the optimizer's outer estimate."""
    tube = request.getfixturevalue(fixture)
    b = tube.ocp_boundary()
    assert b.x0.size >= 5
    sl = tube.slices[0]
    dy = sl.ys[1] - sl.ys[0]
    for i, x in enumerate(sl.xs):
        if not (b.x0.min() <= x <= b.x0.max()) or not sl.inside[i].any():
            continue
        up = np.interp(x, b.x0, b.upper)
        lo = np.interp(x, b.x0, b.lower)
        # linear interpolation of the (concave-ish) boundary between solves: one cell slack
        ys = sl.ys[sl.inside[i]]
        assert ys.max() <= up + dy + 0.05 and ys.min() >= lo - dy - 0.05
