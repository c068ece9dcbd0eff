"""The "lauv-sway" reach model: model, spec keys, the pivot-chain law, its envelope, soundness.

docs/reach.md, "Sway as a state".  Each test can fail: the chain identities against CasADi's
Jacobians, the exact linearity of the closed loop, the envelope of the three channels against
the closed-form integral with zero slack, and a randomized closed-loop search from certified
states (held law, bang and random currents, mismatch inputs at their bounds) that must never
miss the target or leave the validity the certificate claims.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from hybridverify.errors import InputError
from hybridverify.reach import load_spec
from hybridverify.reach.disturbance import disturbance_terms, sway_operating_sups
from hybridverify.reach.dynamics import DockingModel
from hybridverify.reach.interval_forms import BOX_OPS, Box
from hybridverify.reach.membership import Enclosure, law_direction
from hybridverify.reach.pivot_chain import (CASADI_OPS, LG_CLIP, NUMPY_OPS, PivotChainStrategy,
                                            PivotTrackingPolicy, pivot_terms)
from hybridverify.reach.reach_spec import parse_spec
from hybridverify.reach.tube import Tube
from hybridverify.schema import read_toml  # noqa: F401  (the loader's own reader)
from hybridverify.vehicles import LAUV, steering_rate_model

from tests.reach.test_reach_envelope_reference import ExactProjection


def mismatched_rhs(m: DockingModel, z, u: float, d, e):
    """The lauv-sway rhs at z with rudder u and current d, plus the mismatch inputs
    e = (x, y, sway, yaw) on their channels (the [mismatch] table's rows)."""
    out = m.rhs(z, u, d)
    out[0] += e[0]
    out[1] += e[1]
    out[3] += e[2]
    out[4] += e[3]
    return out


@pytest.fixture(scope="module")
def spec():
    return load_spec("docking_sway")


@pytest.fixture(scope="module")
def bare(spec):
    """The sway spec without [mismatch] and [hold]: the pure 5-state model."""
    return dataclasses.replace(spec, mismatch=None, hold=None)


@pytest.fixture(scope="module")
def strategy(spec):
    return PivotChainStrategy.from_poles(DockingModel.from_spec(spec), (-0.5, -0.8, -1.2))


# -- 1. the model and the spec ---------------------------------------------------------------
def test_rhs_numpy_and_casadi_are_one_definition(strategy):
    m = strategy.model
    rng = np.random.default_rng(1)
    x = ca.SX.sym("x", 5)
    d = ca.SX.sym("d")
    w = ca.SX.sym("w", 2)
    f = ca.Function("f", [x, d, w], [m.rhs_casadi(x, d, w)])
    for _ in range(50):
        s = rng.uniform(-1, 1, 5) * [3, 1, 1, 0.1, 0.3]
        u, dv = rng.uniform(-0.3, 0.3), rng.uniform(-0.1, 0.1, 2)
        assert np.allclose(np.asarray(f(s, u, dv)).ravel(), m.rhs(s, u, dv), atol=1e-14)
    # with v = 0 the yaw row is (5.8)
    a, c, b = steering_rate_model(LAUV(), m.U)
    r = 0.07
    assert m.rhs(np.array([0, 0, 0, 0.0, r]), 0.1, np.zeros(2))[4] == pytest.approx(
        a * r + c * r * r + b * 0.1, abs=1e-12)
    assert m.state_names == ("x", "y", "psi", "v", "r") and m.n == 5


def _parse(text: str, file: str = "x.toml"):
    import tomllib
    return parse_spec(tomllib.loads(text), file=file)


BASE = """
[model]
dynamics = "{dyn}"
{model}
[mismatch]
x = 0.01
{mis}
"""


def test_mismatch_sway_key_belongs_to_lauv_sway_only():
    with pytest.raises(InputError) as e:
        _parse(BASE.format(dyn="lauv-yaw", model="", mis="sway = 0.01"), "bad.toml")
    text = e.value.one_line()
    assert "bad.toml" in text and "sway" in text and "lauv-sway" in text
    ok = _parse(BASE.format(dyn="lauv-sway", model="", mis="sway = 0.01\nyaw = 0.02"))
    assert ok.mismatch.bounds("lauv-sway") == (0.01, 0.0, 0.01, 0.02)
    assert DockingModel.from_spec(ok).mismatch == (0.01, 0.0, 0.01, 0.02)


def test_operating_box_keys_belong_to_lauv_sway_only():
    with pytest.raises(InputError) as e:
        _parse(BASE.format(dyn="lauv-yaw", model="sway_limit = 0.05", mis=""), "b.toml")
    assert "sway_limit" in e.value.one_line() and "b.toml" in e.value.one_line()
    m = DockingModel.from_spec(_parse(BASE.format(dyn="lauv-sway",
                                                  model="yaw_rate_limit = 0.2", mis="")))
    assert m.yaw_rate_limit == 0.2 and m.sway_limit == 0.1


def test_other_kinds_keep_their_problem_dicts():
    """The new optional keys are left out when unset, so the digests of the other specs stay."""
    for name in ("docking", "docking_6dof", "docking_held"):
        d = load_spec(name).to_dict()
        assert "sway_limit" not in d["model"] and "yaw_rate_limit" not in d["model"]
        assert "slice_v" not in d["options"]
        assert "sway" not in (d.get("mismatch") or {})


# -- 2. the pivot-chain law -------------------------------------------------------------------
def test_chain_identities_against_casadi_jacobians(strategy):
    m, k = strategy.model, strategy.coefficients
    x = ca.SX.sym("x", 5)
    d = ca.SX.sym("d")
    f = m.rhs_casadi(x, d, [0, 0])
    f0, g = ca.substitute(f, d, 0), ca.jacobian(f, d)
    vp = x[3] + k.l * x[4]
    t = pivot_terms(CASADI_OPS, k, x[2], vp, x[4])
    y_p = x[1] + k.l * ca.sin(x[2])
    xi2 = k.U * ca.sin(x[2]) + vp * ca.cos(x[2]) + m.nominal[1]
    lie = lambda h, v: ca.mtimes(ca.jacobian(h, x), v)   # noqa: E731
    F = ca.Function("F", [x], [lie(y_p, f0) - xi2, lie(y_p, g), lie(xi2, f0) - t["phi"],
                               lie(xi2, g), lie(t["phi"], f0) - t["Lf3"],
                               lie(t["phi"], g) - k.b2 * t["phi_r"]])
    rng = np.random.default_rng(2)
    worst = 0.0
    for _ in range(300):
        s = np.r_[0, rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.2, 0.2),
                  rng.uniform(-0.4, 0.4)]
        worst = max(worst, max(abs(float(v)) for v in F(s)))
    assert worst < 1e-13


