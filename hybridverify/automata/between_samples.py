"""Bounds on a predicate's robustness between two trace samples.

Second order (:func:`hermite_bounds`, :class:`PredicateBounds`): with a quantity's slopes at
the points and bounds lo <= q'' <= hi on each interval (``Trace.between``), Taylor from both
ends bounds it within (hi - lo) h^2 / 8 of its true extremes; first order (below): with a
rate bound only.  :class:`PredicateBounds` combines both through a predicate's expression.

A trace is judged at its points; between two of them a quantity can move.  When the system
states a rate bound for a quantity over each sample interval (``Trace.rate_bounds[name][k]``
>= |d/dt name| on [t_k, t_k+1], for example |d/dt dist_rov| <= the relative speed), a
predicate's robustness r is Lipschitz on the interval with a constant L_k that follows from
its expression (:func:`robustness_rate`), and with the sample values r_k, r_k+1 at the ends::

    min over [t_k, t_k+1] of r  >=  (r_k + r_k+1 - L_k (t_k+1 - t_k)) / 2
    max over [t_k, t_k+1] of r  <=  (r_k + r_k+1 + L_k (t_k+1 - t_k)) / 2

(:func:`envelope`; the min/max of an L-Lipschitz function with those end values).  What this
assumes: the stated rate bounds hold over the whole interval (the system's claim, not checked
here); the mode does not change inside an interval (jumps are trace points); a predicate built
from anything without a stated rate (a boolean quantity without a robustness alias, a
quantity with no rate bound, a product of two signals, ``sqrt``, ``sin``...) has no bound
(L = inf).  See docs/automata-format.md, "Between samples".
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hybridverify.automata.expr import (
    Binary, Bool, BoolOp, Call, Compare, Name, Node, Num, Unary, compile_robustness, free_names,
)

__all__ = ["robustness_rate", "envelope", "unbounded_names", "hermite_lower", "hermite_bounds",
           "PredicateBounds"]

# functions whose value moves no faster than their fastest argument
_LIPSCHITZ_1 = frozenset({"abs", "min", "max", "norm"})


def _constant(node: Node, constants: Mapping[str, float]) -> float | None:
    if isinstance(node, Num):
        return float(node.value)
    if isinstance(node, Name) and node.id in constants:
        return float(constants[node.id])
    if isinstance(node, Unary) and node.op in ("-", "+"):
        c = _constant(node.operand, constants)
        return None if c is None else (-c if node.op == "-" else c)
    return None


def _numeric_rate(node: Node, rates: Mapping[str, np.ndarray], constants: Mapping[str, float],
                  n: int) -> np.ndarray:
    if _constant(node, constants) is not None:
        return np.zeros(n)
    if isinstance(node, Name):
        if node.id == "t":
            return np.ones(n)
        if node.id in rates:
            # one entry per interval (a trailing entry for the last point is ignored)
            return np.broadcast_to(np.abs(np.asarray(rates[node.id], dtype=float))[:n], (n,))
        return np.full(n, np.inf)
    if isinstance(node, Unary) and node.op in ("-", "+"):
        return _numeric_rate(node.operand, rates, constants, n)
    if isinstance(node, Binary):
        if node.op in ("+", "-"):
            return (_numeric_rate(node.left, rates, constants, n)
                    + _numeric_rate(node.right, rates, constants, n))
        left, right = _constant(node.left, constants), _constant(node.right, constants)
        if node.op == "*" and (left is not None or right is not None):
            c, other = (left, node.right) if left is not None else (right, node.left)
            return abs(c) * _numeric_rate(other, rates, constants, n)
        if node.op == "/" and right is not None and right != 0.0:
            return _numeric_rate(node.left, rates, constants, n) / abs(right)
        return np.full(n, np.inf)
    if isinstance(node, Call) and node.func in _LIPSCHITZ_1:
        parts = [_numeric_rate(a, rates, constants, n) for a in node.args]
        # norm(a, b, ...) moves at most |(a', b', ...)|; abs, min, max at most max(|a'|, ...)
        if node.func == "norm":
            return np.sqrt(np.sum(np.square(parts), axis=0))
        return np.max(parts, axis=0)
    return np.full(n, np.inf)


def robustness_rate(node: Node, rates: Mapping[str, np.ndarray], constants: Mapping[str, float],
                    aliases: Mapping[str, Node], n: int,
                    steady: tuple[type, ...] = ()) -> np.ndarray:
    """Per sample interval, a bound L_k on |d/dt| of the robustness of the condition ``node``.

    Follows :func:`hybridverify.automata.expr.compile_robustness`: a comparison moves at most as
    fast as the sum of its sides, ``and``/``or``/``not`` (min, max, negation) and a robustness
    alias (clipped at 0) at most as fast as their fastest part; inf where nothing bounds it.
    Nodes of the ``steady`` types (``in_mode``) keep their value inside a sample interval.
    """
    if isinstance(node, Bool) or isinstance(node, steady):
        return np.zeros(n)
    if isinstance(node, Name):
        if node.id in aliases:
            return _numeric_rate(aliases[node.id], rates, constants, n)
        return np.full(n, np.inf)                 # a plain boolean can flip between samples
    if isinstance(node, Compare):
        links = [_numeric_rate(a, rates, constants, n) + _numeric_rate(b, rates, constants, n)
                 for a, b in zip(node.operands, node.operands[1:])]
        return np.max(links, axis=0)
    if isinstance(node, Unary) and node.op == "not":
        return robustness_rate(node.operand, rates, constants, aliases, n, steady)
    if isinstance(node, BoolOp):
        return np.max([robustness_rate(o, rates, constants, aliases, n, steady)
                       for o in node.operands], axis=0)
    return np.full(n, np.inf)


def unbounded_names(node: Node, rates: Mapping[str, Any], constants: Mapping[str, float],
                    aliases: Mapping[str, Node]) -> list[str]:
    """The names in a condition that have no rate bound (for the reason of an ``unknown``)."""
    out = []
    for name in sorted(free_names(node)):
        if name in constants or name in rates or name == "t":
            continue
        if name in aliases and all(m in constants or m in rates or m == "t"
                                   for m in free_names(aliases[name])):
            continue
        out.append(name)
    return out


def envelope(r: np.ndarray, rate: np.ndarray, dt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of r over each interval [t_k, t_k+1] (k = 0 .. n-2).

    ``r`` holds the n sample values, ``rate`` and ``dt`` the n-1 interval rate bounds and
    lengths; never above min(r_k, r_k+1) / below max(r_k, r_k+1) (the samples themselves).
    """
    a, b = r[:-1], r[1:]
    with np.errstate(invalid="ignore"):
        spread = np.where(dt > 0, rate * dt, 0.0)       # 0 * inf: a jump, no time between
    mid = 0.5 * (a + b)
    lower = np.minimum(np.minimum(a, b), mid - 0.5 * spread)
    upper = np.maximum(np.maximum(a, b), mid + 0.5 * spread)
    return lower, upper


