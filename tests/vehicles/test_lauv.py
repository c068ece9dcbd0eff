"""Physics invariants of the LAUV 6-DOF model (4.1)-(4.13)."""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hybridverify.vehicles import LAUV, steering_subsystem
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES


@pytest.fixture(scope="module")
def lauv():
    return LAUV()


def numerical_jacobian(lauv, x0, u0, current=(0.0, 0.0, 0.0), h=1e-6):
    def f(x):
        e, n = lauv.derivatives(x[:6], x[6:], u0, current)
        return np.concatenate([e, n])
    jac = np.zeros((12, 12))
    for i in range(12):
        e = np.zeros(12)
        e[i] = h
        jac[:, i] = (f(x0 + e) - f(x0 - e)) / (2 * h)
    return jac


def trim(lauv, U=1.5):
    x0 = np.zeros(12)
    x0[6] = U
    return x0, np.array([lauv.steady_thrust(U), 0.0, 0.0])


def test_mass_matrix_is_symmetric_positive_definite(lauv):
    M = lauv.mass_matrix
    assert np.allclose(M, M.T)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    assert M[0, 0] == 19.0 and M[0, 4] == pytest.approx(0.27) and M[1, 3] == pytest.approx(-0.27)


def test_coriolis_does_no_work_and_matches_legible_entries(lauv):
    rng = np.random.default_rng(1)
    for _ in range(200):
        nu = rng.normal(size=6)
        C = np.array(lauv.coriolis_rows(list(nu)), dtype=float)
        assert abs(nu @ C @ nu) < 1e-10
        assert np.allclose(C + C.T, 0.0)
    u, v, w, p, q, r = nu
    assert C[0, 4] == pytest.approx(34 * w)
    assert C[0, 5] == pytest.approx(-34 * v + 0.27 * p)
    assert C[1, 5] == pytest.approx(19 * u + 0.27 * q)


def test_damping_and_lift_dissipate_in_forward_flight(lauv):
    rng = np.random.default_rng(2)
    for _ in range(5000):
        nu = rng.uniform([0.0, -1, -1, -2, -2, -2], [2.0, 1, 1, 2, 2, 2])
        DL = np.array(lauv.damping_rows(list(nu)), float) + np.array(lauv.lift_rows(list(nu)), float)
        assert nu @ DL @ nu >= -1e-12


def test_energy_never_increases_without_input(lauv):
    """With zero input and no current, kinetic + potential energy is non-increasing."""
    eta0 = np.array([0.0, 0.0, 10.0, 0.3, -0.2, 0.5])
    nu0 = np.array([1.5, 0.3, -0.2, 0.5, 0.3, -0.4])

    def rhs(_, x):
        e, n = lauv.derivatives(x[:6], x[6:], np.zeros(3))
        return np.concatenate([e, n])

    sol = solve_ivp(rhs, (0, 30), np.concatenate([eta0, nu0]), rtol=1e-10, atol=1e-12,
                    t_eval=np.linspace(0, 30, 601))
    energy = np.array([lauv.kinetic_energy(x[6:]) + lauv.potential_energy(x[:6]) for x in sol.y.T])
    assert energy[-1] < energy[0] - 1.0   # it really dissipates
    assert np.all(np.diff(energy) <= 1e-9)


def _steady_surge(lauv, thrust):
    def rhs(_, x):
        e, n = lauv.derivatives(x[:6], x[6:], [thrust, 0.0, 0.0])
        return np.concatenate([e, n])
    sol = solve_ivp(rhs, (0, 60), np.zeros(12), rtol=1e-9, atol=1e-11)
    return sol.y[:, -1]


