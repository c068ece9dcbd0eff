"""Theorem 6 (5.48): |eps(t)| < w_i(t) during the final approach."""

import numpy as np
import pytest

from hybridverify.certificates.attainability import attainability_margin
from hybridverify.errors import InputError

T = np.linspace(0.0, 10.0, 101)


def test_inside_holds_with_min_margin():
    eps = 0.2 * np.sin(T)
    res = attainability_margin(T, eps, np.full_like(T, 0.5), 0.6 - 0.01 * T)
    assert res.verdict.status == "holds"
    expected = np.min(np.minimum(0.5, 0.6 - 0.01 * T) - np.abs(eps))
    assert res.verdict.margin == pytest.approx(expected)
    assert res.margin.shape == T.shape
    assert res.verdict.details["sampled_only"]


def test_touching_a_boundary_is_violated_with_the_time():
    eps = 0.1 * T
    res = attainability_margin(T, eps, np.full_like(T, 0.55), np.full_like(T, 2.0))
    assert res.verdict.status == "violated"
    assert res.verdict.details["t_min"] == pytest.approx(10.0)
    assert res.verdict.margin < 0


def test_window_limits_the_check():
    eps = 0.1 * T
    res = attainability_margin(T, eps, np.full_like(T, 0.55), np.full_like(T, 2.0),
                               t0=0.0, t_dock=5.0)
    assert res.verdict.status == "holds"
    assert res.t.max() == 5.0


def test_rate_bound_decides_between_samples():
    eps = np.zeros_like(T)
    w = np.full_like(T, 0.01)
    ok = attainability_margin(T, eps, w, w, rate_bound=0.1)          # 0.01 - 0.1 * 0.05 > 0
    assert ok.verdict.status == "holds" and not ok.verdict.details.get("sampled_only")
    assert ok.verdict.margin == pytest.approx(0.01 - 0.1 * 0.05)
    undecided = attainability_margin(T, eps, w, w, rate_bound=1.0)   # 0.01 - 0.05 < 0
    assert undecided.verdict.status == "unknown"


def test_empty_window_is_unknown():
    res = attainability_margin(T, np.zeros_like(T), np.ones_like(T), np.ones_like(T),
                               t0=20.0, t_dock=30.0)
    assert res.verdict.status == "unknown"


@pytest.mark.parametrize("bad", [
    dict(t=[0.0, 1.0], eps=[0.0], w1=[1.0, 1.0], w2=[1.0, 1.0]),
    dict(t=[1.0, 0.0], eps=[0.0, 0.0], w1=[1.0, 1.0], w2=[1.0, 1.0]),
    dict(t=[0.0, 1.0], eps=[0.0, np.nan], w1=[1.0, 1.0], w2=[1.0, 1.0]),
])
def test_bad_series_are_input_errors(bad):
    with pytest.raises(InputError):
        attainability_margin(**bad)
