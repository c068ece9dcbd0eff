"""Backend-neutral scalar algebra: one model definition for numbers and CasADi symbols.

The vehicle models are written once, on lists of scalars, with the functions below.  Given
Python floats they return floats; given CasADi ``SX`` scalars they return symbolic expressions.
The numeric API (``LAUV.derivatives``) and the compiled simulation and reach code therefore run
exactly the same equations.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import casadi as ca
import numpy as np

Scalar = Any  # float or casadi.SX
Rows = list[list[Scalar]]

sin = ca.sin
cos = ca.cos
tan = ca.tan
fabs = ca.fabs
tanh = ca.tanh
atan2 = ca.atan2
sqrt = ca.sqrt
fmin = ca.fmin
fmax = ca.fmax


def clip(value: Scalar, low: float, high: float) -> Scalar:
    """Saturate ``value`` to [low, high] (works on floats and symbols)."""
    return fmin(fmax(value, low), high)


def wrap(angle: Scalar) -> Scalar:
    """The smallest signed angle equal to ``angle``, in [-pi, pi] (atan2 form, symbol-safe)."""
    return atan2(sin(angle), cos(angle))


def matvec(rows: Rows | np.ndarray, vec: Sequence[Scalar]) -> list[Scalar]:
    """Matrix (as rows of scalars, or a numeric array) times a vector of scalars."""
    out = []
    for row in rows:
        acc = 0.0
        for a, b in zip(row, vec):
            if isinstance(a, (int, float, np.floating)) and a == 0:
                continue
            acc = acc + a * b
        out.append(acc)
    return out


def dot(a: Sequence[Scalar], b: Sequence[Scalar]) -> Scalar:
    """Inner product of two scalar sequences."""
    acc = 0.0
    for x, y in zip(a, b):
        acc = acc + x * y
    return acc


def as_numeric(rows: Rows) -> np.ndarray:
    """Rows of float scalars as a numpy array."""
    return np.array([[float(v) for v in row] for row in rows], dtype=float)


def is_symbolic(values: Sequence[Scalar]) -> bool:
    """True when any entry is a CasADi symbol or expression."""
    return any(isinstance(v, (ca.SX, ca.MX)) for v in values)


def to_list(vec: Any) -> list[Scalar]:
    """A vector (numpy array, list, or CasADi column) as a list of scalars."""
    if isinstance(vec, (ca.SX, ca.MX, ca.DM)):
        return [vec[i] for i in range(vec.shape[0])]
    return [float(v) for v in np.asarray(vec, dtype=float).ravel()]
