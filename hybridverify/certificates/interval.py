"""Interval arithmetic with forward-mode derivatives on CasADi SX expression graphs.

This is what makes the sliding-condition check (2.69) *sound* over a box rather than on grid
points.  A CasADi ``Function`` built from SX expressions is a straight-line program; we walk
its instructions and evaluate each operation on intervals, carrying alongside each value an
interval enclosure of its gradient with respect to the inputs (forward-mode AD).  Everything is
vectorized over a batch of boxes (cells), so one pass evaluates thousands of cells.

Soundness:

* every operation returns an interval containing the exact real result for every point of its
  input intervals; elementary arithmetic is rounded outward by one ulp (``nextafter``), the
  transcendental functions (sin, cos, tanh, atan, sqrt) by four ulps and a tiny absolute
  amount, which covers the error of the platform's libm (it is within one or two ulps on the
  functions used here); this rests on that libm accuracy;
* non-smooth operations (``fabs``, ``fmin``, ``fmax``: the saturation and the |u| u terms)
  get derivative enclosures that contain the Clarke generalized gradient (where the branch is
  ambiguous over the box, the hull of both branches), so the mean-value inequality of Lebourg
  g(x) - g(c) in <dg(z), x - c> holds with the computed enclosure;
* division by an interval containing zero, square roots of possibly negative numbers and any
  unsupported operation give infinite or NaN bounds, which callers treat as "not certified".

Only the operations the LAUV model and the control laws use are supported; anything else
raises ``NotImplementedError`` when the function is compiled, never silently.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

_EPS = np.finfo(float).eps
_TINY = 1e-300
_TWO_PI = 2.0 * np.pi


def _down(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, -np.inf)


def _up(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, np.inf)


def _widen(lo: np.ndarray, hi: np.ndarray, ulps: float = 4.0) -> tuple[np.ndarray, np.ndarray]:
    """Widen a libm result by a few ulps (relative) and a tiny absolute amount."""
    return (lo - (np.abs(lo) * ulps * _EPS + _TINY), hi + (np.abs(hi) * ulps * _EPS + _TINY))


def _clean(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NaN bounds mean "anything": replace them by infinities."""
    bad = np.isnan(lo) | np.isnan(hi)
    if np.any(bad):
        lo = np.where(bad, -np.inf, lo)
        hi = np.where(bad, np.inf, hi)
    return lo, hi


# -- interval operations on (lo, hi) pairs of arrays (broadcasting) ----------------------------

Iv = tuple[np.ndarray, np.ndarray]   # an interval (lo, hi), elementwise over arrays

def iadd(a: Iv, b: Iv) -> Iv:
    return _clean(_down(a[0] + b[0]), _up(a[1] + b[1]))


def isub(a: Iv, b: Iv) -> Iv:
    return _clean(_down(a[0] - b[1]), _up(a[1] - b[0]))


def ineg(a: Iv) -> Iv:
    return (-a[1], -a[0])


def imul(a: Iv, b: Iv) -> Iv:
    with np.errstate(invalid="ignore"):
        p1, p2, p3, p4 = a[0] * b[0], a[0] * b[1], a[1] * b[0], a[1] * b[1]
    lo = np.minimum(np.minimum(p1, p2), np.minimum(p3, p4))
    hi = np.maximum(np.maximum(p1, p2), np.maximum(p3, p4))
    return _clean(_down(lo), _up(hi))


