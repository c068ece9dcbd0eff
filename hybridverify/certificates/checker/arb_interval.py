"""Closed intervals [lo, hi] with exact arb endpoints, rounded outward by python-flint.

Syntax:   I = Iv.of(0.1, 0.3); J = I * Iv.point(2.0); J.lo, J.hi (exact arbs); I.mag()
Why:      arb balls (midpoint, radius) are rigorous but widen a wide interval under products and
          squares (the dependency of the midpoint form); the tube checker needs tight boxes, so
          it keeps endpoints.  Every endpoint is computed in arb (rigorous) and then replaced by
          its lower or upper bound (``arb.lower()``/``arb.upper()``: exact, rounded outward), so
          each operation below encloses the exact set of values (docs/certificates.md, "The
          tube checker").  Only what the tube checker needs: + - * /, square, |x| x, sqrt, asin,
          cos on (-pi/2, pi/2), magnitude, hull.
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import arb


def lower(x: arb) -> arb:
    """The exact lower end of a ball (rounded towards -inf)."""
    return x.lower()


def upper(x: arb) -> arb:
    """The exact upper end of a ball (rounded towards +inf)."""
    return x.upper()


def amin(*xs: arb) -> arb:
    """The least of exact arbs (each a point)."""
    out = xs[0]
    for x in xs[1:]:
        if x < out:
            out = x
    return out


def amax(*xs: arb) -> arb:
    out = xs[0]
    for x in xs[1:]:
        if x > out:
            out = x
    return out


ZERO = arb(0)
ONE = arb(1)


@dataclass(frozen=True)
class Iv:
    """[lo, hi] with exact arb ends (lo <= hi)."""

    lo: arb
    hi: arb

    @staticmethod
    def of(lo: float | arb, hi: float | arb) -> "Iv":
        a, b = arb(lo), arb(hi)
        return Iv(lower(amin(lower(a), lower(b))), upper(amax(upper(a), upper(b))))

    @staticmethod
    def point(x: float | arb) -> "Iv":
        """The interval of a number or of a ball (its two ends)."""
        a = arb(x)
        return Iv(lower(a), upper(a))

    def __add__(self, o: "Iv") -> "Iv":
        return Iv(lower(self.lo + o.lo), upper(self.hi + o.hi))

    def __sub__(self, o: "Iv") -> "Iv":
        return Iv(lower(self.lo - o.hi), upper(self.hi - o.lo))

    def __neg__(self) -> "Iv":
        return Iv(-self.hi, -self.lo)

    def widen(self, r: arb) -> "Iv":
        """[lo - r, hi + r] for r >= 0 (a ball's upper radius)."""
        return Iv(lower(self.lo - r), upper(self.hi + r))

    def __mul__(self, o: "Iv") -> "Iv":
        ps = [a * b for a in (self.lo, self.hi) for b in (o.lo, o.hi)]
        return Iv(lower(amin(*[lower(p) for p in ps])), upper(amax(*[upper(p) for p in ps])))

    def scale(self, c: arb) -> "Iv":
        """c times the interval, for a number or ball c."""
        return self * Iv.point(c)

    def div_pos(self, o: "Iv") -> "Iv":
        """self / o for o > 0 (raises ValueError when o is not surely positive)."""
        if not o.lo > 0:
            raise ValueError("division by an interval that may hold 0")
        ps = [a / b for a in (self.lo, self.hi) for b in (o.lo, o.hi)]
        return Iv(lower(amin(*[lower(p) for p in ps])), upper(amax(*[upper(p) for p in ps])))

    def mag(self) -> arb:
        """max |x| over the interval (an exact arb, an upper bound)."""
        return amax(abs(self.lo), abs(self.hi))

    def mig(self) -> arb:
        """min |x| over the interval (0 when it holds 0)."""
        if self.lo <= 0 <= self.hi:
            return ZERO
        return amin(abs(self.lo), abs(self.hi))

    def square(self) -> "Iv":
        lo = self.mig()
        hi = self.mag()
        return Iv(lower(lo * lo), upper(hi * hi))

    def signed_square(self) -> "Iv":
        """x |x| (increasing)."""
        return Iv(lower(self.lo * abs(self.lo)), upper(self.hi * abs(self.hi)))

    def asin(self) -> "Iv":
        """asin on [-1, 1] (increasing); ValueError outside."""
        if not (self.lo >= -1 and self.hi <= 1):
            raise ValueError("asin outside [-1, 1]")
        return Iv(lower(self.lo.asin()), upper(self.hi.asin()))

    def cos_half(self) -> "Iv":
        """cos on a subset of (-pi/2, pi/2): increasing below 0, decreasing above."""
        a, b = self.lo.cos(), self.hi.cos()
        lo = lower(amin(lower(a), lower(b)))
        hi = ONE if (self.lo <= 0 <= self.hi) else upper(amax(upper(a), upper(b)))
        return Iv(lo, hi)

    def hull(self, o: "Iv") -> "Iv":
        return Iv(amin(self.lo, o.lo), amax(self.hi, o.hi))

    def contains_zero(self) -> bool:
        return bool(self.lo <= 0 <= self.hi)


def sqrt_upper(x: arb) -> arb:
    """An upper bound of sqrt(x) for x >= 0."""
    return upper(amax(x, ZERO).sqrt())
