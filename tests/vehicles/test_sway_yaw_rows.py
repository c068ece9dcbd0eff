"""The 5-state model's sway and yaw rows (5.37)-(5.38) with quadratic damping, the pivot length
and the zeros of the lateral outputs y and y_p (vehicles/linear.py)."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.vehicles import (LAUV, lateral_zeros, pivot_length, steering_rate_model,
                                   steering_subsystem, sway_yaw_rows)


@pytest.mark.parametrize("U", [0.5, 1.0, 1.5])
def test_rows_are_the_steering_subsystem_plus_the_quadratic_damping(U):
    lauv = LAUV()
    rows, s = sway_yaw_rows(lauv, U), steering_subsystem(lauv, U)
    v, r, d = 0.04, -0.1, 0.2
    vd, rd = rows.rates(v, r, d)
    lin = s.A[:2, :2] @ [v, r] + s.B[:2, 0] * d
    quad = np.array([lauv.Y_vv * abs(v) * v + lauv.Y_rr * abs(r) * r,
                     lauv.N_vv * abs(v) * v + lauv.N_rr * abs(r) * r]) / [lauv.m22, lauv.m66]
    assert np.allclose([vd, rd], lin + quad, rtol=1e-12, atol=0)
    # with no sway the yaw row is (5.8)
    a, c, b = steering_rate_model(lauv, U)
    assert np.isclose(rows.rates(0.0, r, d)[1], a * r + c * abs(r) * r + b * d, rtol=1e-12)


def test_pivot_length_is_the_rudder_ratio_at_every_speed():
    lauv = LAUV()
    l = pivot_length(lauv)
    assert l == pytest.approx(0.1544, abs=1e-4)
    for U in (0.5, 1.0, 1.5):
        B = sway_yaw_rows(lauv, U).B
        assert -B[0] / B[1] == pytest.approx(l, rel=1e-12)
        # the point l ahead: its lateral acceleration is free of the rudder
        assert abs(B[0] + l * B[1]) < 1e-12


@pytest.mark.parametrize("U", [1.0, 1.5])
def test_y_has_a_right_half_plane_zero_and_y_p_a_stable_one(U):
    z = lateral_zeros(LAUV(), U)
    assert np.all(np.abs(z["y"].imag) < 1e-9) and np.all(np.abs(z["y_p"].imag) < 1e-9)
    assert np.sum(z["y"].real > 0) == 1          # non-minimum phase
    assert len(z["y_p"]) == 1 and z["y_p"][0].real < 0
    if U == 1.0:
        assert z["y"].real.max() == pytest.approx(3.68, abs=0.01)
        assert z["y_p"][0].real == pytest.approx(-5.77, abs=0.01)


def test_zeros_match_the_transfer_function_numerator():
    """Independent check: the numerator of C (sI - A)^-1 B, sampled at points, vanishes at the
    zeros returned (to rounding) and not elsewhere."""
    lauv, U = LAUV(), 1.0
    s = steering_subsystem(lauv, U)
    A = np.zeros((4, 4)); A[:3, :3] = s.A; A[3, 0], A[3, 2] = 1.0, U
    B = np.r_[s.B[:, 0], 0.0]
    for name, C in (("y", [0, 0, 0, 1.0]), ("y_p", [0, 0, pivot_length(lauv), 1.0])):
        G = lambda q: np.array(C) @ np.linalg.solve(q * np.eye(4) - A, B)
        for q in lateral_zeros(lauv, U)[name]:
            assert abs(G(q.real)) < 1e-9 * abs(G(q.real + 1.0))
        assert abs(G(0.37)) > 1e-3
