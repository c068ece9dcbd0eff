"""Interval arithmetic with derivatives on CasADi graphs: enclosures must contain samples."""

import casadi as ca
import numpy as np
import pytest

from hybridverify.certificates.sx_interval_eval import IntervalFunction


def _functions():
    x = ca.SX.sym("x", 3)
    exprs = {
        "poly": x[0] * x[1] - x[2] ** 2 + 3 * x[0] / (2 + x[1] ** 2),
        "trig": ca.sin(3 * x[0]) * ca.cos(x[1] - x[2]) + ca.tanh(2 * x[2]),
        "nonsmooth": ca.fmin(ca.fmax(4 * x[0] - x[1], -0.3), 0.5) + ca.fabs(x[2]) * x[2],
        "atan2": ca.atan2(ca.sin(x[0]), ca.cos(x[0])) + ca.atan2(x[1], 2 + x[2]),
        "sqrt": ca.sqrt(1 + x[0] ** 2 + x[1] ** 2) - 1 / (3 + x[2]),
    }
    return x, exprs


@pytest.mark.parametrize("name", ["poly", "trig", "nonsmooth", "atan2", "sqrt"])
def test_value_and_gradient_enclosures_contain_samples(name):
    x, exprs = _functions()
    e = exprs[name]
    f = ca.Function("f", [x], [e])
    g = ca.Function("g", [x], [ca.gradient(e, x)])
    fi = IntervalFunction(f)
    rng = np.random.default_rng(7)
    n = 200
    lo = rng.uniform(-1.0, 0.8, (n, 3))
    hi = lo + rng.uniform(0.0, 0.4, (n, 3))
    res = fi(lo, hi)
    pts = lo[:, None, :] + (hi - lo)[:, None, :] * rng.random((n, 50, 3))
    flat = pts.reshape(-1, 3)
    vals = np.asarray(f.map(flat.shape[0])(flat.T)).ravel().reshape(n, 50)
    grads = np.asarray(g.map(flat.shape[0])(flat.T)).T.reshape(n, 50, 3)
    assert np.all(vals >= res.lo[0][:, None]) and np.all(vals <= res.hi[0][:, None])
    assert np.all(grads >= res.glo[0][:, None, :] - 1e-12)
    assert np.all(grads <= res.ghi[0][:, None, :] + 1e-12)


def test_degenerate_boxes_enclose_the_float_value_tightly():
    x, exprs = _functions()
    f = ca.Function("f", [x], [exprs["trig"]])
    pts = np.random.default_rng(1).uniform(-1, 1, (100, 3))
    res = IntervalFunction(f)(pts, pts, gradient=False)
    vals = np.asarray(f.map(100)(pts.T)).ravel()
    assert np.all(res.lo[0] <= vals) and np.all(vals <= res.hi[0])
    assert np.max(res.hi[0] - res.lo[0]) < 1e-13


def test_division_by_an_interval_containing_zero_is_unbounded():
    x = ca.SX.sym("x", 1)
    fi = IntervalFunction(ca.Function("f", [x], [1 / x[0]]))
    res = fi(np.array([[-0.1]]), np.array([[0.1]]))
    assert res.lo[0][0] == -np.inf and res.hi[0][0] == np.inf


def test_unsupported_operation_refused():
    x = ca.SX.sym("x", 1)
    with pytest.raises(NotImplementedError):
        IntervalFunction(ca.Function("f", [x], [ca.exp(x[0])]))


def test_fabs_gradient_is_the_clarke_hull_at_the_kink():
    x = ca.SX.sym("x", 1)
    res = IntervalFunction(ca.Function("f", [x], [ca.fabs(x[0])]))(np.array([[-0.5]]),
                                                                     np.array([[0.5]]))
    glo, ghi = res.glo[0][0, 0], res.ghi[0][0, 0]
    assert glo <= -1.0 and ghi >= 1.0          # contains both one-sided slopes
    assert glo == pytest.approx(-1.0, abs=1e-15) and ghi == pytest.approx(1.0, abs=1e-15)
