"""Interval evaluation, with forward-mode derivatives, of CasADi SX expression graphs.

This is what makes the sliding-condition check (2.69) *sound* over a box rather than on grid
points.  A CasADi ``Function`` built from SX expressions is a straight-line program; we walk
its instructions and evaluate each operation on intervals, carrying alongside each value an
interval enclosure of its gradient with respect to the inputs (forward-mode AD).  Everything is
vectorized over a batch of boxes (cells), so one pass evaluates thousands of cells.

Soundness:

* every SX operation is evaluated through the solvers' one interval arithmetic,
  :mod:`hybridverify.intervals`, whose docstring states the rounding policy case by case
  (elementary arithmetic one ulp outward by ``nextafter``; sin, cos, tanh, atan, sqrt widened
  by four ulps and a tiny absolute amount, resting on the platform libm's accuracy);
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

from hybridverify import intervals as iv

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
            return iv.neg(a), (None if da is None else iv.neg(da))
        if op == ca.OP_TWICE:
            z = (2.0 * a[0], 2.0 * a[1])
            return z, (None if da is None else (2.0 * da[0], 2.0 * da[1]))
        if op == ca.OP_SQ:
            z = iv.square(a)
            if da is None:
                return z, None
            two_a = (2.0 * a[0], 2.0 * a[1])
            return z, iv.mul(col(two_a), da)
        if op == ca.OP_SQRT:
            z = iv.sqrt(a)
            if da is None:
                return z, None
            return z, iv.div(da, col((2.0 * z[0], 2.0 * z[1])))
        if op == ca.OP_SIN:
            z = iv.sin(a)
            return z, (None if da is None else iv.mul(col(iv.cos(a)), da))
        if op == ca.OP_COS:
            z = iv.cos(a)
            return z, (None if da is None else iv.mul(col(iv.neg(iv.sin(a))), da))
        if op == ca.OP_TANH:
            z = iv.tanh(a)
            if da is None:
                return z, None
            one = (np.ones_like(z[0]), np.ones_like(z[0]))
            return z, iv.mul(col(iv.sub(one, iv.square(z))), da)
        if op == ca.OP_ATAN:
            z = iv.atan(a)
            if da is None:
                return z, None
            one = (np.ones_like(a[0]), np.ones_like(a[0]))
            return z, iv.div(da, col(iv.add(one, iv.square(a))))
        if op == ca.OP_FABS:
            z = iv.absolute(a)
            return z, (None if da is None else iv.mul(col(iv.sign_hull(a)), da))
        if op == ca.OP_INV:
            one = (np.ones_like(a[0]), np.ones_like(a[0]))
            z = iv.div(one, a)
            if da is None:
                return z, None
            return z, iv.neg(iv.div(da, col(iv.square(a))))
        raise NotImplementedError(_OP_NAMES.get(op, op))

    def _binary(self, op, a, da, b, db):
        col = self._col
        if op == ca.OP_ADD:
            z = iv.add(a, b)
            return z, _gadd(da, db)
        if op == ca.OP_SUB:
            z = iv.sub(a, b)
            return z, _gadd(da, None if db is None else iv.neg(db))
        if op == ca.OP_MUL:
            z = iv.mul(a, b)
            t1 = None if da is None else iv.mul(da, col(b))
            t2 = None if db is None else iv.mul(col(a), db)
            return z, _gadd(t1, t2)
        if op == ca.OP_DIV:
            z = iv.div(a, b)
            if da is None and db is None:
                return z, None
            num = da
            if db is not None:
                zdb = iv.mul(col(z), db)
                num = iv.neg(zdb) if num is None else iv.sub(num, zdb)
            return z, iv.div(num, col(b))
        if op in (ca.OP_FMIN, ca.OP_FMAX):
            if op == ca.OP_FMIN:
                z = iv.minimum(a, b)
                a_wins, b_wins = a[1] < b[0], b[1] < a[0]
            else:
                z = iv.maximum(a, b)
                a_wins, b_wins = a[0] > b[1], b[0] > a[1]
            if da is None and db is None:
                return z, None
            n, dd = a[0].shape[0], (da if da is not None else db)[0].shape[1]
            zero = (np.zeros((n, dd)), np.zeros((n, dd)))
            ga = zero if da is None else da
            gb = zero if db is None else db
            h = iv.hull(ga, gb)
            aw, bw = a_wins[:, None], b_wins[:, None]
            glo = np.where(aw, ga[0], np.where(bw, gb[0], h[0]))
            ghi = np.where(aw, ga[1], np.where(bw, gb[1], h[1]))
            return z, (glo, ghi)
        if op == ca.OP_ATAN2:
            z = iv.atan2(a, b)   # atan2(y=a, x=b)
            if da is None and db is None:
                return z, None
            den = iv.add(iv.square(a), iv.square(b))
            t1 = None if da is None else iv.mul(col(b), da)
            t2 = None if db is None else iv.mul(col(a), db)
            num = t1 if t2 is None else (iv.neg(t2) if t1 is None else iv.sub(t1, t2))
            return z, iv.div(num, col(den))
        raise NotImplementedError(_OP_NAMES.get(op, op))


def _gadd(a, b):
    if a is None:
        return b
    if b is None:
        return a
    return iv.add(a, b)
