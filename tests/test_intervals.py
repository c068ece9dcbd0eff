"""The solvers' interval arithmetic (hybridverify/intervals.py) encloses the exact result.

Every operation is tested on random float intervals and on edge cases (signed zeros, subnormals,
huge and tiny magnitudes, overflow, divisors touching 0): for sample points of the input
intervals the exact real result, computed with ``fractions.Fraction`` (rational arithmetic) or,
for the transcendental functions, enclosed by Taylor and Euler series with rigorous remainder
bounds in rationals, must lie inside the returned interval.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")   # inf, NaN corners

from hybridverify import intervals as iv

TINY = 5e-324
EDGES = [0.0, -0.0, TINY, -TINY, 2.2250738585072014e-308, -2.2250738585072014e-308, 1e-300,
         -1e-300, 1e-160, -1e-160, 0.1, -0.1, 1.0, -1.0, 1.0 + 2**-52, 1.0 - 2**-53, 2.0, -2.0,
         3.0, 1e16, 2.0**53 + 2, 1e160, -1e160, 1e300, -1e300, 1.7976931348623157e308,
         -1.7976931348623157e308]


def _random_floats(rng: np.random.Generator, n: int) -> np.ndarray:
    """Floats of every magnitude, some of them edge cases, and some moderate ones."""
    mags = np.exp2(rng.uniform(-1074, 1023, n)) * rng.choice([-1.0, 1.0], n)
    moderate = rng.uniform(-10.0, 10.0, n)
    edges = rng.choice(np.array(EDGES), n)
    pick = rng.integers(0, 3, n)
    return np.where(pick == 0, mags, np.where(pick == 1, moderate, edges))


def _intervals(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    a, b = _random_floats(rng, n), _random_floats(rng, n)
    same = rng.random(n) < 0.15                      # degenerate (point) intervals too
    b = np.where(same, a, b)
    return np.minimum(a, b), np.maximum(a, b)


def _points(lo: float, hi: float, rng: np.random.Generator, k: int = 3) -> list[float]:
    """The two ends and k floats between them (0 too when the interval holds it)."""
    pts = [lo, hi]
    if lo <= 0.0 <= hi:
        pts += [0.0, -0.0]
    for u in rng.random(k):
        x = lo + (hi - lo) * u if np.isfinite(hi - lo) else lo * (1 - u) + hi * u
        if np.isfinite(x):
            pts.append(float(min(max(x, lo), hi)))
    return pts


def _inside(lo: float, hi: float, exact: Fraction) -> bool:
    if math.isnan(lo) or math.isnan(hi):
        return False
    return ((lo == -math.inf or (lo != math.inf and Fraction(lo) <= exact))
            and (hi == math.inf or (hi != -math.inf and exact <= Fraction(hi))))


def _run_binary(op, exact, n=1500, seed=0, skip=None):
    rng = np.random.default_rng(seed)
    alo, ahi = _intervals(rng, n)
    blo, bhi = _intervals(rng, n)
    rlo, rhi = op((alo, ahi), (blo, bhi))
    checked = 0
    for i in range(n):
        for x in _points(alo[i], ahi[i], rng):
            for y in _points(blo[i], bhi[i], rng):
                if skip is not None and skip(x, y):
                    continue
                e = exact(Fraction(x), Fraction(y))
                assert _inside(rlo[i], rhi[i], e), (op.__name__, x, y, rlo[i], rhi[i])
                checked += 1
    assert checked > 10 * n


def _run_unary(op, exact, n=3000, seed=1, lo_hi=None):
    rng = np.random.default_rng(seed)
    alo, ahi = _intervals(rng, n) if lo_hi is None else lo_hi(rng, n)
    rlo, rhi = op((alo, ahi))
    for i in range(n):
        for x in _points(alo[i], ahi[i], rng):
            e = exact(Fraction(x))
            assert _inside(rlo[i], rhi[i], e), (op.__name__, x, rlo[i], rhi[i])


# -- rational operations ------------------------------------------------------------------------

@pytest.mark.parametrize("seed, name, exact", [(0, "add", lambda x, y: x + y),
                                               (1, "sub", lambda x, y: x - y),
                                               (2, "mul", lambda x, y: x * y),
                                               (3, "minimum", min), (4, "maximum", max)])
def test_binary_operation_contains_the_exact_result(seed, name, exact):
    with np.errstate(all="ignore"):
        _run_binary(getattr(iv, name), exact, seed=seed)


def test_division_contains_the_exact_quotient():
    with np.errstate(all="ignore"):
        _run_binary(iv.div, lambda x, y: x / y, skip=lambda x, y: y == 0.0)


def test_division_by_a_positive_divisor_contains_the_exact_quotient():
    with np.errstate(all="ignore"):
        _run_binary(iv.div_pos, lambda x, y: x / y, seed=5, skip=lambda x, y: y == 0.0)
    lo, hi = iv.div_pos((np.array([1.0, 1.0]), np.array([2.0, 2.0])),
                        (np.array([-0.0, -3.0]), np.array([1.0, -1.0])))
    assert list(lo) == [-math.inf] * 2 and list(hi) == [math.inf] * 2


def test_division_by_a_constant_contains_the_exact_quotient():
    with np.errstate(all="ignore"):
        for k, c in enumerate([x for x in EDGES if x != 0.0] + [-1.829, 1.5]):
            _run_unary(lambda a: iv.div_const(a, c), lambda x: x / Fraction(c), n=300, seed=k)
    lo, hi = iv.div_const((np.array([1.0]), np.array([2.0])), -0.0)
    assert lo[0] == -math.inf and hi[0] == math.inf


@pytest.mark.parametrize("b", [(0.0, 1.0), (-0.0, 1.0), (-1.0, 0.0), (-1.0, -0.0), (-TINY, TINY),
                               (0.0, 0.0), (-0.0, 0.0), (-2.0, 3.0)])
def test_division_by_an_interval_touching_zero_is_the_whole_line(b):
    for a in [(1.0, 2.0), (0.0, 0.0), (-1.0, 1.0), (-3.0, -1.0)]:
        lo, hi = iv.div((np.array([a[0]]), np.array([a[1]])), (np.array([b[0]]), np.array([b[1]])))
        assert lo[0] == -math.inf and hi[0] == math.inf


def test_division_by_a_tiny_positive_interval_stays_sound():
    lo, hi = iv.div((np.array([1.0]), np.array([1.0])), (np.array([TINY]), np.array([1e-300])))
    assert Fraction(lo[0]) <= Fraction(1) / Fraction(1e-300) and hi[0] == math.inf


def test_scale_contains_the_exact_product():
    rng = np.random.default_rng(5)
    with np.errstate(all="ignore"):
        for k, c in enumerate([*EDGES, *rng.uniform(-5, 5, 10)]):
            _run_unary(lambda a: iv.scale(c, a), lambda x: Fraction(c) * x, n=300, seed=k)


def test_square_signed_square_negation_and_absolute_value():
    with np.errstate(all="ignore"):
        _run_unary(iv.square, lambda x: x * x)
        _run_unary(iv.signed_square, lambda x: x * abs(x))
        _run_unary(iv.neg, lambda x: -x)
        _run_unary(iv.absolute, abs)


def test_square_of_an_interval_holding_zero_starts_at_zero():
    lo, hi = iv.square((np.array([-0.0, -2.0, -TINY]), np.array([3.0, 0.0, TINY])))
    assert list(lo) == [0.0, 0.0, 0.0] and hi[0] >= 9.0 and hi[1] >= 4.0 and hi[2] > 0.0


def test_products_that_underflow_keep_a_nonzero_width():
    lo, hi = iv.mul((np.array([1e-200]), np.array([1e-200])), (np.array([1e-200]),
                                                               np.array([1e-200])))
    assert lo[0] < 0.0 < hi[0]                   # the exact 1e-400 is not a float


def test_sums_that_overflow_stay_sound():
    big = 1.7976931348623157e308
    lo, hi = iv.add((np.array([big]), np.array([big])), (np.array([big]), np.array([big])))
    assert lo[0] == big and hi[0] == math.inf
    lo, hi = iv.add((np.array([-math.inf]), np.array([1.0])), (np.array([math.inf]),
                                                              np.array([math.inf])))
    assert lo[0] == -math.inf and hi[0] == math.inf     # inf - inf: the whole line, no NaN


def test_magnitude_hull_and_sign_hull_are_exact():
    lo, hi = np.array([-3.0, 1.0, -2.0, -0.0]), np.array([2.0, 4.0, -1.0, 0.0])
    assert list(iv.magnitude((lo, hi))) == [3.0, 4.0, 2.0, 0.0]
    h = iv.hull((lo, hi), (np.array([-1.0, 0.5, 0.0, 1.0]), np.array([5.0, 0.7, 1.0, 2.0])))
    assert list(h[0]) == [-3.0, 0.5, -2.0, -0.0] and list(h[1]) == [5.0, 4.0, 1.0, 2.0]
    s = iv.sign_hull((lo, hi))
    assert list(s[0]) == [-1.0, 1.0, -1.0, -1.0] and list(s[1]) == [1.0, 1.0, -1.0, 1.0]


def test_square_root_contains_the_exact_root():
    rng = np.random.default_rng(3)
    alo, ahi = _intervals(rng, 3000)
    alo, ahi = np.abs(alo), np.abs(ahi)
    alo, ahi = np.minimum(alo, ahi), np.maximum(alo, ahi)
    rlo, rhi = iv.sqrt((alo, ahi))
    for i in range(alo.size):
        for x in _points(alo[i], ahi[i], rng):
            fx = Fraction(x)
            assert rlo[i] >= 0.0 and Fraction(rlo[i]) ** 2 <= fx
            assert rhi[i] == math.inf or Fraction(rhi[i]) ** 2 >= fx
    lo, hi = iv.sqrt((np.array([-1e-300]), np.array([4.0])))
    assert lo[0] == -math.inf and hi[0] == math.inf


# -- transcendental functions: rigorous rational enclosures -------------------------------------

def _sin_cos(x: Fraction) -> tuple[tuple[Fraction, Fraction], tuple[Fraction, Fraction]]:
    """Rational brackets of sin x and cos x (alternating Taylor series, |x| <= 12)."""
    s = c = Fraction(0)
    term_s, term_c, k = x, Fraction(1), 0
    while True:
        s += term_s
        c += term_c
        k += 1
        term_c = -term_c * x * x / ((2 * k - 1) * (2 * k))
        term_s = -term_s * x * x / ((2 * k) * (2 * k + 1))
        # past the largest term the remainder is below the next term in absolute value
        if 2 * k > abs(x) + 2 and abs(term_c) < Fraction(1, 10**30) and (
                abs(term_s) <= abs(x) * Fraction(1, 10**30)):
            rs, rc = abs(term_s), abs(term_c)
            return (s - rs, s + rs), (c - rc, c + rc)


def _exp(z: Fraction) -> tuple[Fraction, Fraction]:
    """Rational bracket of e^z for |z| <= 50."""
    if z < 0:
        lo, hi = _exp(-z)
        return 1 / hi, 1 / lo
    total, term, k = Fraction(0), Fraction(1), 0
    while True:
        total += term
        k += 1
        term = term * z / k
        if k > 2 * z and term < Fraction(1, 10**30):
            return total, total + 2 * term       # tail <= term (1 + 1/2 + 1/4 ...)


def _atan_small(t: Fraction) -> tuple[Fraction, Fraction]:
    """Rational bracket of atan t for 0 <= t <= 1 (Euler's series, ratio <= 1/2)."""
    y = t * t / (1 + t * t)
    term = t / (1 + t * t)
    total, k = Fraction(0), 0
    while True:
        total += term
        k += 1
        term = term * y * (2 * k) / (2 * k + 1)
        if term < Fraction(1, 10**30) * max(t, Fraction(1, 10**300)):
            return total, total + 2 * term


_A5, _A239 = _atan_small(Fraction(1, 5)), _atan_small(Fraction(1, 239))
PI = (16 * _A5[0] - 4 * _A239[1], 16 * _A5[1] - 4 * _A239[0])       # Machin


def _atan(t: Fraction) -> tuple[Fraction, Fraction]:
    if t < 0:
        lo, hi = _atan(-t)
        return -hi, -lo
    if t <= 1:
        return _atan_small(t)
    lo, hi = _atan_small(1 / t)
    return PI[0] / 2 - hi, PI[1] / 2 - lo


def _brackets_inside(lo: float, hi: float, b: tuple[Fraction, Fraction]) -> bool:
    return _inside(lo, hi, b[0]) and _inside(lo, hi, b[1])


def _moderate(limit: float):
    def draw(rng, n):
        a, b = rng.uniform(-limit, limit, n), rng.uniform(-limit, limit, n)
        b = np.where(rng.random(n) < 0.3, a + rng.uniform(0, 1e-6, n), b)
        a = np.where(rng.random(n) < 0.1, rng.choice(np.array([0.0, -0.0, TINY, 1e-300]), n), a)
        return np.minimum(a, b), np.maximum(a, b)
    return draw


@pytest.mark.parametrize("name", ["sin", "cos"])
def test_sine_and_cosine_contain_the_exact_value(name):
    rng = np.random.default_rng(11)
    lo, hi = _moderate(12.0)(rng, 400)
    rlo, rhi = getattr(iv, name)((lo, hi))
    for i in range(lo.size):
        for x in _points(lo[i], hi[i], rng, k=2):
            b = _sin_cos(Fraction(x))[0 if name == "sin" else 1]
            assert _brackets_inside(rlo[i], rhi[i], b), (name, x, rlo[i], rhi[i])


def test_cosine_within_pi_contains_the_exact_value():
    rng = np.random.default_rng(15)
    lo, hi = _moderate(3.3)(rng, 500)
    rlo, rhi = iv.cos_within_pi((lo, hi))
    for i in range(lo.size):
        for x in _points(lo[i], hi[i], rng, k=2):
            b = _sin_cos(Fraction(x))[1]
            assert _brackets_inside(rlo[i], rhi[i], b), (x, rlo[i], rhi[i])
        if max(abs(lo[i]), abs(hi[i])) > math.pi:
            assert rlo[i] == -1.0 and rhi[i] == 1.0


def test_sine_and_cosine_find_interior_extrema_and_handle_huge_arguments():
    lo, hi = np.array([1.5, -0.1, 3.0, 1e300, -np.inf]), np.array([1.6, 0.1, 3.3, 1e300, 0.0])
    s, c = iv.sin((lo, hi)), iv.cos((lo, hi))
    assert s[1][0] == 1.0 and c[1][1] == 1.0 and c[0][2] == -1.0
    for lo_, hi_ in (s, c):
        assert np.all(lo_ >= -1.0) and np.all(hi_ <= 1.0)
        assert lo_[4] == -1.0 and hi_[4] == 1.0


def test_hyperbolic_tangent_contains_the_exact_value():
    rng = np.random.default_rng(12)
    lo, hi = _moderate(20.0)(rng, 400)
    rlo, rhi = iv.tanh((lo, hi))
    for i in range(lo.size):
        for x in _points(lo[i], hi[i], rng, k=2):
            e = _exp(2 * Fraction(x))
            b = (1 - 2 / (e[0] + 1), 1 - 2 / (e[1] + 1))
            assert _brackets_inside(rlo[i], rhi[i], b), (x, rlo[i], rhi[i])
    big = iv.tanh((np.array([25.0, -1e300]), np.array([1e300, -25.0])))
    assert big[0][0] <= 1.0 - 1e-17 and big[1][0] >= 1.0     # tanh(25) > 1 - 1e-21
    assert big[0][1] <= -1.0 and big[1][1] >= -1.0 + 1e-17


def test_arctangent_and_atan2_contain_the_exact_value():
    rng = np.random.default_rng(13)
    lo, hi = _intervals(rng, 800)
    rlo, rhi = iv.atan((lo, hi))
    for i in range(lo.size):
        for x in _points(lo[i], hi[i], rng, k=1):
            assert _brackets_inside(rlo[i], rhi[i], _atan(Fraction(x))), (x, rlo[i], rhi[i])
    ylo, yhi = _moderate(5.0)(rng, 300)
    xlo, xhi = _moderate(5.0)(rng, 300)
    rlo, rhi = iv.atan2((ylo, yhi), (xlo, xhi))
    for i in range(ylo.size):
        for y in _points(ylo[i], yhi[i], rng, k=1):
            for x in _points(xlo[i], xhi[i], rng, k=1):
                if x == 0.0 and y == 0.0:
                    continue
                fy, fx = Fraction(y), Fraction(x)
                if fx > 0:
                    b = _atan(fy / fx)
                elif fy != 0:
                    a = _atan(fx / fy)
                    half = (PI[0] / 2, PI[1] / 2) if fy > 0 else (-PI[1] / 2, -PI[0] / 2)
                    b = (half[0] - a[1], half[1] - a[0])
                else:
                    b = PI if math.copysign(1.0, y) > 0 else (-PI[1], -PI[0])
                assert _brackets_inside(rlo[i], rhi[i], b), (y, x, rlo[i], rhi[i])


def test_arcsine_contains_the_exact_value():
    rng = np.random.default_rng(14)
    lo, hi = _moderate(1.0)(rng, 600)
    rlo, rhi = iv.asin((lo, hi))
    for i in range(lo.size):
        for x in _points(lo[i], hi[i], rng, k=2):
            if abs(x) > 1.0:
                continue
            fx = Fraction(x)
            # asin is the inverse of the increasing sin on [-pi/2, pi/2]: rlo <= asin x iff
            # rlo <= -pi/2 or sin(rlo) <= x, and likewise for the upper end
            assert rlo[i] == -math.inf or Fraction(rlo[i]) <= -PI[1] / 2 or (
                _sin_cos(Fraction(rlo[i]))[0][1] <= fx), (x, rlo[i])
            assert rhi[i] == math.inf or Fraction(rhi[i]) >= PI[1] / 2 or (
                _sin_cos(Fraction(rhi[i]))[0][0] >= fx), (x, rhi[i])
    out = iv.asin((np.array([0.5]), np.array([1.5])))
    assert out[0][0] == -math.inf and out[1][0] == math.inf


# -- the rounding step itself: nextafter, bit for bit ------------------------------------------

STEP_EDGES = [0.0, -0.0, TINY, -TINY, 2 * TINY, -2 * TINY, 2.2250738585072014e-308,
              -2.2250738585072014e-308, 2.225073858507201e-308, -2.225073858507201e-308,
              1e-300, 1.0, -1.0, 2.0, -2.0, 1.0 - 2**-53, 1e308, -1e308,
              1.7976931348623157e308, -1.7976931348623157e308, math.inf, -math.inf]


def _same_bits(x: np.ndarray, y: np.ndarray) -> bool:
    return np.array_equal(np.isnan(x), np.isnan(y)) and np.array_equal(
        x[~np.isnan(x)].view(np.int64), y[~np.isnan(y)].view(np.int64))


@pytest.mark.parametrize("direction", [-1, 1])
def test_rounding_step_is_nextafter_bit_for_bit(direction):
    """_down/_up step the int64 patterns; they must give exactly np.nextafter, sign of zero
    included, on every edge case (alone, mixed with others, in every position) and on random
    bit patterns (all exponents, NaNs with any payload among them)."""
    step = iv._down if direction < 0 else iv._up
    target = direction * math.inf
    big = iv._STEP_MIN_SIZE                       # below it the steps are np.nextafter itself
    edges = np.array(STEP_EDGES)
    tiled = np.tile(edges, big // edges.size + 1)
    for x in [tiled, tiled[::-1], tiled[::3], np.full(big, 0.0), np.full(big, -0.0),
              np.full(big, math.inf), np.full(big, -math.inf), np.full(big, 1e308),
              np.concatenate([[math.nan], np.ones(big)]), edges, np.array([0.0])]:
        assert _same_bits(step(x.copy()), np.nextafter(x, target)), x
    for v in STEP_EDGES:
        x = np.full((3, big), 0.5)
        x[1, 2] = v
        assert _same_bits(step(x.copy()), np.nextafter(x, target)), v
        ref = np.nextafter(x[:, ::2], target)
        assert _same_bits(step(x[:, ::2]), ref), v              # a strided view, in place
    rng = np.random.default_rng(21)
    bits = rng.integers(np.iinfo(np.int64).min, np.iinfo(np.int64).max, 20000, dtype=np.int64,
                        endpoint=True)
    x = bits.view(np.float64)
    assert np.isnan(x).any()
    assert _same_bits(step(x.copy()), np.nextafter(x, target))
    finite = x[np.isfinite(x)].reshape(-1)
    assert _same_bits(step(finite.copy()), np.nextafter(finite, target))
    assert step(2.0) == np.nextafter(2.0, target)                       # scalars
    assert step(np.float64(-0.0)) == np.nextafter(-0.0, target)
    assert step(np.array([])).size == 0


def test_rounding_steps_move_every_bound_outward_by_one_float():
    x = np.tile(np.array(STEP_EDGES), iv._STEP_MIN_SIZE // len(STEP_EDGES) + 1)
    lo, hi = iv._down(x.copy()), iv._up(x.copy())
    finite = np.isfinite(x)
    assert np.all(lo[finite] < x[finite]) and np.all(hi[finite] > x[finite])
    assert np.all(lo[x == math.inf] == 1.7976931348623157e308)
    assert np.all(hi[x == -math.inf] == -1.7976931348623157e308)
    assert np.all(lo[x == -math.inf] == -math.inf) and np.all(hi[x == math.inf] == math.inf)
    assert list(lo[:2]) == [-TINY, -TINY] and list(hi[:2]) == [TINY, TINY]
    assert lo[STEP_EDGES.index(1e308)] == np.nextafter(1e308, 0.0)


def test_operations_do_not_overwrite_their_inputs():
    a = (np.array([-1.5, 0.0, 2.0]), np.array([-0.5, 1.0, 3.0]))
    b = (np.array([0.5, 1.0, 2.0]), np.array([1.5, 2.0, 4.0]))
    keep = [x.copy() for x in (*a, *b)]
    for op in (iv.add, iv.sub, iv.mul, iv.div, iv.div_pos, iv.minimum, iv.hull):
        op(a, b)
    for op in (iv.square, iv.signed_square, iv.magnitude, iv.sqrt, iv.absolute):
        op(b)
        op(a)
    iv.scale(-2.5, a)
    iv.div_const(a, 3.0)
    assert all(np.array_equal(x, y) for x, y in zip((*a, *b), keep))