def test_closed_loop_is_exactly_the_linear_chain(strategy):
    z0 = np.array([-3.0, 0.3, -0.08, 0.01, 0.02])
    st = strategy

    def rhs(t, z):
        return st.model.rhs(z, st.rudder(z, -(st.xi(z) @ np.array(st.gains)), saturate=False),
                            np.zeros(2))
    sol = solve_ivp(rhs, (0, 5), z0, rtol=1e-12, atol=1e-13, dense_output=True)
    for t in (0.7, 2.0, 5.0):
        assert np.allclose(st.xi(sol.sol(t)), expm(st.A * t) @ st.xi(z0), atol=1e-9)


def test_numpy_and_casadi_laws_agree_and_track_the_reference(strategy):
    rng = np.random.default_rng(3)
    x = ca.SX.sym("x", 5)
    sv = ca.SX.sym("s")
    start = np.array([-2.5, 0.4, -0.1, 0.004, 0.01])
    pol = PivotTrackingPolicy.transfer(strategy, start, 7.0)
    f = ca.Function("u", [x, sv], [pol.control_casadi(x, sv)])
    for _ in range(30):
        s = start + rng.normal(0, 0.05, 5) * [1, 1, 0.3, 0.1, 0.1]
        for t in (0.0, 2.5, 8.0):
            assert float(f(s, t)) == pytest.approx(pol.control(s, t), abs=1e-12)
    # the reference starts at the start state: at s = 0 the law is the reference's own input
    xi = strategy.xi(start)
    assert np.allclose(pol._ref(0.0)[0], xi, atol=1e-12)