# ------------------------------------------------------------------ second order (Hermite)

def hermite_lower(q0: np.ndarray, q1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
                  lo2: np.ndarray, h: np.ndarray) -> np.ndarray:
    """A lower bound of q over [0, h] from its values q0, q1 and slopes d0, d1 at the ends and
    a lower bound ``lo2`` <= q'' on the whole interval (vectorised over intervals).

    Taylor from each end: q(s) >= f(s) = q0 + d0 s + lo2 s^2 / 2 and
    q(s) >= g(s) = q1 - d1 (h - s) + lo2 (h - s)^2 / 2, so q >= max(f, g).  f - g is linear in
    s, so max(f, g) is f on one side of one crossing s* and g on the other; its minimum is at
    0, h, s* or a stationary point of f or g (when lo2 > 0), all evaluated here.  The result
    is never above min(q0, q1).  If |q''| <= M it is within (hi2 - lo2) h^2 / 8 <= M h^2 / 4
    of the true minimum (at s*, the matching upper Taylor bounds are that much above).
    """
    q0, q1, d0, d1, lo2, h = np.broadcast_arrays(*(np.asarray(a, dtype=float)
                                                   for a in (q0, q1, d0, d1, lo2, h)))

    def f(s: np.ndarray) -> np.ndarray:
        return q0 + d0 * s + 0.5 * lo2 * s * s

    def g(s: np.ndarray) -> np.ndarray:
        r = h - s
        return q1 - d1 * r + 0.5 * lo2 * r * r

    def lower_at(s: np.ndarray) -> np.ndarray:
        s = np.clip(np.nan_to_num(s, nan=0.0), 0.0, h)
        return np.maximum(f(s), g(s))

    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        slope = d0 - d1 + lo2 * h
        cross = -(q0 - q1 + d1 * h - 0.5 * lo2 * h * h) / slope
        best = np.minimum(q0, q1)
        best = np.minimum(best, np.where(np.isfinite(cross) & (cross >= 0) & (cross <= h),
                                         lower_at(cross), np.inf))
        convex = lo2 > 0
        for s in (-d0 / lo2, h - d1 / lo2):     # stationary points of f and g
            best = np.minimum(best, np.where(convex & np.isfinite(s) & (s >= 0) & (s <= h),
                                             lower_at(s), np.inf))
    # no finite curvature bound or slope: nothing is known between the samples
    known = np.isfinite(lo2) & np.isfinite(d0) & np.isfinite(d1)
    best = np.where(known, best, -np.inf)
    return np.where(h > 0, best, np.minimum(q0, q1))


