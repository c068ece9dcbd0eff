"""The "lauv-sway" certifier's own boxes hold along simulated 5-state trajectories, at zero slack.

docs/reach.md, "Sway as a state".  `SwayCertifier.boxes` returns the intervals the claims rest
on (the internal state eta = v_p - gamma xi3 at the nodes and over each step, psi, r, v and
y = y_p - l sin psi over each step, y at the nodes, the rudder and, with a hold, its rate).
Along RK4 trajectories (5 ms) of the nonlinear 5-state loop under the candidate's own law, with
corner currents and constant or bang mismatch inputs at their bounds, every true value must lie
in its box on every step while the true loop has the chain description (operating box, rudder
limit, clip, held step: membership_sway.py step 1), with no slack; one step on the tightest
boxes (the hulls of the true chain values) must enclose the true eta, and at points of the
held loop the rate bound must hold (up to 1e-7, the error of the central difference that
gives the true rate).  A start outside the operating box is never inside.  Mutations of the
certifier each test was checked to catch (the review of issue 13 item 6) are in the
docstrings.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.reach.pivot_chain import LG_CLIP, NUMPY_OPS, pivot_terms
from hybridverify.reach.tube import Tube
from tests.reach.test_reach_sway import mismatched_rhs

VARIANTS = {"bare": dict(mismatch=None, hold=None), "hold": dict(mismatch=None), "mismatch": dict(hold=None), "full": {}}
SUB = 20   # RK4 steps per node step


@pytest.fixture(scope="module")
def tubes():
    spec = load_spec("docking_sway")
    return {name: Tube(dataclasses.replace(spec, **kw)) for name, kw in VARIANTS.items()}


def _policy(tube, s0, c):
    cert = tube.certifier
    if c == 0:
        return tube._policy_class.plain(tube.strategy)
    sf = cert.transfer_steps[c - 1] * tube.enclosure.step
    return tube._policy_class.transfer(tube.strategy, s0, sf)


def _trajectory(tube, pol, s0, current, mismatch, nodes=None):
    """RK4 samples (t, z, delta of the law at z) over the horizon, SUB per node step; the law
    continuous (inside the RK4 stages) without a hold, sampled and held with one.  current
    (M, 2) and mismatch (M, 4) are constant over each node step."""
    m, enc = tube.model, tube.enclosure
    h, M = enc.step, enc.count
    dt = h / SUB
    held = m.hold_period is not None
    per = int(round(m.hold_period / dt)) if held else 1
    z = np.array(s0, dtype=float)
    T, Z, U = [0.0], [z.copy()], [pol.control(z, 0.0, saturate=False)]
    uk = U[0]
    K = [uk]
    for i in range((M if nodes is None else nodes) * SUB):
        t = i * dt
        j = i // SUB
        d, e = current[j], mismatch[j]
        if held and i % per == 0:
            uk = pol.control(z, t, saturate=False)

        def f(zz, tt):
            u = uk if held else pol.control(zz, tt, saturate=False)
            return mismatched_rhs(m, zz, u, d, e)
        k1 = f(z, t)
        k2 = f(z + 0.5 * dt * k1, t + 0.5 * dt)
        k3 = f(z + 0.5 * dt * k2, t + 0.5 * dt)
        k4 = f(z + dt * k3, t + dt)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        T.append((i + 1) * dt)
        Z.append(z.copy())
        U.append(pol.control(z, (i + 1) * dt, saturate=False))
        K.append(uk if held else U[-1])
    return np.array(T), np.array(Z), np.array(U), np.array(K)


def _valid(tube, Z, U, K):
    """Per sample: the true state has the chain description (membership_sway.py step 1): in
    the operating box, the rudder within its limit, the clip not acting, the held step within
    Delta (with a hold)."""
    m, st = tube.model, tube.strategy
    k = st.coefficients
    vp = Z[:, 3] + k.l * Z[:, 4]
    phi_r = pivot_terms(NUMPY_OPS, k, Z[:, 2], vp, Z[:, 4])["phi_r"]
    ok = ((np.abs(Z[:, 2]) < tube.certifier.heading_limit) & (np.abs(Z[:, 3]) < m.sway_limit)
          & (np.abs(Z[:, 4]) < m.yaw_rate_limit) & (np.abs(U) <= m.control_limit)
          & (abs(k.b2) * phi_r >= LG_CLIP))
    if m.hold_period is not None:
        ok &= np.abs(U - K) <= m.hold_rudder_step
    return ok


def _inputs(m, M, kind, rng):
    mis = np.array(m.mismatch)
    if kind < 2:        # constant corner current, constant mismatch at its bounds, +/-
        sgn = 1.0 if kind == 0 else -1.0
        cur = np.tile(sgn * np.asarray(m.bound) * [1, 1], (M, 1))
        e = np.tile(sgn * mis, (M, 1))
    else:               # bang-bang per node step
        cur = rng.choice([-1, 1], size=(M, 2)) * m.bound
        e = rng.choice([-1, 1], size=(M, 4)) * mis
    return cur, e


def _starts(tube, n, seed):
    rng = np.random.default_rng(seed)
    S = np.column_stack([rng.uniform(-1.5, -0.3, 200), rng.uniform(-0.5, 0.5, 200),
                         rng.uniform(-0.25, 0.25, 200), rng.uniform(-0.01, 0.01, 200),
                         rng.uniform(-0.02, 0.02, 200)])
    ins, _ = tube.inside_many(S, -5.0)
    return S[ins][:n]


def _violations(tube, s0, c, kind, rng):
    """The (quantity, step, true value, box) of every value outside its box."""
    cert, m = tube.certifier, tube.model
    k, gamma = cert.k, cert._gamma
    b = cert.boxes(s0)[c]
    M = tube.enclosure.count
    pol = _policy(tube, s0, c)
    cur, e = _inputs(m, M, kind, rng)
    T, Z, U, Kh = _trajectory(tube, pol, s0, cur, e)
    ok = _valid(tube, Z, U, Kh)
    xi = tube.strategy.xi(Z)
    vp = Z[:, 3] + k.l * Z[:, 4]
    vals = {"eta": vp - gamma * xi[:, 2], "psi": Z[:, 2], "r": Z[:, 4], "v": Z[:, 3],
            "y": Z[:, 1]}
    boxes = {"eta": b["eta_box"], "psi": b["psi_box"], "r": b["r_box"], "v": b["v_box"],
             "y": b["y_box"]}
    bad = []
    steps = 0
    for j in range(M):
        rows = slice(j * SUB, (j + 1) * SUB + 1)          # the samples in [s_j, s_j+1]
        # the boxes are claimed while the true loop has the chain description (step 1) and
        # the certifier's step j is finite (its a-priori eta bound was proved)
        if not (ok[: (j + 1) * SUB + 1].all() and np.isfinite(b["eta_box"][0][j])
                and np.isfinite(b["eta_box"][1][j]) and np.isfinite(b["r_box"][0][j])):
            break
        steps += 1
        for name, (lo, hi) in boxes.items():
            x = vals[name][rows]
            if np.any(x < lo[j]) or np.any(x > hi[j]):
                bad.append((name, j, x.min(), x.max(), lo[j], hi[j]))
        # the node after B_0..B_j: eta and y there
        n = (j + 1) * SUB
        for name, key in (("eta", "eta_node"), ("y", "y_node")):
            lo, hi = b[key]
            if not lo[j + 1] <= vals[name][n] <= hi[j + 1]:
                bad.append((name + " node", j + 1, vals[name][n], lo[j + 1], hi[j + 1]))
        u = U[rows]
        if np.max(np.abs(u)) > b["rudder_max"][j]:
            bad.append(("rudder", j, np.max(np.abs(u)), b["rudder_max"][j]))
        if b["rudder_rate_max"] is not None and np.isfinite(b["rudder_rate_max"][j]):
            # the mean rate over each RK4 step is the rate at some time in it (mean value)
            rate = np.abs(np.diff(u)) / (T[1] - T[0])
            if np.max(rate) > b["rudder_rate_max"][j]:
                bad.append(("rudder rate", j, np.max(rate), b["rudder_rate_max"][j]))
    return bad, steps


def _check(tube, starts, rng):
    bad, steps = [], 0
    cert = tube.certifier
    for s0 in starts:
        _, _, cand = cert.evaluate(s0[None], np.array([5.0]), "by", with_candidate=True)
        for c in sorted({0, int(cand[0])}):
            for kind in range(3):
                v, n = _violations(tube, s0, c, kind, rng)
                bad += [(tuple(np.round(s0, 3)), c, kind) + x for x in v]
                steps += n
    return bad, steps


@pytest.mark.parametrize("which", ["mismatch", "full"])
def test_internal_state_and_crossing_boxes_hold_along_trajectories(tubes, which):
    """eta, psi, r, v, y (= y_p - l sin psi) and the rudder stay in the certifier's own boxes
    with worst-case and bang mismatch and current inputs.  Catches dropping the e_vp + gamma b3
    input of the eta enclosure (``_eta_in = 0``: eta leaves its node box) and the crossing
    with y_p in place of y (y leaves its box)."""
    tube = tubes[which]
    starts = _starts(tube, 4, 5)
    assert starts.shape[0] >= 3
    bad, steps = _check(tube, starts, np.random.default_rng(3))
    assert steps >= 3
    assert not bad, bad[:5]


def test_held_rudder_rate_bound_holds_along_trajectories(tubes):
    """With the 1.5 deg hold, the law's rate along the held loop stays within the certifier's
    rate bound (and every other box holds).  Catches dropping the held rudder B2 delta_k and
    e_r from z' = (r, P + e_vp, R0 + B2 delta_k + e_r) in the rate bound."""
    tube = tubes["hold"]
    starts = _starts(tube, 4, 7)
    assert starts.shape[0] >= 3
    bad, steps = _check(tube, starts, np.random.default_rng(4))
    assert steps >= 3
    assert not bad, bad[:5]