def test_the_one_clip_of_lg(strategy, bare):
    """The law divides by B2 max(phi_r, LG_CLIP/|B2|); the certifier calls any box with
    |B2| phi_r below LG_CLIP invalid, so a state where the clip acts is never inside."""
    k = strategy.coefficients
    # a yaw rate where the yaw damping erodes phi_r below the clip
    r = 0.3
    t = pivot_terms(NUMPY_OPS, k, 0.0, k.l * r, r)      # v = 0 at this r
    assert abs(k.b2) * t["phi_r"] < LG_CLIP
    s = np.array([-1.0, 0.0, 0.0, 0.0, r])      # outside the target
    u = strategy.rudder(s, np.array(0.0), saturate=False)
    assert np.isfinite(u)
    assert u == pytest.approx(-t["Lf3"] / (k.b2 * (LG_CLIP / abs(k.b2))))
    spec = dataclasses.replace(bare, model=dataclasses.replace(bare.model, yaw_rate_limit=0.3))
    tube = Tube(spec)
    ins, _ = tube.inside_many(s[None], -5.0)
    assert not ins[0]


# -- 3. the envelope with zero slack ----------------------------------------------------------
def test_sway_envelope_is_above_the_exact_integral(spec):
    """All three channels are nonzero for the sway spec with [mismatch] and [hold]; the
    Enclosure's half-widths must lie above sum_j b_j int_0^s |D e^{Aq} e_j| dq (closed form)
    at every node, with zero slack."""
    tube = Tube(spec)
    st, enc = tube.strategy, tube.enclosure
    b = disturbance_terms(st.model, 3).chain_bound
    assert np.all(b > 0)
    D = enc.directions
    for i, d in enumerate(D):
        ex = [ExactProjection(st.A, d, spec.horizon, channel=j) for j in range(3)]
        for jn in range(1, enc.count + 1, 7):
            s = jn * enc.step
            ref = sum(b[j] * ex[j].integral_abs(s) for j in range(3))
            assert enc.delta[jn, i] >= ref, (i, jn, enc.delta[jn, i], ref)


def test_operating_box_sups_hold_on_samples(spec):
    m = DockingModel.from_spec(spec)
    k = PivotChainStrategy.from_poles(m, (-0.5, -0.8, -1.2)).coefficients
    s_vp, s_r = sway_operating_sups(m)
    rng = np.random.default_rng(4)
    psi = rng.uniform(-math.pi / 2, math.pi / 2, 20000)
    v = rng.uniform(-m.sway_limit, m.sway_limit, 20000)
    r = rng.uniform(-m.yaw_rate_limit, m.yaw_rate_limit, 20000)
    t = pivot_terms(NUMPY_OPS, k, psi, v + k.l * r, r)
    assert np.abs(t["phi_vp"]).max() <= s_vp and np.abs(t["phi_r"]).max() <= s_r


def test_interval_forms_enclose_values_and_gradients(strategy):
    k = strategy.coefficients
    rng = np.random.default_rng(5)
    lo = np.array([-0.2, -0.02, -0.08])
    hi = np.array([0.1, 0.03, 0.05])
    z = [Box.variable(np.array([lo[i]]), np.array([hi[i]]), i, 3) for i in range(3)]
    t = pivot_terms(BOX_OPS, k, *z)
    pts = rng.uniform(lo, hi, (5000, 3))
    e = 1e-7
    for name in ("phi", "Lf3", "phi_r"):
        val = pivot_terms(NUMPY_OPS, k, *pts.T)[name]
        assert np.all(val >= t[name].value[0]) and np.all(val <= t[name].value[1])
        for i in range(3):
            dp = pts.copy()
            dp[:, i] += e
            g = (pivot_terms(NUMPY_OPS, k, *dp.T)[name] - val) / e
            gl, gh = t[name].grad[i]
            assert np.all(g >= gl - 1e-5) and np.all(g <= gh + 1e-5), (name, i)


