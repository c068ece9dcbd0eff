"""Bounds on a predicate's robustness between two trace samples, from rate bounds.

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

from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.automata.expr import (
    Binary, Bool, BoolOp, Call, Compare, Name, Node, Num, Unary,
)

__all__ = ["robustness_rate", "envelope", "unbounded_names"]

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
    from hybridverify.automata.expr import free_names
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
