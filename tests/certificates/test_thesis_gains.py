"""The design procedure (2.81)-(2.85) reproduces the printed gains (5.43)-(5.44) when applied to
the printed models (5.38) and (5.41), so any difference in our gains comes from the models
(derived from the 6-DOF parameters, see hybridverify/vehicles/linear.py), not the procedure."""

import numpy as np
import pytest

from hybridverify.control.autopilot import DIVING_POLES, STEERING_POLES
from hybridverify.control.smc import design_sliding_mode

U0 = 1.5


def printed_steering():
    """(5.38) with Y_v=-23, Y_r=+11.5, N_v=-3.1, N_r=-9.7, m=18 in -m U0 r, masses 34, 2.1."""
    M = np.diag([34.0, 2.1, 1.0])
    N = np.array([[-23.0, 11.5 - 18.0 * U0, 0.0], [-3.1, -9.7, 0.0], [0.0, 1.0, 0.0]])
    b = np.array([9.6 * U0 ** 2, -3.84 * U0 ** 2, 0.0])
    return np.linalg.solve(M, N), np.linalg.solve(M, b)


def printed_diving():
    """(5.41) with Z_w=-23, Z_q=-11.5, M_w=+3.1, M_q=-9.7, "Z_q - m U0", "+z_G W"."""
    M = np.diag([34.0, 2.1, 1.0, 1.0])
    N = np.array([[-23.0, -11.5 - 18.0 * U0, 0.0, 0.0], [3.1, -9.7, 2.646, 0.0],
                  [0.0, 1.0, 0.0, 0.0], [1.0, 0.0, -U0, 0.0]])
    b = np.array([-9.6 * U0 ** 2, -3.84 * U0 ** 2, 0.0, 0.0])
    return np.linalg.solve(M, N), np.linalg.solve(M, b)


def test_steering_gains_match_5_43():
    A, B = printed_steering()
    d = design_sliding_mode(A, B, STEERING_POLES, eta=0.5, phi=0.2, angle_states=(2,))
    assert np.round(d.K, 2).tolist() == [13.99, -1.41, 0.0]
    # the surface is defined up to sign; ours has k^T B > 0.  The expanded law's 0.60 (the
    # "0.56" of the text is a typo) and its switching gain eta / k^T B = 12.6
    assert np.round(np.abs(d.k), 2).tolist() == [0.60, 0.10, 0.80]
    assert d.eta / d.kB == pytest.approx(12.6, abs=0.05)


def test_diving_gains_match_5_44():
    A, B = printed_diving()
    d = design_sliding_mode(A, B, DIVING_POLES, eta=0.5, phi=1.2, angle_states=(2,))
    assert np.round(d.K, 2).tolist() == [-2.62, 0.23, -3.72, 0.0]
    assert np.round(d.k, 2).tolist() == [0.90, -0.19, 0.19, 0.35]


def test_our_gains_differ_because_the_models_do(autopilot):
    A, _ = printed_steering()
    assert not np.allclose(autopilot.steering.A, A, atol=0.05)
    assert not np.allclose(np.round(autopilot.steering.K, 2), [13.99, -1.41, 0.0])
    # same procedure, same poles: the placed spectrum is identical
    assert np.allclose(np.sort(np.linalg.eigvals(autopilot.steering.Ac).real), [-15, -5, 0],
                       atol=1e-9)