# -- 4. soundness: the held closed loop from certified states ---------------------------------
def _fly_held(tube, policy, start, current, mismatch, T, period, sub=10):
    """The 5-state closed loop with the law sampled every period and held; current (K, 2)
    and mismatch (K, 4) piecewise constant over T; returns (min distance, validity ok)."""
    m = tube.model
    K = current.shape[0]
    z = np.array(start, dtype=float)
    dist = float(m.distance(z))
    ok = True
    h = period / sub
    t = 0.0
    Delta = m.hold_rudder_step if m.hold_period else math.inf
    while t < T - 1e-12:
        u = policy.control(z, t, saturate=False)
        ok &= abs(u) <= m.control_limit
        for _ in range(sub):
            piece = min(int(t / T * K), K - 1)
            d, e = current[piece], mismatch[piece]

            def f(zz):
                return mismatched_rhs(m, zz, u, d, e)
            k1 = f(z)
            k2 = f(z + 0.5 * h * k1)
            k3 = f(z + 0.5 * h * k2)
            k4 = f(z + h * k3)
            z = z + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            t += h
            dist = min(dist, float(m.distance(z)))
            if z[0] >= 0.0:   # the crossing: d^2 = y^2 + k psi^2 at x = 0
                dist = min(dist, math.sqrt(z[1] ** 2 + m.k * z[2] ** 2))
            ud = policy.control(z, t, saturate=False)
            ok &= abs(ud - u) <= Delta + 1e-9
            ok &= abs(z[3]) <= m.sway_limit and abs(z[4]) <= m.yaw_rate_limit
        if dist <= m.rho:
            break
    return dist, bool(ok)


VARIANTS = {"bare": dict(mismatch=None, hold=None), "hold": dict(mismatch=None),
            "mismatch": dict(hold=None)}


@pytest.mark.parametrize("which,least", [("bare", 3), ("hold", 1), ("mismatch", 1)])
def test_certified_states_dock_under_adversarial_inputs(spec, which, least):
    """From certified states outside the target, the 5-state closed loop (held law when the
    spec holds it) under constant-corner, bang-bang and random piecewise-constant currents
    and bang mismatch inputs at their bounds reaches the target within T, with the rudder in
    its limit, the held step within Delta and the state in the operating box."""
    s = dataclasses.replace(spec, **VARIANTS[which])
    tube = Tube(s)
    m = tube.model
    rng = np.random.default_rng(11)
    S = np.column_stack([rng.uniform(-1.8, -0.3, 400), rng.uniform(-0.6, 0.6, 400),
                         rng.uniform(-0.25, 0.25, 400), rng.uniform(-0.01, 0.01, 400),
                         rng.uniform(-0.02, 0.02, 400)])
    ins, _ = tube.inside_many(S, -5.0)
    starts = S[ins & (m.distance(S) > m.rho)][:6]
    assert starts.shape[0] >= least
    mis = np.array(m.mismatch)
    period = m.hold_period or 0.01
    bad = []
    for s0 in starts:
        pol = tube.policy(s0, -5.0)
        for h in range(6):
            K = 10
            cur = rng.choice([-1, 1], size=(K, 2)) * m.bound if h < 4 else \
                rng.uniform(-1, 1, (K, 2)) * m.bound
            if h < 2:
                cur = np.repeat(cur[:1], K, axis=0)
            e = rng.choice([-1, 1], size=(K, 4)) * mis
            dist, ok = _fly_held(tube, pol, s0, cur, e, 5.0, period)
            if not (dist <= m.rho and ok):
                bad.append((s0, h, dist, ok))
    assert not bad, bad


def test_full_sway_spec_certifies_no_state_beyond_the_target_today(spec):
    """Measured, not a property to keep: with the measured [mismatch] and the 1.5 deg hold the
    pivot-chain tube calls no state outside the target inside (docs/reach.md, "Sway as a
    state": the interval enclosure of the yaw rate from (xi3, v_p) binds).  When the
    certifier improves, this test is to be replaced by the soundness test above."""
    tube = Tube(spec)
    rng = np.random.default_rng(12)
    S = np.column_stack([rng.uniform(-2.0, 0.0, 300), rng.uniform(-0.8, 0.8, 300),
                         rng.uniform(-0.2, 0.2, 300), np.zeros(300), np.zeros(300)])
    ins, _ = tube.inside_many(S, -5.0)
    assert ins.any()
    assert not np.any(ins & (tube.model.distance(S) > tube.model.rho))