def idiv(a: Iv, b: Iv) -> Iv:
    zero = (b[0] <= 0.0) & (b[1] >= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        q1, q2, q3, q4 = a[0] / b[0], a[0] / b[1], a[1] / b[0], a[1] / b[1]
    lo = np.minimum(np.minimum(q1, q2), np.minimum(q3, q4))
    hi = np.maximum(np.maximum(q1, q2), np.maximum(q3, q4))
    lo, hi = _clean(_down(lo), _up(hi))
    return (np.where(zero, -np.inf, lo), np.where(zero, np.inf, hi))


def isq(a: Iv) -> Iv:
    lo2, hi2 = a[0] * a[0], a[1] * a[1]
    pos, neg = a[0] >= 0.0, a[1] <= 0.0
    lo = np.where(pos, lo2, np.where(neg, hi2, 0.0))
    hi = np.where(pos, hi2, np.where(neg, lo2, np.maximum(lo2, hi2)))
    lo = np.where(lo > 0.0, _down(lo), lo)
    return _clean(lo, _up(hi))


def iabs(a: Iv) -> Iv:
    pos, neg = a[0] >= 0.0, a[1] <= 0.0
    lo = np.where(pos, a[0], np.where(neg, -a[1], 0.0))
    hi = np.where(pos, a[1], np.where(neg, -a[0], np.maximum(-a[0], a[1])))
    return (lo, hi)


def isign(a: Iv) -> Iv:
    """Enclosure of d|x|/dx (Clarke): 1, -1 or [-1, 1]."""
    lo = np.where(a[0] > 0.0, 1.0, -1.0)
    hi = np.where(a[1] < 0.0, -1.0, 1.0)
    return (lo, hi)


def imin(a: Iv, b: Iv) -> Iv:
    return (np.minimum(a[0], b[0]), np.minimum(a[1], b[1]))


def imax(a: Iv, b: Iv) -> Iv:
    return (np.maximum(a[0], b[0]), np.maximum(a[1], b[1]))


def isqrt(a: Iv) -> Iv:
    with np.errstate(invalid="ignore"):
        lo, hi = _widen(np.sqrt(a[0]), np.sqrt(a[1]))
    lo = np.maximum(lo, 0.0)
    return _clean(np.where(a[0] < 0.0, np.nan, lo), hi)


def _contains(lo: np.ndarray, hi: np.ndarray, offset: float) -> np.ndarray:
    """Whether [lo, hi] contains a point offset + 2 pi k for some integer k."""
    k = np.ceil((lo - offset) / _TWO_PI)
    return offset + k * _TWO_PI <= hi + 8.0 * _EPS * (np.abs(hi) + 1.0)


def icos(a: Iv) -> Iv:
    ca_, cb = np.cos(a[0]), np.cos(a[1])
    wide = (a[1] - a[0]) >= _TWO_PI
    has_max = wide | _contains(a[0], a[1], 0.0)
    has_min = wide | _contains(a[0], a[1], np.pi)
    lo, hi = _widen(np.minimum(ca_, cb), np.maximum(ca_, cb))
    lo = np.where(has_min, -1.0, lo)
    hi = np.where(has_max, 1.0, hi)
    lo, hi = np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0)
    finite = np.isfinite(a[0]) & np.isfinite(a[1])
    return (np.where(finite, lo, -1.0), np.where(finite, hi, 1.0))


def isin(a: Iv) -> Iv:
    sa, sb = np.sin(a[0]), np.sin(a[1])
    wide = (a[1] - a[0]) >= _TWO_PI
    has_max = wide | _contains(a[0], a[1], 0.5 * np.pi)
    has_min = wide | _contains(a[0], a[1], -0.5 * np.pi)
    lo, hi = _widen(np.minimum(sa, sb), np.maximum(sa, sb))
    lo = np.where(has_min, -1.0, lo)
    hi = np.where(has_max, 1.0, hi)
    lo, hi = np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0)
    finite = np.isfinite(a[0]) & np.isfinite(a[1])
    return (np.where(finite, lo, -1.0), np.where(finite, hi, 1.0))


def itanh(a: Iv) -> Iv:
    lo, hi = _widen(np.tanh(a[0]), np.tanh(a[1]))
    return (np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0))


def iatan(a: Iv) -> Iv:
    lo, hi = _widen(np.arctan(a[0]), np.arctan(a[1]))
    return (np.maximum(lo, -np.pi / 2 - 1e-15), np.minimum(hi, np.pi / 2 + 1e-15))


def iatan2(y: Iv, x: Iv) -> Iv:
    """atan2(y, x) over boxes that avoid the branch cut (x <= 0, y = 0); else [-pi, pi]."""
    right = x[0] > 0.0
    up = y[0] > 0.0
    down = y[1] < 0.0
    r = iatan(idiv(y, x))                              # x > 0: atan(y/x)
    q = iatan(idiv(x, y))                              # y != 0: +-pi/2 - atan(x/y)
    half = np.pi / 2
    up_lo, up_hi = _widen(half - q[1], half - q[0], 2.0)
    dn_lo, dn_hi = _widen(-half - q[1], -half - q[0], 2.0)
    lo = np.where(right, r[0], np.where(up, up_lo, np.where(down, dn_lo, -np.pi - 1e-15)))
    hi = np.where(right, r[1], np.where(up, up_hi, np.where(down, dn_hi, np.pi + 1e-15)))
    return _clean(lo, hi)


def hull(a: Iv, b: Iv) -> Iv:
    return (np.minimum(a[0], b[0]), np.maximum(a[1], b[1]))


# -- the evaluator ----------------------------------------------------------------------------

