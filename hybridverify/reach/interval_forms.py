"""Interval values with interval gradients, for the one-definition formulas of pivot_chain.py.

Syntax:   z = [Box.variable(lo, hi, i, 3) for i, (lo, hi) in enumerate(ranges)]
          out = pivot_terms(BOX_OPS, coeffs, *z); out["Lf3"].value, out["Lf3"].grad[1]
What:     a Box holds an outward-rounded interval (hybridverify.intervals) of a quantity over a
          box of the inputs and, optionally, intervals of its partial derivatives over the
          same box (forward mode: the product rule on intervals).  For every point of the input
          box the exact value lies in ``value`` and, wherever the quantity is differentiable,
          each exact partial derivative lies in ``grad[i]``; the non-smooth |x| gets the hull
          of its one-sided derivatives (sign_hull), so along any segment of the box the
          quantity is Lipschitz with its almost-everywhere derivative in the gradient box.
          That is what the mean-value form f(z) in f(z_c) + grad(Box) (z - z_c) and the time
          derivative d/dt f(z(t)) in grad(Box) . z'(Box) of membership_sway.py need
          (docs/reach.md, "Why inside is sound": the centred form avoids the dependency loss
          of evaluating a function and its linear part separately).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hybridverify import intervals as iv

Interval = tuple  # (lo, hi) arrays


def _const(c, like) -> Interval:
    a = np.full(np.shape(like), float(c))
    return a, a


@dataclass(frozen=True)
class Box:
    """An interval value and (or None: a constant) the intervals of its partial derivatives."""

    value: Interval
    grad: tuple | None = None

    @staticmethod
    def variable(lo, hi, index: int, count: int) -> "Box":
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        one, zero = _const(1.0, lo), _const(0.0, lo)
        return Box((lo, hi), tuple(one if j == index else zero for j in range(count)))

    @staticmethod
    def of(lo, hi) -> "Box":
        return Box((np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)))

    # -- arithmetic ---------------------------------------------------------------------------
    def _lift(self, other) -> "Box":
        return other if isinstance(other, Box) else Box(_const(other, self.value[0]))

    def __add__(self, other) -> "Box":
        if not isinstance(other, Box):
            return Box(iv.add(self.value, _const(other, self.value[0])), self.grad)
        return Box(iv.add(self.value, other.value), _grad_sum(self.grad, other.grad, iv.add))

    __radd__ = __add__

    def __neg__(self) -> "Box":
        return Box(iv.neg(self.value),
                   None if self.grad is None else tuple(iv.neg(g) for g in self.grad))

    def __sub__(self, other) -> "Box":
        return self + (-self._lift(other))

    def __rsub__(self, other) -> "Box":
        return self._lift(other) + (-self)

    def __mul__(self, other) -> "Box":
        if not isinstance(other, Box):
            c = float(other)
            return Box(iv.scale(c, self.value),
                       None if self.grad is None else tuple(iv.scale(c, g) for g in self.grad))
        val = iv.mul(self.value, other.value)
        ga = None if other.grad is None else tuple(iv.mul(self.value, g) for g in other.grad)
        gb = None if self.grad is None else tuple(iv.mul(other.value, g) for g in self.grad)
        return Box(val, _grad_sum(ga, gb, iv.add))

    __rmul__ = __mul__

    def chain(self, value: Interval, slope: Interval) -> "Box":
        """f(self) given f's value and derivative intervals over self's value."""
        return Box(value, None if self.grad is None else tuple(iv.mul(slope, g)
                                                               for g in self.grad))

    def dot(self, rates: tuple) -> Interval:
        """grad . rates: the time derivative of the quantity when its inputs move at rates
        in the given intervals."""
        out = None
        for g, rt in zip(self.grad, rates):
            term = iv.mul(g, rt)
            out = term if out is None else iv.add(out, term)
        return out


def _grad_sum(a, b, add):
    if a is None:
        return b
    if b is None:
        return a
    return tuple(add(x, y) for x, y in zip(a, b))


class _BoxOps:
    """cos, sin, fabs and sq(x) = |x| x on Boxes (the names pivot_chain.pivot_terms calls)."""

    @staticmethod
    def cos(x: Box) -> Box:
        return x.chain(iv.cos(x.value), iv.neg(iv.sin(x.value)))

    @staticmethod
    def sin(x: Box) -> Box:
        return x.chain(iv.sin(x.value), iv.cos(x.value))

    @staticmethod
    def fabs(x: Box) -> Box:
        return x.chain(iv.absolute(x.value), iv.sign_hull(x.value))

    @staticmethod
    def sq(x: Box) -> Box:
        return x.chain(iv.signed_square(x.value), iv.scale(2.0, iv.absolute(x.value)))


BOX_OPS = _BoxOps()
