"""The local cross-track law (5.22)-(5.29): reaching law on its design model, agreement with
the maneuver layer's implementation, symbolic evaluation."""

import math

import casadi as ca
import numpy as np
import pytest

from hybridverify.certificates import crosstrack as ct
from hybridverify.vehicles import LAUV, steering_subsystem


def test_yaw_coefficients_are_affine_in_surge():
    lauv = LAUV()
    yaw = ct.yaw_coefficients(lauv)
    for u in (0.6, 1.5, 2.0):
        sub = steering_subsystem(lauv, u)
        a1, a2, b = yaw.at(u)
        assert a1 == pytest.approx(sub.A[1, 1], abs=1e-12)
        assert a2 == pytest.approx(sub.A[1, 0], abs=1e-12)
        assert b == pytest.approx(sub.B[1, 0], abs=1e-12)


def test_reaching_law_holds_on_the_design_model():
    """On r' = a1 r + a2 v + b delta, psi_cte' = r, eps' = -U sin(psi_cte) (beta' = 0):
    sigma' = -eta tanh(sigma / phi) (5.23)."""
    lauv, g = LAUV(), ct.CrossTrackGains()
    rng = np.random.default_rng(0)
    for _ in range(50):
        eps, pc, r, v, u = rng.uniform([-3, -1, -0.3, -0.1, 1.0], [3, 1, 0.3, 0.1, 2.0])
        U = math.hypot(u, v)
        a1, a2, b = ct.yaw_coefficients(lauv).at(u)
        delta = ct.rudder(eps, pc, r, v, U, (a1, a2, b), g)
        r_dot = a1 * r + a2 * v + b * delta
        eps_dot = -U * math.sin(pc)
        sig_dot = (-U * r_dot * math.cos(pc) + U * r * r * math.sin(pc)
                   - g.lambda1 * U * math.cos(pc) * r + g.lambda2 * eps_dot)
        sigma = ct.surface(eps, pc, r, U, g)
        assert sig_dot == pytest.approx(-g.eta * math.tanh(sigma / g.phi), abs=1e-9)


def test_error_sign_and_zero_command_square_to_the_track():
    # track along +x: a vehicle at y = +1 (starboard) has eps = -1 (port positive)
    assert ct.crosstrack_error(0.0, 1.0, (10.0, 0.0), 0.0) == pytest.approx(-1.0)
    yaw = ct.yaw_coefficients(LAUV()).at(1.5)
    assert ct.rudder(0.5, math.pi / 2, 0.0, 0.0, 1.5, yaw, ct.CrossTrackGains()) == 0.0


def test_symbolic_and_float_evaluation_agree():
    g = ct.CrossTrackGains()
    yaw = ct.yaw_coefficients(LAUV())
    x = ca.SX.sym("x", 5)
    U = ct.speed(x[3], x[4])
    pc = ct.heading_error(x[1], 0.0, x[3], x[4])
    expr = ct.rudder(x[0], pc, x[2], x[4], U, yaw.at(x[3]), g)
    f = ca.Function("f", [x], [expr])
    for p in np.random.default_rng(1).uniform([-2, -0.5, -0.2, 1.2, -0.1],
                                              [2, 0.5, 0.2, 1.8, 0.1], (10, 5)):
        Uf = math.hypot(p[3], p[4])
        pcf = ct.heading_error(p[1], 0.0, p[3], p[4])
        ref = ct.rudder(p[0], pcf, p[2], p[4], Uf, yaw.at(p[3]), g)
        assert float(f(p)) == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_agrees_with_the_maneuver_layer():
    """Same conventions as hybridverify.control.cross_track, so the two can be swapped."""
    import hybridverify.control.cross_track as mod
    lauv = LAUV()
    g = ct.CrossTrackGains()
    theirs = mod.CrossTrackGains(g.lambda1, g.lambda2, g.eta, g.phi)
    rng = np.random.default_rng(4)
    for _ in range(30):
        eps, pc, r, v, u = rng.uniform([-3, -1, -0.3, -0.1, 1.0], [3, 1, 0.3, 0.1, 2.0])
        U = math.hypot(u, v)
        model = mod.yaw_model(lauv, u)
        d_theirs, s_theirs = mod.cross_track_rudder(eps, pc, r, v, U, model, theirs)
        d_ours = ct.rudder(eps, pc, r, v, U, ct.yaw_coefficients(lauv).at(u), g)
        assert d_ours == pytest.approx(d_theirs, rel=1e-9, abs=1e-12)
        assert ct.surface(eps, pc, r, U, g) == pytest.approx(s_theirs, rel=1e-12, abs=1e-12)
