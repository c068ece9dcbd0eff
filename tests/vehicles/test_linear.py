"""The decoupled subsystems (5.36)-(5.41) are the 6-DOF model's linearization."""

import dataclasses

import numpy as np
import pytest

from hybridverify.vehicles import (LAUV, diving_subsystem, speed_subsystem, steering_rate_model,
                                   steering_subsystem)


def jacobians(lauv, U):
    x0 = np.zeros(12)
    x0[6] = U
    u0 = np.array([lauv.steady_thrust(U), 0.0, 0.0])

    def f(x, u):
        e, n = lauv.derivatives(x[:6], x[6:], u)
        return np.concatenate([e, n])
    h = 1e-6
    A = np.zeros((12, 12))
    B = np.zeros((12, 3))
    for i in range(12):
        e = np.zeros(12)
        e[i] = h
        A[:, i] = (f(x0 + e, u0) - f(x0 - e, u0)) / (2 * h)
    for i in range(3):
        e = np.zeros(3)
        e[i] = h
        B[:, i] = (f(x0, u0 + e) - f(x0, u0 - e)) / (2 * h)
    return A, B


@pytest.mark.parametrize("U", [0.6, 1.5, 2.0])
def test_steering_and_diving_match_6dof_jacobian(U):
    """Exact match once the roll coupling m z_G, which section 5.9 neglects, is removed."""
    lauv = dataclasses.replace(LAUV(), m_zG=0.0)
    A, B = jacobians(lauv, U)
    st = steering_subsystem(lauv, U)
    idx = [7, 11, 5]  # v, r, psi
    assert np.allclose(st.A, A[np.ix_(idx, idx)], atol=1e-6)
    assert np.allclose(st.B[:, 0], B[idx, 1], atol=1e-6)
    dv = diving_subsystem(lauv, U)
    idx = [8, 10, 4, 2]  # w, q, theta, z
    # the 6-DOF model couples surge into pitch through M[4,0] = m z_G; the decoupled model
    # assumes u' = 0 at trim, which holds at the linearization point.
    assert np.allclose(dv.A, A[np.ix_(idx, idx)], atol=1e-6)
    assert np.allclose(dv.B[:, 0], B[idx, 2], atol=1e-6)
    sp = speed_subsystem(lauv, U)
    assert sp.A[0, 0] == pytest.approx(A[6, 6], abs=1e-6)


def test_steering_rate_model_uses_vehicle_parameters():
    lauv = LAUV()
    a, c, b = steering_rate_model(lauv, 1.5)
    assert a == pytest.approx((lauv.N_r + lauv.N_ur * 1.5) / lauv.m66)
    assert b < 0 and a < 0 and c < 0
    a2, _, _ = steering_rate_model(lauv.scaled({"N_r": 1.2}), 1.5)
    assert a2 < a


def test_neglected_roll_coupling_is_small_at_cruise():
    """With m z_G = 0.27 the full Jacobian differs from the decoupled model by the roll
    coupling through M^-1.  At 1.5 m/s it changes the sway row by up to 17 % (the v' = f(r)
    entry) and leaves the yaw row as it is: model error that the sliding mode must absorb, and
    that the sliding-condition certificate checks on the 6-DOF model."""
    lauv = LAUV()
    A, _ = jacobians(lauv, 1.5)
    st = steering_subsystem(lauv, 1.5)
    idx = [7, 11, 5]
    rel = np.abs(st.A - A[np.ix_(idx, idx)]) / (np.abs(st.A) + 1e-9)
    assert np.max(rel[0]) > 0.01          # the coupling is real
    assert np.max(rel[0]) < 0.2
    assert np.max(rel[1:]) < 1e-4
