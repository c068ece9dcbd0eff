"""Decay-rate LMIs (2.62)-(2.63): known answers, three-valued outcomes, polytope soundness."""

import numpy as np
import pytest

from hybridverify.certificates import polytopes as poly
from hybridverify.certificates.lyapunov import (certify_autopilot, check_lyapunov,
                                                max_decay_rate)
from hybridverify.certificates.polytopes import Vertex
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES


@pytest.fixture(scope="module")
def claims(autopilot):
    return {c.name: c for c in certify_autopilot(autopilot)}


def test_normal_stable_matrix_decay_rate_is_its_abscissa():
    res = max_decay_rate([Vertex(np.diag([-1.0, -3.0]), {}, True)])
    assert res.verdict.status == "holds"
    assert res.alpha == pytest.approx(1.0, rel=2e-3) and res.alpha < 1.0
    assert check_lyapunov(res.P, [np.diag([-1.0, -3.0])], res.alpha).ok


def test_unstable_realizable_matrix_is_violated_not_an_exception():
    res = max_decay_rate([Vertex(np.array([[0.1, 1.0], [0.0, -1.0]]), {"x": 1}, True)])
    assert res.verdict.status == "violated"
    assert res.verdict.details["counterexample"]["spectral_abscissa"] == pytest.approx(0.1)
    assert res.P is None


def test_no_common_lyapunov_function_is_unknown():
    # two stable matrices whose convex combination (1/2)(A1 + A2) is unstable: no common P
    A1 = np.array([[-0.1, 10.0], [0.0, -0.1]])
    A2 = A1.T
    assert max(np.linalg.eigvals(0.5 * (A1 + A2)).real) > 0
    res = max_decay_rate([Vertex(A1, {}, True), Vertex(A2, {}, True)])
    assert res.verdict.status == "unknown"
    assert "infeasible" in res.verdict.reason


def test_check_rejects_a_wrong_P():
    A = np.diag([-1.0, -2.0])
    assert not check_lyapunov(-np.eye(2), [A], 0.5).ok
    assert not check_lyapunov(np.eye(2), [A], 1.5).ok          # decay faster than possible
    assert not check_lyapunov(np.array([[1.0, 0.1], [0.0, 1.0]]), [A], 0.1).ok   # asymmetric


def test_nominal_sliding_dynamics_reach_the_placed_poles(claims):
    st = claims["lyapunov.steering.sliding_nominal"].result
    dv = claims["lyapunov.diving.sliding_nominal"].result
    # sliding poles [-15, -5] and [-2 +/- 1.2i, -2]: alpha < 5 and < 2, approached closely
    assert st.verdict.status == "holds" and 4.99 < st.alpha < 5.0
    assert dv.verdict.status == "holds" and 1.99 < dv.alpha < 2.0


def test_all_autopilot_claims_hold_and_their_P_checks(claims):
    for c in claims.values():
        r = c.result
        assert r.verdict.status == "holds", c.name
        assert check_lyapunov(r.P, [v.A for v in r.vertices], r.alpha).ok
        assert 0 < r.alpha <= r.alpha_upper


def test_robust_rates_are_below_nominal(claims):
    for sub in ("steering", "diving"):
        nom = claims[f"lyapunov.{sub}.closed_loop_nominal"].result.alpha
        for unc in ("derivatives", "speed"):
            assert claims[f"lyapunov.{sub}.closed_loop_{unc}"].result.alpha < nom


@pytest.mark.parametrize("sub", ["steering", "diving"])
def test_derivative_polytope_contains_random_parameters(claims, autopilot, sub):
    """Soundness of the vertex argument: the certified P works for sampled parameters."""
    c = claims[f"lyapunov.{sub}.closed_loop_derivatives"]
    design = c.design
    g_lo, g_hi = poly.sector_gains(design)
    rng = np.random.default_rng(3)
    mats = []
    for _ in range(60):
        f = {n: float(rng.uniform(0.8, 1.2)) for n in HYDRODYNAMIC_DERIVATIVES}
        A, B = poly.subsystem_matrices(autopilot.vehicle.scaled(f), sub, 1.5)
        mats.append(poly.closed_loop(A, B, design, float(rng.uniform(g_lo, g_hi))))
    assert check_lyapunov(c.result.P, mats, c.result.alpha).ok


@pytest.mark.parametrize("sub", ["steering", "diving"])
def test_speed_polygon_contains_the_speed_range(claims, autopilot, sub):
    c = claims[f"lyapunov.{sub}.closed_loop_speed"]
    g_lo, g_hi = poly.sector_gains(c.design)
    mats = []
    for U in np.linspace(0.6, 2.0, 57):
        A, B = poly.subsystem_matrices(autopilot.vehicle, sub, float(U))
        for g in (g_lo, 0.5 * (g_lo + g_hi), g_hi):
            mats.append(poly.closed_loop(A, B, c.design, g))
    assert check_lyapunov(c.result.P, mats, c.result.alpha).ok


def test_speed_polygon_encloses_the_parabola():
    t, verts = poly.speed_polygon(0.6, 2.0, 6)
    V = np.array(verts)
    for U in np.linspace(0.6, 2.0, 101):
        # inside: below the chord, above every tangent line
        chord = 0.36 + (4.0 - 0.36) * (U - 0.6) / 1.4
        assert U * U <= chord + 1e-12
        assert all(U * U >= 2 * a * U - a * a - 1e-12 for a in t)
    assert V[0].tolist() == [0.6, 0.36] and V[-1].tolist() == [2.0, 4.0]


def test_entry_intervals_are_exact_for_disjoint_groups(autopilot):
    A_lo, A_hi, B_lo, B_hi, disjoint = poly.entry_intervals(
        autopilot.vehicle, "steering", 1.5, HYDRODYNAMIC_DERIVATIVES, 0.2)
    assert disjoint
    v = autopilot.vehicle
    # A[0, 0] = (Y_v + Y_uv U0) / m22: both negative, extremes at +/-20 %
    a00 = (v.Y_v + v.Y_uv * 1.5) / v.m22
    assert A_lo[0, 0] == pytest.approx(1.2 * a00) and A_hi[0, 0] == pytest.approx(0.8 * a00)
    assert A_lo[2, 1] == A_hi[2, 1] == 1.0