def test_constant_thrust_settles_at_speed_model_surge(lauv):
    """(5.36): steady surge solves X_u u + X_|u|u u^2 + X_prop = 0.

    Exactly so for a neutrally buoyant vehicle.  The real LAUV is 1 N positively buoyant: it
    trims a few degrees nose-down, and the buoyancy's surge component (W - B) sin(theta)
    lowers the surge slightly; (5.36) neglects that coupling, so we allow 1 %.
    """
    thrust = 9.0
    expected = (-lauv.X_u - np.sqrt(lauv.X_u ** 2 - 4 * lauv.X_uu * thrust)) / (2 * lauv.X_uu)
    assert expected == pytest.approx(1.5, rel=1e-9)
    neutral = dataclasses.replace(lauv, W_minus_B=0.0)
    assert _steady_surge(neutral, thrust)[6] == pytest.approx(expected, rel=1e-6)
    x = _steady_surge(lauv, thrust)
    assert x[6] == pytest.approx(expected, rel=1e-2)
    assert x[4] < 0  # trimmed nose-down by the positive buoyancy


def test_positive_rudder_turns_to_port_as_the_controller_assumes(lauv):
    x0, u0 = trim(lauv)
    u0[1] = np.deg2rad(10)

    def rhs(_, x):
        e, n = lauv.derivatives(x[:6], x[6:], u0)
        return np.concatenate([e, n])

    sol = solve_ivp(rhs, (0, 5), x0, rtol=1e-9, atol=1e-11)
    psi_final = sol.y[5, -1]
    # the steering design model says the same: B[r] < 0
    B = steering_subsystem(lauv, 1.5).B
    assert psi_final < -0.1
    assert B[1, 0] < 0 and np.sign(psi_final) == np.sign(B[1, 0])


def test_fixed_rudder_straight_line_stability_at_cruise(lauv):
    x0, u0 = trim(lauv)
    jac = numerical_jacobian(lauv, x0, u0)
    idx = [7, 11]  # v, r
    assert np.all(np.linalg.eigvals(jac[np.ix_(idx, idx)]).real < 0)
    vert = [8, 10, 4]  # w, q, theta
    assert np.all(np.linalg.eigvals(jac[np.ix_(vert, vert)]).real < 0)


def test_literal_reading_of_printed_lift_matrix_is_unstable(lauv):
    """The reason for reading (6.4) as derivatives: the literal sign destabilizes sway-yaw."""
    literal = dataclasses.replace(lauv, Y_uv=-lauv.Y_uv, Y_ur=-lauv.Y_ur, N_uv=-lauv.N_uv,
                                  N_ur=-lauv.N_ur)
    x0, u0 = trim(literal)
    jac = numerical_jacobian(literal, x0, u0)
    idx = [7, 11]
    assert np.max(np.linalg.eigvals(jac[np.ix_(idx, idx)]).real) > 0


def test_current_enters_through_relative_velocity(lauv):
    """A vehicle at rest relative to the water drifts with the current and feels no force."""
    eta = np.array([0, 0, 5, 0, 0, 0.7])
    e, n = lauv.derivatives(eta, np.zeros(6), np.zeros(3), current=(0.3, -0.2, 0.0))
    assert np.allclose(e[:3], [0.3, -0.2, 0.0])
    e0, n0 = lauv.derivatives(eta, np.zeros(6), np.zeros(3))
    assert np.allclose(n, n0)


@pytest.mark.parametrize("bad", [
    dict(eta=[0, 0, 0, 0, 0, np.nan]),
    dict(nu=[np.inf, 0, 0, 0, 0, 0]),
    dict(eta=[0, 0, 0]),
    dict(inputs=[1.0, 2.0]),
    dict(current=[0.1, np.nan, 0.0]),
])
def test_bad_input_raises_value_error(lauv, bad):
    args = dict(eta=np.zeros(6), nu=np.zeros(6), inputs=np.zeros(3), current=np.zeros(3))
    args.update(bad)
    with pytest.raises(ValueError):
        lauv.derivatives(**args)


def test_scaled_perturbs_only_named_derivatives(lauv):
    p = lauv.scaled({"Y_v": 1.2, "N_r": 0.8})
    assert p.Y_v == pytest.approx(1.2 * lauv.Y_v) and p.N_r == pytest.approx(0.8 * lauv.N_r)
    assert p.Z_w == lauv.Z_w
    assert "Y_v" in HYDRODYNAMIC_DERIVATIVES
    with pytest.raises(ValueError):
        lauv.scaled({"mass": 2.0})