def test_start_outside_the_operating_box_is_not_inside(tubes):
    """Every first-exit argument starts in the operating box.  A heading mirrored to pi - psi
    has the same xi2 (and xi3 at v = r = 0) as psi, so the boxes alone cannot see it; it must
    not be inside, nor a start with |v| or |r| just beyond the box (starts outside the
    target: a start in the target is inside at s = 0 whatever its v and r).  Catches removing
    the start-in-operating-box check (the mirrored headings become inside)."""
    tube = tubes["bare"]
    m = tube.model
    starts = _starts(tube, 200, 9)
    base = starts.copy()
    base[:, 3:] = 0.0
    base = base[tube.inside_many(base, -5.0)[0] & (m.distance(base) > m.rho)]
    assert base.shape[0] >= 5
    mirrored = base.copy()
    mirrored[:, 2] = np.sign(base[:, 2]) * np.pi - base[:, 2]
    assert np.allclose(tube.strategy.xi(mirrored)[:, :2], tube.strategy.xi(base)[:, :2])
    assert not tube.inside_many(mirrored, -5.0)[0].any()
    for col, lim in ((3, m.sway_limit), (4, m.yaw_rate_limit)):
        out = base.copy()
        out[:, col] = 1.0001 * lim
        assert not tube.inside_many(out, -5.0)[0].any()