_UNARY = {ca.OP_NEG, ca.OP_SQ, ca.OP_SQRT, ca.OP_SIN, ca.OP_COS, ca.OP_TANH, ca.OP_FABS,
          ca.OP_INV, ca.OP_TWICE, ca.OP_ATAN, ca.OP_ASSIGN}
_BINARY = {ca.OP_ADD, ca.OP_SUB, ca.OP_MUL, ca.OP_DIV, ca.OP_FMIN, ca.OP_FMAX, ca.OP_ATAN2}
_SUPPORTED = _UNARY | _BINARY | {ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT}
_OP_NAMES = {getattr(ca, n): n for n in dir(ca) if n.startswith("OP_")}


@dataclass
class IntervalResult:
    """Enclosures of each output over each box: values ``(lo, hi)`` of shape (N,), gradients
    ``(glo, ghi)`` of shape (N, d) (zeros when an output does not depend on the inputs)."""

    lo: list[np.ndarray]
    hi: list[np.ndarray]
    glo: list[np.ndarray]
    ghi: list[np.ndarray]

    def gradient_bound(self, output: int) -> np.ndarray:
        """max |d output / d x_i| over each box, shape (N, d)."""
        return np.maximum(np.abs(self.glo[output]), np.abs(self.ghi[output]))


class IntervalFunction:
    """Interval evaluation (values and gradients) of a CasADi SX function of one vector input.

    ``f`` must take a single dense column input of length d and return scalar outputs.
    """

    def __init__(self, f: ca.Function) -> None:
        if f.n_in() != 1 or f.size2_in(0) != 1:
            raise ValueError("IntervalFunction needs a function of one column vector")
        if not f.is_a("SXFunction"):
            raise ValueError("IntervalFunction needs an SX function")
        for i in range(f.n_out()):
            if f.numel_out(i) != 1:
                raise ValueError("IntervalFunction outputs must be scalars")
        self.function = f
        self.dim = int(f.size1_in(0))
        self.n_out = int(f.n_out())
        self.work = int(f.sz_w())
        prog = []
        for k in range(f.n_instructions()):
            op = f.instruction_id(k)
            if op not in _SUPPORTED:
                raise NotImplementedError(
                    f"interval arithmetic does not support {_OP_NAMES.get(op, op)}")
            const = f.instruction_constant(k) if op == ca.OP_CONST else None
            prog.append((op, tuple(f.instruction_input(k)), tuple(f.instruction_output(k)),
                         const))
        self.program = prog

    def __call__(self, lo: np.ndarray, hi: np.ndarray, *, gradient: bool = True
                 ) -> IntervalResult:
        """Enclosures over the boxes [lo[j], hi[j]] (arrays of shape (N, d))."""
        lo = np.atleast_2d(np.asarray(lo, dtype=float))
        hi = np.atleast_2d(np.asarray(hi, dtype=float))
        n, d = lo.shape
        if d != self.dim or hi.shape != lo.shape:
            raise ValueError(f"expected boxes of dimension {self.dim}")
        if np.any(hi < lo):
            raise ValueError("box upper bound below lower bound")
        eye = np.eye(d)
        w: list = [None] * self.work     # value intervals
        g: list = [None] * self.work     # gradient intervals or None (= zero)
        out_lo = [np.zeros(n)] * self.n_out
        out_hi = [np.zeros(n)] * self.n_out
        out_glo = [np.zeros((n, d))] * self.n_out
        out_ghi = [np.zeros((n, d))] * self.n_out
        for op, ins, outs, const in self.program:
            if op == ca.OP_CONST:
                c = np.full(n, const)
                w[outs[0]] = (c, c)
                g[outs[0]] = None
            elif op == ca.OP_INPUT:
                j = ins[1]
                w[outs[0]] = (lo[:, j], hi[:, j])
                if gradient:
                    e = np.broadcast_to(eye[j], (n, d))
                    g[outs[0]] = (e, e)
            elif op == ca.OP_OUTPUT:
                o = outs[0]
                out_lo[o], out_hi[o] = w[ins[0]]
                if gradient and g[ins[0]] is not None:
                    out_glo[o], out_ghi[o] = g[ins[0]]
            elif op in _UNARY:
                a, da = w[ins[0]], g[ins[0]]
                w[outs[0]], g[outs[0]] = self._unary(op, a, da if gradient else None)
            else:
                a, da = w[ins[0]], g[ins[0]]
                b, db = w[ins[1]], g[ins[1]]
                if not gradient:
                    da = db = None
                w[outs[0]], g[outs[0]] = self._binary(op, a, da, b, db)
        return IntervalResult(out_lo, out_hi, out_glo, out_ghi)

    @staticmethod
    def _col(a):
        return (a[0][:, None], a[1][:, None])

    def _unary(self, op, a, da):
        col = self._col
        if op == ca.OP_ASSIGN:
            return a, da
        if op == ca.OP_NEG:
            return ineg(a), (None if da is None else ineg(da))
        if op == ca.OP_TWICE:
            z = (2.0 * a[0], 2.0 * a[1])
            return z, (None if da is None else (2.0 * da[0], 2.0 * da[1]))
        if op == ca.OP_SQ:
            z = isq(a)
            if da is None:
                return z, None
            two_a = (2.0 * a[0], 2.0 * a[1])
            return z, imul(col(two_a), da)
        if op == ca.OP_SQRT:
            z = isqrt(a)
            if da is None:
                return z, None
            return z, idiv(da, col((2.0 * z[0], 2.0 * z[1])))
        if op == ca.OP_SIN:
            z = isin(a)
            return z, (None if da is None else imul(col(icos(a)), da))
        if op == ca.OP_COS:
            z = icos(a)
            return z, (None if da is None else imul(col(ineg(isin(a))), da))
        if op == ca.OP_TANH:
            z = itanh(a)
            if da is None:
                return z, None
            one = (np.ones_like(z[0]), np.ones_like(z[0]))
            return z, imul(col(isub(one, isq(z))), da)
        if op == ca.OP_ATAN:
            z = iatan(a)
            if da is None:
                return z, None
            one = (np.ones_like(a[0]), np.ones_like(a[0]))
            return z, idiv(da, col(iadd(one, isq(a))))
        if op == ca.OP_FABS:
            z = iabs(a)
            return z, (None if da is None else imul(col(isign(a)), da))
        if op == ca.OP_INV:
            one = (np.ones_like(a[0]), np.ones_like(a[0]))
            z = idiv(one, a)
            if da is None:
                return z, None
            return z, ineg(idiv(da, col(isq(a))))
        raise NotImplementedError(_OP_NAMES.get(op, op))

    def _binary(self, op, a, da, b, db):
        col = self._col
        if op == ca.OP_ADD:
            z = iadd(a, b)
            return z, _gadd(da, db)
        if op == ca.OP_SUB:
            z = isub(a, b)
            return z, _gadd(da, None if db is None else ineg(db))
        if op == ca.OP_MUL:
            z = imul(a, b)
            t1 = None if da is None else imul(da, col(b))
            t2 = None if db is None else imul(col(a), db)
            return z, _gadd(t1, t2)
        if op == ca.OP_DIV:
            z = idiv(a, b)
            if da is None and db is None:
                return z, None
            num = da
            if db is not None:
                zdb = imul(col(z), db)
                num = ineg(zdb) if num is None else isub(num, zdb)
            return z, idiv(num, col(b))
        if op in (ca.OP_FMIN, ca.OP_FMAX):
            if op == ca.OP_FMIN:
                z = imin(a, b)
                a_wins, b_wins = a[1] < b[0], b[1] < a[0]
            else:
                z = imax(a, b)
                a_wins, b_wins = a[0] > b[1], b[0] > a[1]
            if da is None and db is None:
                return z, None
            n, dd = a[0].shape[0], (da if da is not None else db)[0].shape[1]
            zero = (np.zeros((n, dd)), np.zeros((n, dd)))
            ga = zero if da is None else da
            gb = zero if db is None else db
            h = hull(ga, gb)
            aw, bw = a_wins[:, None], b_wins[:, None]
            glo = np.where(aw, ga[0], np.where(bw, gb[0], h[0]))
            ghi = np.where(aw, ga[1], np.where(bw, gb[1], h[1]))
            return z, (glo, ghi)
        if op == ca.OP_ATAN2:
            z = iatan2(a, b)   # atan2(y=a, x=b)
            if da is None and db is None:
                return z, None
            den = iadd(isq(a), isq(b))
            t1 = None if da is None else imul(col(b), da)
            t2 = None if db is None else imul(col(a), db)
            num = t1 if t2 is None else (ineg(t2) if t1 is None else isub(t1, t2))
            return z, idiv(num, col(den))
        raise NotImplementedError(_OP_NAMES.get(op, op))


def _gadd(a, b):
    if a is None:
        return b
    if b is None:
        return a
    return iadd(a, b)
