"""Scalar and norm bridges (2.47)-(2.51) against closed forms."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach.bridge import (AffineScalarGame, ScalarGame, norm_bridge,
                                       scalar_bridge)
from hybridverify.reach.sets import Ball, Box


def integrator_game(p: float, q: float) -> AffineScalarGame:
    """x' = u + v, |u| <= p, |v| <= q."""
    return AffineScalarGame(lambda t, x: 0.0, lambda t, x: 1.0, lambda t, x: 1.0,
                            Box.symmetric(p), Box.symmetric(q))


def test_hamiltonians_of_the_integrator_are_exact():
    g = integrator_game(1.0, 0.4)
    assert g.f1(0.0, 3.0) == pytest.approx(0.6)     # max_u min_v (u + v) = p - q
    assert g.f2(0.0, 3.0) == pytest.approx(-0.6)    # min_u max_v (u + v) = q - p


def test_controller_stronger_bridge_widens_linearly_backward():
    p, q, l1, l2, theta = 1.0, 0.4, -0.5, 0.5, 0.0
    br = scalar_bridge(integrator_game(p, q), l1, l2, theta, -3.0)
    assert br.tau_star is None
    for t in (-0.5, -1.7, -3.0):
        w1, w2 = br.bounds(t)
        assert w1 == pytest.approx(l1 + (p - q) * (t - theta), abs=1e-7)
        assert w2 == pytest.approx(l2 - (p - q) * (t - theta), abs=1e-7)
    assert br.contains(-2.0, 1.6) and not br.contains(-2.0, 1.8)


def test_adversary_stronger_bridge_closes_at_tau_star():
    p, q, l1, l2, theta = 0.5, 1.0, -1.0, 1.0, 0.0
    br = scalar_bridge(integrator_game(p, q), l1, l2, theta, -5.0)
    assert br.tau_star == pytest.approx(theta - (l2 - l1) / (2 * (q - p)), abs=1e-6)
    assert not br.contains(-2.5, 0.0)                 # before tau*: no bridge
    assert br.contains(-1.0, 0.4) and not br.contains(-1.0, 0.6)


def test_linear_drift_matches_the_exponential_solution():
    # x' = a x + u + v: w2' = a w2 + (q - p), w2(0) = l2
    a, p, q, l2 = -0.7, 0.2, 0.5, 1.0
    g = AffineScalarGame(lambda t, x: a * x, lambda t, x: 1.0, lambda t, x: 1.0,
                         Box.symmetric(p), Box.symmetric(q))
    br = scalar_bridge(g, -l2, l2, 0.0, -2.0)
    c = (q - p) / a
    for t in (-0.3, -1.0, -2.0):
        expect = (l2 + c) * math.exp(a * t) - c
        assert br.bounds(t)[1] == pytest.approx(expect, rel=1e-6)


def test_box_and_ball_support_functions():
    box = Box((-1.0, 0.0), (2.0, 3.0))
    assert box.support([1.0, -1.0]) == pytest.approx(2.0)
    assert box.support([-2.0, 1.0]) == pytest.approx(5.0)
    ball = Ball((1.0, 0.0), 2.0)
    assert ball.support([3.0, 4.0]) == pytest.approx(3.0 + 10.0)
    with pytest.raises(InputError):
        Box((1.0,), (0.0,))
    with pytest.raises(InputError):
        Box((float("nan"),), (0.0,))
    with pytest.raises(InputError):
        Ball((0.0,), -1.0)


def test_casadi_hamiltonians_agree_with_the_exact_affine_ones():
    exact = integrator_game(0.5, 1.0)
    num = ScalarGame(lambda t, x, u, v: u[0] + v[0], Box.symmetric(0.5), Box.symmetric(1.0))
    for x in (-1.0, 0.3):
        assert num.f1(0.0, x) == pytest.approx(exact.f1(0.0, x), abs=1e-6)
        assert num.f2(0.0, x) == pytest.approx(exact.f2(0.0, x), abs=1e-6)


def test_casadi_hamiltonians_of_a_nonaffine_game():
    # x' = -x + u (1 + 0.5 sin x) + v^2, |u| <= 1, |v| <= 1:
    # f1 = -x + (1 + 0.5 sin x) + 0,  f2 = -x - (1 + 0.5 sin x) + 1
    num = ScalarGame(lambda t, x, u, v: -x + u[0] * (1 + 0.5 * ca.sin(x)) + v[0] ** 2,
                     Box.symmetric(1.0), Box.symmetric(1.0))
    x = 0.3
    gain = 1 + 0.5 * math.sin(x)
    assert num.f1(0.0, x) == pytest.approx(-x + gain, abs=1e-6)
    assert num.f2(0.0, x) == pytest.approx(-x - gain + 1.0, abs=1e-6)


def test_casadi_bridge_closes_like_the_exact_one():
    num = ScalarGame(lambda t, x, u, v: u[0] + v[0], Box.symmetric(0.5), Box.symmetric(1.0))
    br = scalar_bridge(num, -1.0, 1.0, 0.0, -4.0, rtol=1e-6, atol=1e-8)
    assert br.tau_star == pytest.approx(-2.0, abs=1e-4)


def test_norm_bridge_of_the_planar_integrator():
    # x' = u + v in R^2 with balls |u| <= p, |v| <= q: R' = q - p
    p, q, rho = 0.5, 1.0, 1.0
    nb = norm_bridge(lambda t, x: np.zeros(2), lambda t, x: np.eye(2), lambda t, x: np.eye(2),
                     Ball((0.0, 0.0), p), Ball((0.0, 0.0), q), rho, 0.0, -4.0)
    assert nb.radius_at(-1.0) == pytest.approx(rho - (q - p) * 1.0, abs=1e-6)
    assert nb.tau_star == pytest.approx(-rho / (q - p), abs=1e-5)
    assert nb.contains(-1.0, [0.3, 0.3]) and not nb.contains(-1.0, [0.4, 0.35])


def test_bad_bridge_input_is_rejected():
    g = integrator_game(1.0, 0.5)
    with pytest.raises(InputError):
        scalar_bridge(g, 1.0, -1.0, 0.0, -1.0)           # inverted target
    with pytest.raises(InputError):
        scalar_bridge(g, -1.0, float("nan"), 0.0, -1.0)
    with pytest.raises(InputError):
        scalar_bridge(g, -1.0, 1.0, 0.0, 1.0)            # t0 after theta
