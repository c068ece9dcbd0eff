"""Sliding-mode design (2.81)-(2.85)."""

import numpy as np
import pytest
from scipy.signal import place_poles

from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.control.smc import ackermann, design_sliding_mode


def thesis_steering_model(U=1.5):
    """(5.38) as printed, with the readings of the model sheet."""
    M = np.array([[34.0, 0, 0], [0, 2.1, 0], [0, 0, 1.0]])
    N = np.array([[-23.0, 11.5 - 18 * U, 0], [-3.1, -9.7, 0], [0, 1, 0]])
    b = np.array([9.6 * U * U, -3.84 * U * U, 0])
    return np.linalg.solve(M, N), np.linalg.solve(M, b)


def thesis_diving_model(U=1.5):
    """(5.41) as printed."""
    M = np.array([[34.0, 0, 0, 0], [0, 2.1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    N = np.array([[-23.0, -11.5 - 18 * U, 0, 0], [3.1, -9.7, 2.646, 0], [0, 1, 0, 0],
                  [1, 0, -U, 0]])
    b = np.array([-9.6 * U * U, -3.84 * U * U, 0, 0])
    return np.linalg.solve(M, N), np.linalg.solve(M, b)


def test_ackermann_agrees_with_scipy_place_poles():
    A, B = thesis_steering_model()
    K = ackermann(A, B, [-15, -5, -1])
    ref = place_poles(A, B.reshape(-1, 1), [-15, -5, -1]).gain_matrix
    assert np.allclose(K, ref, atol=1e-8)


def test_design_procedure_reproduces_printed_steering_gains():
    """(5.43): K = [13.99, -1.41, 0], k = [0.60, 0.10, 0.80] (up to sign)."""
    A, B = thesis_steering_model()
    d = design_sliding_mode(A, B, [-15, -5, 0], eta=0.5, phi=0.2)
    assert np.allclose(d.K, [13.99, -1.41, 0.0], atol=0.01)
    assert np.allclose(np.abs(d.k), [0.60, 0.10, 0.80], atol=0.01)


def test_design_procedure_reproduces_printed_diving_gains():
    """(5.44): K = [-2.62, 0.23, -3.72, 0], k = [0.90, -0.19, 0.19, 0.35] (up to sign)."""
    A, B = thesis_diving_model()
    d = design_sliding_mode(A, B, [-2 + 1.2j, -2 - 1.2j, -2, 0], eta=0.5, phi=1.2)
    assert np.allclose(d.K, [-2.62, 0.23, -3.72, 0.0], atol=0.01)
    sign = np.sign(d.k[0])
    assert np.allclose(sign * d.k, [0.90, -0.19, 0.19, 0.35], atol=0.01)


@pytest.mark.parametrize("which", ["steering", "diving"])
def test_our_designs_place_poles_and_surface_is_left_null_vector(which):
    d = getattr(LAUVAutopilot(), which)
    assert np.allclose(d.k @ d.Ac, 0.0, atol=1e-9)
    assert np.linalg.norm(d.k) == pytest.approx(1.0)
    assert d.kB > 0
    eig = np.linalg.eigvals(d.Ac)
    for pole in d.poles:
        assert np.min(np.abs(eig - pole)) < 1e-5
    sliding = np.linalg.eigvals(d.sliding_dynamics())
    assert np.all(sliding.real < 0)


def test_law_gives_reaching_dynamics_on_design_model():
    """On x' = A x + B u, the law makes s' = -eta tanh(s/phi) exactly (2.80)."""
    d = LAUVAutopilot().steering
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.normal(size=3)
        ref = np.array([0.0, 0.0, rng.normal()])
        u, s = d.law(list(x), list(ref))
        s_dot = d.k @ (d.A @ x + d.B.ravel() * u)
        assert s_dot == pytest.approx(-d.eta * np.tanh(s / d.phi), abs=1e-9)


def test_design_rejects_missing_zero_pole():
    A, B = thesis_steering_model()
    with pytest.raises(ValueError):
        design_sliding_mode(A, B, [-15, -5, -1], eta=0.5, phi=0.2)
