"""The disturbance envelope against a high-accuracy reference, with zero slack.

membership.Enclosure bounds, for each tracked direction D_i, the exact bang-bang worst case
by * int_0^s |D_i e^{Aq} e1| dq (docs/reach.md, "Why inside is sound", step 1) by a trapezoid
sum plus a Lipschitz correction.  A trapezoid sum alone is not an upper bound (it is below the
integral wherever |D_i e^{Aq} e1| is concave), by about as much as the correction adds, so the
reference here is not another quadrature on the same grid: it is the closed form of the
eigen-decomposition e^{Aq} e1 = sum_k v_k c_k e^{lambda_k q}, integrated exactly between the
sign changes of D_i e^{Aq} e1, and cross-checked with scipy's adaptive quadrature at 1e-12.
Removing the Lipschitz correction makes ``test_envelope_is_above_the_exact_integral`` fail.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from hybridverify.reach import load_spec
from hybridverify.reach.dynamics import DockingModel
from hybridverify.reach.membership import Enclosure, law_direction, model_bound_lateral
from hybridverify.reach.strategy import ChainStrategy, default_poles

SPECS = ["docking", "docking_lateral04", "docking_kinematic"]


def _strategy(name: str) -> tuple[ChainStrategy, float, float]:
    spec = load_spec(name)
    model = DockingModel.from_spec(spec)
    poles = tuple(spec.options.strategy_poles) or default_poles(model.kind)
    return ChainStrategy.from_poles(model, poles), spec.horizon, spec.options.step


class ExactProjection:
    """g(q) = d . e^{Aq} e_j (channel j, default e1) = sum_k w_k e^{lambda_k q} (distinct eigenvalues), and the exact
    int_0^s |g(q)| dq from the closed form between the real roots of g."""

    def __init__(self, A: np.ndarray, d: np.ndarray, horizon: float, channel: int = 0):
        lam, V = np.linalg.eig(A)
        assert np.min(np.abs(lam[:, None] - lam[None] + np.eye(len(lam)))) > 1e-3
        c = np.linalg.solve(V, np.eye(len(lam))[:, channel])
        self.lam, self.w = lam, (d @ V) * c
        q = np.linspace(0.0, horizon, 200001)
        v = self.g(q)
        # a sum of n real exponentials has at most n - 1 real roots: a fine sign scan finds them
        idx = np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]
        self.roots = [brentq(self.g, q[i], q[i + 1], xtol=1e-15, rtol=1e-15) for i in idx]
        assert len(self.roots) < len(lam)

    def g(self, q):
        q = np.asarray(q, dtype=float)
        return np.real(np.exp(np.multiply.outer(q, self.lam)) @ self.w)

    def primitive(self, q: float) -> float:
        return float(np.real(np.sum(self.w / self.lam * np.exp(self.lam * q))))

    def integral_abs(self, s: float) -> float:
        cuts = [0.0] + [r for r in self.roots if r < s] + [s]
        total = 0.0
        for a, b in zip(cuts[:-1], cuts[1:]):
            total += abs(self.primitive(b) - self.primitive(a))
        return total


@pytest.mark.parametrize("name", SPECS)
def test_closed_form_agrees_with_adaptive_quadrature(name):
    strategy, T, _ = _strategy(name)
    A = strategy.A
    D = np.vstack([np.eye(strategy.order), law_direction(strategy)[None]])
    for d in D:
        ex = ExactProjection(A, d, T)
        for s in (0.35, 1.0, 2.7, T):
            pts = [r for r in ex.roots if r < s] or None
            ref, err = quad(lambda q: abs(float(ex.g(q))), 0.0, s, points=pts,
                            epsabs=1e-13, epsrel=1e-12, limit=200)
            assert err < 1e-11
            assert ex.integral_abs(s) == pytest.approx(ref, rel=1e-10, abs=1e-12)


@pytest.mark.parametrize("name", SPECS)
def test_envelope_is_above_the_exact_integral(name):
    """Delta_i(s_j) >= by int_0^{s_j} |D_i e^{Aq} e1| dq at every node, with no slack at all."""
    strategy, T, step = _strategy(name)
    enc = Enclosure.build(strategy, T, step)
    by = model_bound_lateral(strategy)
    nodes = np.arange(enc.count + 1) * enc.step
    for i, d in enumerate(enc.directions):
        ex = ExactProjection(strategy.A, d, enc.horizon)
        exact = by * np.array([ex.integral_abs(s) for s in nodes])
        assert np.all(enc.delta[:, i] >= exact), (
            f"direction {i}: envelope below the exact worst case by "
            f"{float(np.max(exact - enc.delta[:, i])):.3g} m")
        # and still tight: the correction adds by * L * eta / 2 per second (millimetres)
        assert np.all(enc.delta[:, i] <= exact + 0.005)


#: per-channel bounds of a multi-channel disturbance xi' = A xi + sum_j e_j w_j, |w_j| <= b_j
#: (disturbance.py: current on channel 1, mismatch on 1 and n, hold on n)
MULTI = {3: (0.1, 0.04, 0.3), 2: (0.1, 0.25)}


@pytest.mark.parametrize("name", SPECS)
def test_multichannel_envelope_is_above_the_exact_integral(name):
    """Delta_i(s_j) >= sum_j b_j int_0^{s_j} |D_i e^{Aq} e_j| dq at every node, zero slack,
    and within a few per cent of it (the worst case is bang-bang on every channel at once)."""
    strategy, T, step = _strategy(name)
    bounds = np.array(MULTI[strategy.order])
    enc = Enclosure.build(strategy, T, step, chain_bound=bounds, rate_direction=True)
    nodes = np.arange(enc.count + 1) * enc.step
    assert enc.directions.shape[0] == strategy.order + 2
    for i, d in enumerate(enc.directions):
        exact = np.zeros(nodes.size)
        for j, b in enumerate(bounds):
            ex = ExactProjection(strategy.A, d, enc.horizon, channel=j)
            exact += b * np.array([ex.integral_abs(s) for s in nodes])
        assert np.all(enc.delta[:, i] >= exact), (
            f"direction {i}: envelope below the exact worst case by "
            f"{float(np.max(exact - enc.delta[:, i])):.3g}")
        # tight: the Lipschitz correction adds a few per cent (it scales with |D_i A e_j|)
        assert np.all(enc.delta[:, i] <= 1.05 * exact + 0.002)


@pytest.mark.parametrize("name", SPECS)
def test_closed_form_of_every_channel_agrees_with_adaptive_quadrature(name):
    strategy, T, _ = _strategy(name)
    d = law_direction(strategy)
    for j in range(1, strategy.order):
        ex = ExactProjection(strategy.A, d, T, channel=j)
        for s in (0.35, 2.7, T):
            pts = [r for r in ex.roots if r < s] or None
            ref, err = quad(lambda q: abs(float(ex.g(q))), 0.0, s, points=pts,
                            epsabs=1e-13, epsrel=1e-12, limit=200)
            assert ex.integral_abs(s) == pytest.approx(ref, rel=1e-10, abs=1e-12)


def test_current_only_bounds_reproduce_the_default_envelope_to_the_bit():
    """Zero mismatch and hold terms add nothing: the default envelope is the current's."""
    strategy, T, step = _strategy("docking")
    default = Enclosure.build(strategy, T, step)
    explicit = Enclosure.build(strategy, T, step,
                               chain_bound=np.array([model_bound_lateral(strategy), 0.0, 0.0]))
    assert np.array_equal(default.delta, explicit.delta)