# -- one step on the tightest boxes: the hulls of a true trajectory's own chain values ---------
def _one_step(tube, s0, kind):
    """A true trajectory over the first node step under the plain law (candidate 0) with
    the current and mismatch inputs at constant corners (kind 0: +, 1: -): samples (T, Z, U,
    held K) and the hull boxes (lo, hi) of (xi1, xi2, xi3, w, w') over the step, each widened
    by 1e-9 + 1e-3 of its width (w' is taken from differences of w, which the widening
    covers)."""
    m = tube.model
    cur, e = _inputs(m, tube.enclosure.count, kind, None)
    T, Z, U, K = _trajectory(tube, _policy(tube, s0, 0), s0, cur, e, nodes=1)
    n = SUB + 1
    T, Z, U, K = T[:n], Z[:n], U[:n], K[:n]
    xi = tube.strategy.xi(Z)
    w = xi @ tube.certifier._law
    dw = np.diff(w) / (T[1] - T[0])
    cols = [xi[:, 0], xi[:, 1], xi[:, 2], w]
    lo = [c.min() for c in cols] + [dw.min()]
    hi = [c.max() for c in cols] + [dw.max()]
    pad = [1e-9 + 1e-3 * (b - a) for a, b in zip(lo, hi)]
    lo = np.array([a - p for a, p in zip(lo, pad)])
    hi = np.array([b + p for b, p in zip(hi, pad)])
    return T, Z, U, K, lo, hi


def _eta(tube, Z):
    cert = tube.certifier
    xi = tube.strategy.xi(Z)
    return Z[:, 3] + cert.k.l * Z[:, 4] - cert._gamma * xi[:, 2]


