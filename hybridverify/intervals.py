"""The one interval arithmetic of the solvers: outward-rounded bounds on numpy arrays.

An interval is a pair ``(lo, hi)`` of float64 arrays (or scalars) that broadcast together,
lo <= hi elementwise; every operation takes and returns such pairs and is vectorized over the
arrays.  Used by the reach layer's membership certifier (``reach/membership.py``, the interval
boxes of docs/reach.md step 3) and by the certificates layer's interval evaluation of CasADi SX
graphs (``certificates/sx_interval_eval.py``, the gradient enclosures of docs/certificates.md).
The trusted checker (``certificates/checker``) keeps its own interval code on purpose: it is
part of the trusted core and shares nothing with the solvers.

Contract: for every real point of the input intervals (bounds without NaN) the exact real
result of the operation lies in the returned interval.  NaN never comes out as a bound: where a
corner computation is undefined (inf - inf, 0 * inf, inf / inf) the result is the whole line
[-inf, inf] (``_clean``), which callers treat as "not certified"; operations that cannot make a
NaN from NaN-free bounds skip that check.

Rounding policy (IEEE 754 float64, round to nearest, the numpy default):

* *Exact operations, no rounding*: ``neg``, ``absolute``, ``magnitude``, ``minimum``,
  ``maximum``, ``hull``, ``sign_hull``, and doubling (``2 * x``) in callers.  They only select,
  negate or scale by a power of two, which is exact in binary floating point (an overflow to
  +-inf stays a valid bound).
* *Elementary arithmetic, one ulp outward*: ``add``, ``sub``, ``mul``, ``scale``, ``div``,
  ``div_pos``, ``div_const``, ``square``, ``signed_square``.  A correctly rounded result fl(x)
  is within half an ulp of the exact x, so nextafter(fl(x), -inf) <= x <= nextafter(fl(x),
  +inf).  This also holds at a power of two (the spacing below is half the spacing above, and
  x rounded up to 2^k lies within half the lower spacing), in the subnormal range (the
  spacing is the smallest subnormal, nextafter steps by exactly that; a product that
  underflows to +-0 becomes [-5e-324, 5e-324] around the true tiny value) and on overflow (a
  bound that rounds to +inf is moved to the largest float, still below the exact value, or
  stays +inf on the other side).
  Signed zeros need no case: -0.0 == 0.0 in every comparison and nextafter(+-0, +-inf) steps
  to the smallest subnormal of that sign.  For ``mul`` and ``div`` the extremes of the exact
  image are at corners (bilinear, or monotone in each argument when the divisor keeps its
  sign); the minimum of the rounded corners, rounded down once more, is below every exact
  corner because rounding to nearest and nextafter are both monotone.
* *Rounding by bit steps* (``_step``, for the speed of the reach batch query): the one-ulp
  steps above are np.nextafter bit for bit, computed on the int64 patterns of the float64
  array in the buffer of the freshly computed result.  IEEE 754 orders the patterns of the
  non-negative floats (+0, subnormals, normals, +inf) like the floats and makes consecutive
  patterns consecutive floats; with the sign bit set the pattern grows with |x|.  So the
  neighbour towards -inf is pattern - 1 where the sign bit is clear and pattern + 1 where it
  is set (towards +inf the other way), except in four cases, each of which steps onto a NaN
  pattern and is set from a table after one NaN test: +0 down (-> -2^-1074), -inf down
  (stays), -0 up (-> +2^-1074), +inf up (stays).  NaN inputs, scalars and arrays of fewer
  than 1024 elements go to np.nextafter.  Being the same floats, the steps change no result
  (the certificates re-issue byte-identically).  The widening x -+ (|x| 2^-52 + 2^-1074) was
  measured and not adopted: it is sound (|x| 2^-52 + 2^-1074, rounded to nearest, is at least
  the spacing of the floats on either side of every finite x, so the result lies at or
  beyond nextafter), but it is not the same floats (the certificate bytes would change) and
  it takes more array passes than the bit steps.
* *Division by an interval that holds 0* (lo <= 0 <= hi, either zero signed): the quotient is
  unbounded, the result is [-inf, inf] (also when the numerator is [0, 0]: still sound).
  ``div_pos`` is the fast form for a divisor known to be positive (two divisions, not four);
  where it is not (lo <= 0) it too returns [-inf, inf].  ``div_const`` divides by a float
  constant c as given (c = 0: [-inf, inf]).
* *Square*: the image of [lo, hi] is [0, max] when it holds 0, else between the squared ends;
  the lower end is rounded down only when positive (0 is exact and already a lower bound of a
  square); the upper end is rounded up.  ``signed_square`` x|x| is increasing, so its image is
  [lo|lo|, hi|hi|], each rounded outward.  Integer powers beyond 2 are not offered (the models
  write them as products).
* *Correctly rounded square root*: IEEE 754 requires np.sqrt to be correctly rounded; the
  result is still widened like the libm functions below (harmless and uniform), the lower end
  is clipped at 0, and a possibly negative argument (lo < 0) gives [-inf, inf].
* *libm functions* ``sin``, ``cos``, ``cos_within_pi``, ``tanh``, ``atan``, ``asin``: numpy
  calls the platform's libm, which is not correctly rounded but within one or two ulps on these
  functions (glibc); each computed end is widened by 4 ulps relative plus 1e-300 absolute
  (``_widen``), and this is the one assumption of the module beyond IEEE 754.  Monotone
  functions (tanh, atan, asin) are evaluated at the ends.  For sin and cos, an interior
  extremum (a point pi/2 + 2 pi k, 0 + 2 pi k, ...) found in the interval sets the bound to
  +-1 exactly; the test for it has a tolerance of 8 eps (|hi| + 1) that covers the rounding of
  k 2 pi, so an extremum is never missed (at worst one is assumed that lies just outside, which
  only widens).  ``cos_within_pi`` uses instead that cos is even and decreasing on [0, pi], for
  intervals inside [-pi, pi] (the float np.pi is below pi), and gives [-1, 1] for any other;
  its ends may pass +-1 by the widening (still sound).  The others are clipped to the range of
  the function ([-1, 1], [-pi/2, pi/2] plus 1e-15); non-finite arguments give the whole range.
* ``atan2(y, x)``: built from ``atan`` of an outward quotient on the three half planes that
  avoid the branch cut (x > 0, y > 0, y < 0), the constant pi/2 shifted by a further 2 ulps;
  boxes that touch the cut (x <= 0 with y holding 0) get [-pi, pi] widened by 1e-15.
* ``exp`` is not offered (nothing uses it); a new function needs its own case here.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

Interval = tuple[np.ndarray, np.ndarray]   # (lo, hi), elementwise over broadcasting arrays

_EPS = np.finfo(float).eps
_TINY = 1e-300
_SMALLEST = 5e-324                 # 2^-1074, the smallest subnormal
_STEP_MIN_SIZE = 1024              # bit steps from this many elements on (measured crossover)
_TWO_PI = 2.0 * np.pi
_HALF_PI = np.pi / 2


def _step(x: np.ndarray, direction: int) -> np.ndarray:
    """nextafter(x, direction * inf) elementwise, bit for bit, written into x and returned.

    x must be a temporary the caller owns (every caller passes a freshly computed result): its
    buffer is reused, which spares a large new array per rounding.  A float64 array's int64
    patterns step by one towards -inf (down) as i - 1 where the sign bit is clear, i + 1 where
    it is set, and the other way up (module docstring, "Rounding by bit steps").  The inputs
    where that step is not the neighbour are few: +0 and -inf down, -0 and +inf up; they step
    onto NaN patterns, so one NaN test of the result finds them and they are set from the
    table below.  A NaN input, a scalar or a small array (below ``_STEP_MIN_SIZE`` elements,
    where the few extra calls cost more than they save) goes to np.nextafter instead."""
    if not (isinstance(x, np.ndarray) and x.size >= _STEP_MIN_SIZE and x.dtype == np.float64
            and x.flags.writeable) or math.isnan(x.max()):
        return np.nextafter(x, direction * np.inf)
    i = x.view(np.int64)
    step = (i < 0).view(np.int8)                       # 1 where the sign bit is set, else 0
    np.left_shift(step, 1, out=step)
    if direction < 0:
        np.subtract(step, 1, out=step)                 # down: -1, or +1 where the sign is set
    else:
        np.subtract(1, step, out=step)                 # up: +1, or -1 where the sign is set
    np.add(i, step, out=i)
    if math.isnan(x.max()):                            # an input among +-0, +-inf stepped off
        bad = np.isnan(x)
        if direction < 0:    # +0 -> -1 (all bits): -min subnormal; -inf -> -inf
            x[bad] = np.where(i[bad] == -1, -_SMALLEST, -np.inf)
        else:                # -0 -> wraps to the largest pattern: +min subnormal; +inf -> +inf
            x[bad] = np.where(i[bad] == np.iinfo(np.int64).max, _SMALLEST, np.inf)
    return x


def _down(x: np.ndarray) -> np.ndarray:
    """nextafter(x, -inf); overwrites x (a temporary of the caller)."""
    return _step(x, -1)


def _up(x: np.ndarray) -> np.ndarray:
    """nextafter(x, +inf); overwrites x (a temporary of the caller)."""
    return _step(x, 1)


def _widen(lo: np.ndarray, hi: np.ndarray, ulps: float = 4.0) -> Interval:
    """Widen a libm result by a few ulps (relative) and a tiny absolute amount.

    ulps and eps are powers of two, so |x| (ulps eps) is the same float as (|x| ulps) eps
    whenever |x| ulps does not overflow, which no result widened here comes near."""
    k = ulps * _EPS
    return (_widened(lo, k, -1), _widened(hi, k, 1))


def _widened(x: np.ndarray, k: float, direction: int) -> np.ndarray:
    """x -+ (|x| k + 1e-300) in one new buffer: the same floats as the plain expression."""
    w = np.abs(x)
    if not (isinstance(w, np.ndarray) and w.ndim and w.shape == np.shape(x)):
        w = w * k + _TINY
        return x - w if direction < 0 else x + w
    np.multiply(w, k, out=w)
    np.add(w, _TINY, out=w)
    return np.subtract(x, w, out=w) if direction < 0 else np.add(x, w, out=w)


def _clean(lo: np.ndarray, hi: np.ndarray) -> Interval:
    """NaN bounds mean "anything": replace them by infinities."""
    try:   # fast path for arrays: a max is NaN exactly when some element is (NaN propagates)
        if not (math.isnan(lo.max()) or math.isnan(hi.max())):
            return lo, hi
    except (AttributeError, ValueError):   # a Python float, or an empty array
        pass
    bad = np.isnan(lo) | np.isnan(hi)
    if np.any(bad):
        lo = np.where(bad, -np.inf, lo)
        hi = np.where(bad, np.inf, hi)
    return lo, hi


# -- exact operations --------------------------------------------------------------------------

def neg(a: Interval) -> Interval:
    """-[a] (exact)."""
    return (-a[1], -a[0])


def absolute(a: Interval) -> Interval:
    """|[a]| (exact)."""
    pos, negative = a[0] >= 0.0, a[1] <= 0.0
    lo = np.where(pos, a[0], np.where(negative, -a[1], 0.0))
    hi = np.where(pos, a[1], np.where(negative, -a[0], np.maximum(-a[0], a[1])))
    return (lo, hi)


def magnitude(a: Interval) -> np.ndarray:
    """max |x| over [a] (exact; an array, not an interval)."""
    m = np.abs(a[0])
    if isinstance(m, np.ndarray) and m.shape == np.shape(a[1]):
        return np.maximum(m, np.abs(a[1]), out=m)
    return np.maximum(m, np.abs(a[1]))


def sign_hull(a: Interval) -> Interval:
    """Enclosure of d|x|/dx over [a] (the Clarke gradient): 1, -1 or [-1, 1] (exact)."""
    lo = np.where(a[0] > 0.0, 1.0, -1.0)
    hi = np.where(a[1] < 0.0, -1.0, 1.0)
    return (lo, hi)


def minimum(a: Interval, b: Interval) -> Interval:
    """min([a], [b]) (exact)."""
    return (np.minimum(a[0], b[0]), np.minimum(a[1], b[1]))


def maximum(a: Interval, b: Interval) -> Interval:
    """max([a], [b]) (exact)."""
    return (np.maximum(a[0], b[0]), np.maximum(a[1], b[1]))


def hull(a: Interval, b: Interval) -> Interval:
    """The smallest interval holding [a] and [b] (exact)."""
    return (np.minimum(a[0], b[0]), np.maximum(a[1], b[1]))


# -- elementary arithmetic, one ulp outward ----------------------------------------------------

def add(a: Interval, b: Interval) -> Interval:
    """[a] + [b]."""
    return _clean(_down(a[0] + b[0]), _up(a[1] + b[1]))


def sub(a: Interval, b: Interval) -> Interval:
    """[a] - [b]."""
    return _clean(_down(a[0] - b[1]), _up(a[1] - b[0]))


def mul(a: Interval, b: Interval) -> Interval:
    """[a] [b] (the four corner products)."""
    with np.errstate(invalid="ignore"):
        p1, p2, p3, p4 = a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]
    if isinstance(p1, np.ndarray) and p1.shape == p2.shape == p3.shape == p4.shape:
        # in the corner buffers; the order of min and max only picks the sign of a zero,
        # which the rounding step erases (nextafter(+-0) is the same float)
        lo = np.minimum(p1, p2)
        np.minimum(lo, p3, out=lo)
        np.minimum(lo, p4, out=lo)
        hi = np.maximum(np.maximum(p1, p2, out=p1), np.maximum(p3, p4, out=p3), out=p1)
    else:
        lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
        hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return _clean(_down(lo), _up(hi))


def scale(c: float, a: Interval) -> Interval:
    """c [a] for a float constant c (exact as given)."""
    lo, hi = (c * a[0], c * a[1]) if c >= 0 else (c * a[1], c * a[0])
    if c == 0 or not math.isfinite(c):        # 0 * inf, inf * 0: NaN corners
        return _clean(_down(lo), _up(hi))
    return _down(lo), _up(hi)


def div(a: Interval, b: Interval) -> Interval:
    """[a] / [b]; [-inf, inf] where [b] holds 0."""
    zero = (b[0] <= 0.0) & (b[1] >= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        q1, q2, q3, q4 = a[0] / b[0], a[0] / b[1], a[1] / b[0], a[1] / b[1]
    lo = np.minimum(np.minimum(q1, q2), np.minimum(q3, q4))
    hi = np.maximum(np.maximum(q1, q2), np.maximum(q3, q4))
    lo, hi = _clean(_down(lo), _up(hi))
    return (np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi))


def div_pos(a: Interval, b: Interval) -> Interval:
    """[a] / [b] for a divisor that should be positive; [-inf, inf] where lo(b) <= 0.

    The quotient is increasing in a and monotone in b with the sign of a, so each end needs one
    division: lo = a0 / (b1 if a0 >= 0 else b0), hi = a1 / (b0 if a1 >= 0 else b1)."""
    lo = _divide_into(a[0], np.where(a[0] >= 0.0, b[1], b[0]))   # zero divisor: only b0 <= 0
    hi = _divide_into(a[1], np.where(a[1] >= 0.0, b[0], b[1]))
    lo, hi = _clean(_down(lo), _up(hi))
    if np.size(b[0]) and np.min(b[0]) > 0.0:          # the usual case: no mask needed
        return lo, hi
    pos = b[0] > 0.0
    return (np.where(pos, lo, -np.inf), np.where(pos, hi, np.inf))


def _divide_into(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """num / den, written into den (a temporary of the caller) when the shapes allow."""
    if isinstance(den, np.ndarray) and den.dtype == np.float64 and den.shape == np.shape(num):
        return np.divide(num, den, out=den)
    return num / den


def div_const(a: Interval, c: float) -> Interval:
    """[a] / c for a finite float constant c (exact as given); [-inf, inf] for c = 0."""
    if c == 0 or not math.isfinite(c):
        return (np.full(np.shape(a[0]), -np.inf), np.full(np.shape(a[0]), np.inf))
    lo, hi = (a[0] / c, a[1] / c) if c > 0 else (a[1] / c, a[0] / c)
    return _down(lo), _up(hi)                 # no NaN: finite c != 0


def square(a: Interval) -> Interval:
    """[a]^2."""
    least = np.maximum(np.maximum(a[0], -a[1]), 0.0)     # min |x| over [a] (0 if it holds 0)
    most = np.maximum(-a[0], a[1])                        # max |x| over [a]
    lo, hi = least * least, most * most                   # (-x)^2 is the same float as x^2
    positive = lo > 0.0
    lo = np.where(positive, _down(lo), 0.0) if not np.all(positive) else _down(lo)
    return _clean(lo, _up(hi))


def signed_square(a: Interval) -> Interval:
    """[a] |[a]| (increasing, so the image of the ends; never NaN)."""
    return _down(a[0] * np.abs(a[0])), _up(a[1] * np.abs(a[1]))


# -- square root and libm functions, widened ---------------------------------------------------

def sqrt(a: Interval) -> Interval:
    """sqrt([a]); [-inf, inf] where [a] may be negative."""
    with np.errstate(invalid="ignore"):
        lo, hi = _widen(np.sqrt(a[0]), np.sqrt(a[1]))
    lo = np.maximum(lo, 0.0)
    return _clean(np.where(a[0] < 0.0, np.nan, lo), hi)


def _contains(lo: np.ndarray, hi: np.ndarray, offset: float) -> np.ndarray:
    """Whether [lo, hi] contains a point offset + 2 pi k for some integer k."""
    k = np.ceil((lo - offset) / _TWO_PI)
    return offset + k * _TWO_PI <= hi + 8.0 * _EPS * (np.abs(hi) + 1.0)


def _periodic(fn: Callable[[np.ndarray], np.ndarray], a: Interval, max_at: float, min_at: float) -> Interval:
    """fn([a]) for a 2 pi-periodic fn with range [-1, 1], its maxima at max_at + 2 pi k and its
    minima at min_at + 2 pi k: the end values, widened, or +-1 where [a] holds an extremum."""
    fa, fb = fn(a[0]), fn(a[1])
    wide = (a[1] - a[0]) >= _TWO_PI
    has_max = wide | _contains(a[0], a[1], max_at)
    has_min = wide | _contains(a[0], a[1], min_at)
    lo, hi = _widen(np.minimum(fa, fb), np.maximum(fa, fb))
    lo = np.where(has_min, -1.0, lo)
    hi = np.where(has_max, 1.0, hi)
    lo, hi = np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0)
    finite = np.isfinite(a[0]) & np.isfinite(a[1])
    return (np.where(finite, lo, -1.0), np.where(finite, hi, 1.0))


def cos(a: Interval) -> Interval:
    """cos([a])."""
    return _periodic(np.cos, a, 0.0, np.pi)


def cos_within_pi(a: Interval) -> Interval:
    """cos([a]) for [a] inside [-pi, pi] (even, decreasing in |x| there); [-1, 1] elsewhere.

    The fast form of ``cos`` for headings: [cos max|x|, cos min|x|] (min |x| = 0 when [a]
    holds 0), widened.  The float np.pi is below pi, so |x| <= np.pi is inside the range."""
    amax = np.maximum(-a[0], a[1])                        # max |x| and min |x| over [a]
    amin = np.maximum(np.maximum(a[0], -a[1]), 0.0)
    lo, hi = _widen(np.cos(amax), np.cos(amin))         # may pass +-1 by 4 ulps: still sound
    if np.size(amax) and np.max(amax) <= np.pi:         # the usual case: all inside
        return lo, hi
    inside = amax <= np.pi
    return (np.where(inside, lo, -1.0), np.where(inside, hi, 1.0))


def sin(a: Interval) -> Interval:
    """sin([a])."""
    return _periodic(np.sin, a, 0.5 * np.pi, -0.5 * np.pi)


def tanh(a: Interval) -> Interval:
    """tanh([a]) (increasing)."""
    lo, hi = _widen(np.tanh(a[0]), np.tanh(a[1]))
    return (np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0))


def atan(a: Interval) -> Interval:
    """atan([a]) (increasing)."""
    lo, hi = _widen(np.arctan(a[0]), np.arctan(a[1]))
    return (np.maximum(lo, -_HALF_PI - 1e-15), np.minimum(hi, _HALF_PI + 1e-15))


def asin(a: Interval) -> Interval:
    """asin([a]) (increasing) for [a] inside [-1, 1]; [-inf, inf] where it leaves [-1, 1]."""
    with np.errstate(invalid="ignore"):
        lo, hi = _widen(np.arcsin(a[0]), np.arcsin(a[1]))
    return _clean(np.maximum(lo, -_HALF_PI - 1e-15), np.minimum(hi, _HALF_PI + 1e-15))


def atan2(y: Interval, x: Interval) -> Interval:
    """atan2(y, x) over boxes that avoid the branch cut (x <= 0, y = 0); else [-pi, pi]."""
    right = x[0] > 0.0
    up = y[0] > 0.0
    down = y[1] < 0.0
    r = atan(div(y, x))                               # x > 0: atan(y/x)
    q = atan(div(x, y))                               # y != 0: +-pi/2 - atan(x/y)
    up_lo, up_hi = _widen(_HALF_PI - q[1], _HALF_PI - q[0], 2.0)
    dn_lo, dn_hi = _widen(-_HALF_PI - q[1], -_HALF_PI - q[0], 2.0)
    lo = np.where(right, r[0], np.where(up, up_lo, np.where(down, dn_lo, -np.pi - 1e-15)))
    hi = np.where(right, r[1], np.where(up, up_hi, np.where(down, dn_hi, np.pi + 1e-15)))
    return _clean(lo, hi)