def hermite_bounds(q0: np.ndarray, q1: np.ndarray, d0: np.ndarray, d1: np.ndarray,
                   lo2: np.ndarray, hi2: np.ndarray,
                   h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of q over [0, h] with lo2 <= q'' <= hi2 there
    (:func:`hermite_lower`, and the same for -q)."""
    lower = hermite_lower(q0, q1, d0, d1, lo2, h)
    upper = -hermite_lower(-np.asarray(q0, dtype=float), -np.asarray(q1, dtype=float),
                           -np.asarray(d0, dtype=float), -np.asarray(d1, dtype=float),
                           -np.asarray(hi2, dtype=float), h)
    return lower, upper


@dataclass
class _Jet:
    """A signal known to second order: values and slopes at the points, q'' bounds per
    interval."""
    value: np.ndarray
    slope: np.ndarray
    lo2: np.ndarray
    hi2: np.ndarray

    def scaled(self, c: float) -> "_Jet":
        lo, hi = (self.lo2, self.hi2) if c >= 0 else (self.hi2, self.lo2)
        return _Jet(c * self.value, c * self.slope, c * lo, c * hi)


@dataclass
class _Rate:
    """A signal known to first order: values at the points, |q'| bounds per interval."""
    value: np.ndarray
    rate: np.ndarray


@dataclass
class _Box:
    """Only lower and upper bounds per interval."""
    lower: np.ndarray
    upper: np.ndarray


class PredicateBounds:
    """Bounds of a condition's robustness over every sample interval of a trace.

    Each named quantity enters with what the trace states for it (``Trace.between``):
    second order (slopes at the points and q'' bounds per interval: :func:`hermite_bounds`),
    first order (|q'| bounds: :func:`envelope`), or nothing (the quantity can take any value
    between its samples; a plain boolean any of +-1).  Sums and constant multiples of signals
    keep their order; ``abs``, ``min``, ``max``, ``norm``, comparisons, ``and``, ``or``, ``not``
    and robustness aliases (clipped at 0) combine the bounds of their parts as intervals
    (monotone in each part, so the result is sound).  Nodes of the ``steady`` types
    (``in_mode``) and quantities the trace marks ``steady`` keep their value in an interval.

    ``kinds`` records, for the note of a verdict, the bound kind each name got; ``missing``
    the names that got none.
    """

    def __init__(self, trace: Any, aliases: Mapping[str, Node], dt: np.ndarray,
                 steady: tuple[type, ...] = (),
                 sampled: Callable[[Node], np.ndarray] | None = None) -> None:
        self.trace = trace
        self.sampled = sampled
        self.aliases = aliases
        self.dt = np.asarray(dt, dtype=float)
        self.steady = steady
        self.env = trace.env()
        between = getattr(trace, "between", None)
        self.slopes = dict(between.derivatives) if between is not None else {}
        self.curvature = dict(between.curvature) if between is not None else {}
        self.rates = dict(getattr(trace, "rate_bounds", {}) or {})
        if between is not None:
            self.rates.update(between.rates)
        self.steady_names = set(between.steady) if between is not None else set()
        self.constants = dict(trace.constants)
        self.kinds: dict[str, str] = {}
        self.missing: set[str] = set()
        self.m = len(self.dt)

    # -- leaves -------------------------------------------------------------------------
    def _values(self, name: str) -> np.ndarray:
        return np.broadcast_to(np.asarray(self.env[name], dtype=float), (self.m + 1,))

    def _name(self, name: str) -> _Jet | _Rate | _Box:
        zeros = np.zeros(self.m)
        if name in self.constants:
            c = float(self.constants[name])
            return _Jet(np.full(self.m + 1, c), np.zeros(self.m + 1), zeros, zeros)
        if name == "t":
            return _Jet(self._values("t"), np.ones(self.m + 1), zeros, zeros)
        if name in self.steady_names:
            # one value inside the interval, that of one of its ends (a held input changes at
            # the sample): an interval, not a smooth signal
            self.kinds.setdefault(name, "steady")
            v = self._values(name)
            return _Box(np.minimum(v[:-1], v[1:]), np.maximum(v[:-1], v[1:]))
        if name in self.slopes and name in self.curvature:
            self.kinds[name] = "second-order"
            c = np.asarray(self.curvature[name], dtype=float)
            return _Jet(self._values(name), np.asarray(self.slopes[name], dtype=float),
                        c[:self.m, 0], c[:self.m, 1])
        if name in self.rates:
            self.kinds[name] = "first-order"
            rate = np.abs(np.asarray(self.rates[name], dtype=float))[:self.m]
            return _Rate(self._values(name), np.broadcast_to(rate, (self.m,)))
        self.kinds[name] = "none"
        self.missing.add(name)
        return _Box(np.full(self.m, -np.inf), np.full(self.m, np.inf))

    # -- conversions --------------------------------------------------------------------
    def _box(self, s: _Jet | _Rate | _Box) -> _Box:
        if isinstance(s, _Box):
            return s
        v = s.value
        if isinstance(s, _Jet):
            lo, hi = hermite_bounds(v[:-1], v[1:], s.slope[:-1], s.slope[1:], s.lo2, s.hi2,
                                    self.dt)
        else:
            lo, hi = envelope(v, s.rate, self.dt)
        return _Box(lo, hi)

    def _rate_of(self, s: _Jet | _Rate) -> _Rate:
        if isinstance(s, _Rate):
            return s
        # |q'| on the interval: q' moves at most max(|lo2|, |hi2|) from either end
        bend = np.maximum(np.abs(s.lo2), np.abs(s.hi2))
        a, b = np.abs(s.slope[:-1]), np.abs(s.slope[1:])
        # |q'(s)| <= min(a + bend s, b + bend (h - s)) <= (a + b + bend h) / 2
        return _Rate(s.value, 0.5 * (a + b + bend * self.dt))

    # -- numeric expressions --------------------------------------------------------------
    def numeric(self, node: Node) -> _Jet | _Rate | _Box:
        c = _constant(node, self.constants)
        if c is not None:
            zeros = np.zeros(self.m)
            return _Jet(np.full(self.m + 1, c), np.zeros(self.m + 1), zeros, zeros)
        if isinstance(node, Name):
            return self._name(node.id)
        if isinstance(node, Unary) and node.op in ("-", "+"):
            inner = self.numeric(node.operand)
            return inner if node.op == "+" else self._scale(inner, -1.0)
        if isinstance(node, Binary):
            left, right = _constant(node.left, self.constants), _constant(node.right,
                                                                          self.constants)
            if node.op in ("+", "-"):
                b = self.numeric(node.right)
                return self._add(self.numeric(node.left),
                                 b if node.op == "+" else self._scale(b, -1.0))
            if node.op == "*" and (left is not None or right is not None):
                k, other = (left, node.right) if left is not None else (right, node.left)
                return self._scale(self.numeric(other), k)
            if node.op == "/" and right is not None and right != 0.0:
                return self._scale(self.numeric(node.left), 1.0 / right)
        if isinstance(node, Call) and node.func in _LIPSCHITZ_1:
            parts = [self._box(self.numeric(a)) for a in node.args]
            return _call_box(node.func, parts)
        self.missing.add(node.to_text())      # a product of signals, sqrt, sin...: no bound
        return _Box(np.full(self.m, -np.inf), np.full(self.m, np.inf))

    def _scale(self, s: _Jet | _Rate | _Box, k: float) -> _Jet | _Rate | _Box:
        if isinstance(s, _Jet):
            return s.scaled(k)
        if isinstance(s, _Rate):
            return _Rate(k * s.value, abs(k) * s.rate)
        lo, hi = k * s.lower, k * s.upper
        with np.errstate(invalid="ignore"):
            out = _Box(np.minimum(lo, hi), np.maximum(lo, hi))
        return out if k != 0 else _Box(np.zeros(self.m), np.zeros(self.m))

    def _add(self, a: _Jet | _Rate | _Box, b: _Jet | _Rate | _Box) -> _Jet | _Rate | _Box:
        if isinstance(a, _Jet) and isinstance(b, _Jet):
            return _Jet(a.value + b.value, a.slope + b.slope, a.lo2 + b.lo2, a.hi2 + b.hi2)
        if not isinstance(a, _Box) and not isinstance(b, _Box):
            ra, rb = self._rate_of(a), self._rate_of(b)
            return _Rate(ra.value + rb.value, ra.rate + rb.rate)
        ba, bb = self._box(a), self._box(b)
        return _Box(ba.lower + bb.lower, ba.upper + bb.upper)

    # -- conditions -----------------------------------------------------------------------
    def condition(self, node: Node) -> _Box:
        """Lower and upper bounds of the robustness of ``node`` over every interval."""
        m = self.m
        if isinstance(node, Bool):
            r = 1.0 if node.value else -1.0
            return _Box(np.full(m, r), np.full(m, r))
        if isinstance(node, self.steady):
            return self._sampled(node)
        if isinstance(node, Name):
            if node.id in self.aliases:
                inner = self._box(self.numeric(self.aliases[node.id]))
                return inner                      # clipping at 0 is monotone: covered below
            if node.id in self.steady_names:
                self.kinds.setdefault(node.id, "steady")
                return self._sampled(node)
            self.kinds[node.id] = "none"
            self.missing.add(node.id)
            return _Box(np.full(m, -1.0), np.full(m, 1.0))   # a boolean can flip
        if isinstance(node, Compare):
            links = []
            for op, a, b in zip(node.ops, node.operands, node.operands[1:]):
                if op in ("<", "<="):
                    links.append(self._box(self._add(self.numeric(b),
                                                     self._scale(self.numeric(a), -1.0))))
                elif op in (">", ">="):
                    links.append(self._box(self._add(self.numeric(a),
                                                     self._scale(self.numeric(b), -1.0))))
                else:
                    diff = self._box(self._add(self.numeric(a),
                                               self._scale(self.numeric(b), -1.0)))
                    mag = _call_box("abs", [diff])
                    links.append(mag if op == "!=" else _Box(-mag.upper, -mag.lower))
            return _Box(np.min([x.lower for x in links], axis=0),
                        np.min([x.upper for x in links], axis=0))
        if isinstance(node, Unary) and node.op == "not":
            inner = self.condition(node.operand)
            return _Box(-inner.upper, -inner.lower)
        if isinstance(node, BoolOp):
            parts = [self.condition(o) for o in node.operands]
            red = np.min if node.op == "and" else np.max
            return _Box(red([p.lower for p in parts], axis=0),
                        red([p.upper for p in parts], axis=0))
        self.missing.update(free_names(node))
        return _Box(np.full(m, -np.inf), np.full(m, np.inf))

    def _sampled(self, node: Node) -> _Box:
        r = (self.sampled(node) if self.sampled is not None
             else compile_robustness(node, self.aliases)(self.env))
        r = np.asarray(r, dtype=float)
        r = np.broadcast_to(r, (self.m + 1,))
        return _Box(np.minimum(r[:-1], r[1:]), np.maximum(r[:-1], r[1:]))

    def bounds(self, node: Node, sampled: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) of the robustness of ``node`` over each interval, never inside the
        sampled values at its ends (``sampled``: the robustness at the points)."""
        box = self.condition(node)
        a, b = sampled[:-1], sampled[1:]
        return np.minimum(box.lower, np.minimum(a, b)), np.maximum(box.upper, np.maximum(a, b))


def _call_box(func: str, parts: list[_Box]) -> _Box:
    lo = np.array([p.lower for p in parts])
    hi = np.array([p.upper for p in parts])
    if func == "min":
        return _Box(lo.min(axis=0), hi.min(axis=0))
    if func == "max":
        return _Box(lo.max(axis=0), hi.max(axis=0))
    big = np.maximum(np.abs(lo), np.abs(hi))
    small = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
    if func == "abs":
        return _Box(small[0], big[0])
    return _Box(np.sqrt(np.sum(small ** 2, axis=0)), np.sqrt(np.sum(big ** 2, axis=0)))  # norm