@pytest.mark.parametrize("kind", [0, 1])
def test_eta_step_encloses_the_true_internal_state_on_tight_boxes(tubes, kind):
    """Step 2 on the tightest valid boxes (the hulls of the true trajectory's chain values
    over one step) with the mismatch at its bound: the true eta over the step lies in the
    step's hull and at its end in the next node interval, with no slack.  Catches dropping
    the e_vp + gamma b3 input of the eta enclosure (``_eta_in = 0``)."""
    tube = tubes["mismatch"]
    cert = tube.certifier
    checked = 0
    for s0 in ([-2.0, 0.0, 0.0, 0.0, 0.0], [-1.5, 0.2, -0.1, 0.01, 0.0],
               [-1.0, -0.1, 0.05, -0.01, 0.01]):
        T, Z, U, K, lo, hi = _one_step(tube, np.array(s0), kind)
        assert _valid(tube, Z, U, K).all()
        eta = _eta(tube, Z)
        q, (nlo, nhi) = cert._internal(lo[None, None, :4], hi[None, None, :4],
                                       (eta[:1].copy(), eta[:1].copy()))
        assert q["valid"][0, 0] > 0
        assert q["Elo"][0, 0] <= eta.min() and eta.max() <= q["Ehi"][0, 0], (s0, eta, q)
        assert nlo[0, 1] <= eta[-1] <= nhi[0, 1], (s0, eta[-1], nlo, nhi)
        checked += 1
    assert checked == 3


@pytest.mark.parametrize("kind", [0, 1])
def test_rudder_rate_bound_at_points_of_the_held_loop(tubes, kind):
    """Step 4 on point boxes: at every sample of the held true loop (plain law, current and
    mismatch at a corner) while it has the chain description, the boxes psi, v_p, r, w and
    the rate form (w A) xi are the sample's own values, and the law's true rate there (its
    derivative along the held right-hand side, a central difference of 1e-6 in time) is
    within the bound, with no slack.  Catches dropping the held rudder B2 delta_k and e_r
    from z' = (r, P + e_vp, R0 + B2 delta_k + e_r) in the rate bound."""
    tube = tubes["full"]
    cert, m, st = tube.certifier, tube.model, tube.strategy
    k = cert.k
    pol = _policy(tube, None, 0)
    wA = cert._law @ st.A
    rng = np.random.default_rng(21 + kind)
    starts = np.column_stack([rng.uniform(-2, -0.5, 24), rng.uniform(-0.6, 0.6, 24),
                              rng.uniform(-0.3, 0.3, 24), rng.uniform(-0.03, 0.03, 24),
                              rng.uniform(-0.05, 0.05, 24)])
    checked = 0
    for s0 in starts:
        cur, e = _inputs(m, tube.enclosure.count, kind, None)
        T, Z, U, K = _trajectory(tube, pol, np.array(s0), cur, e, nodes=10)
        ok = _valid(tube, Z, U, K)
        n = int(np.argmin(ok)) if not ok.all() else len(ok)
        if n < 10:
            continue
        Z, U, K = Z[:n], U[:n], K[:n]
        f = np.array([m.rhs(z, uk, cur[0]) for z, uk in zip(Z, K)])
        f[:, 0] += e[0, 0]
        f[:, 1] += e[0, 1]
        f[:, 3] += e[0, 2]
        f[:, 4] += e[0, 3]
        eps = 1e-6
        dU = (st.control(Z + eps * f, saturate=False)
              - st.control(Z - eps * f, saturate=False)) / (2 * eps)
        xi = st.xi(Z)
        vp = Z[:, 3] + k.l * Z[:, 4]
        pt = lambda a: (a.copy(), a.copy())                          # noqa: E731
        with np.errstate(invalid="ignore"):
            umax, clip, rmax = cert._law_quantities(pt(Z[:, 2]), pt(vp), pt(Z[:, 4]),
                                                    pt(xi @ cert._law), pt(xi @ wA))
        assert np.all(np.abs(U) <= umax)
        # the central difference is within 1e-7 of the derivative (its error is O(eps^2))
        bad = np.abs(dU) - 1e-7 > rmax
        assert not bad.any(), (s0, np.abs(dU)[bad][:3], rmax[bad][:3])
        checked += 1
    assert checked >= 3


def test_operating_box_sups_refuse_a_negative_pivot_length(tubes, monkeypatch):
    """sway_operating_sups' closed form assumes l = -B1/B2 > 0: any other l is refused."""
    from hybridverify.reach import pivot_chain
    from hybridverify.reach.disturbance import sway_operating_sups
    m = tubes["bare"].model
    k = pivot_chain.PivotCoefficients.of(m)
    assert k.l > 0 and sway_operating_sups(m)[0] > 0
    monkeypatch.setattr(pivot_chain.PivotCoefficients, "of",
                        staticmethod(lambda model: dataclasses.replace(k, l=-k.l)))
    with pytest.raises(ValueError, match="l = -B1/B2 > 0"):
        sway_operating_sups(m)
