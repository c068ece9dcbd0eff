"""Vectorized interval arithmetic on numpy arrays (lower, upper) for the enclosures of tube.py.

Syntax:   lo, hi = mul(alo, ahi, blo, bhi)      every function takes and returns bound arrays
Inputs:   arrays of equal shape, lo <= hi elementwise
Outputs:  enclosures of the image of the box under the operation (exact for each elementary
          operation; compositions over-approximate, the usual dependency effect)
Rounding: plain float64; the enclosures in certificate.py keep margins far larger than the
          rounding error (documented in docs/reach.md).
"""

from __future__ import annotations

import numpy as np

Arr = np.ndarray


def add(alo: Arr, ahi: Arr, blo: Arr, bhi: Arr) -> tuple[Arr, Arr]:
    """[a] + [b]."""
    return alo + blo, ahi + bhi


def scale(c: float, lo: Arr, hi: Arr) -> tuple[Arr, Arr]:
    """c [a] for a scalar c."""
    return (c * lo, c * hi) if c >= 0 else (c * hi, c * lo)


def mul(alo: Arr, ahi: Arr, blo: Arr, bhi: Arr) -> tuple[Arr, Arr]:
    """[a] [b] (all four corner products)."""
    p = np.stack([alo * blo, alo * bhi, ahi * blo, ahi * bhi])
    return p.min(axis=0), p.max(axis=0)


def div_pos(alo: Arr, ahi: Arr, blo: Arr, bhi: Arr) -> tuple[Arr, Arr]:
    """[a] / [b] for a strictly positive [b]."""
    return mul(alo, ahi, 1.0 / bhi, 1.0 / blo)


def square(lo: Arr, hi: Arr) -> tuple[Arr, Arr]:
    """[a]^2."""
    m = np.maximum(lo * lo, hi * hi)
    z = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(lo * lo, hi * hi))
    return z, m


def abs_times(lo: Arr, hi: Arr) -> tuple[Arr, Arr]:
    """[a] |[a]| (monotone increasing)."""
    return lo * np.abs(lo), hi * np.abs(hi)


def cos_on(lo: Arr, hi: Arr) -> tuple[Arr, Arr]:
    """cos over an angle interval inside (-pi, pi)."""
    amax = np.maximum(np.abs(lo), np.abs(hi))
    amin = np.where((lo <= 0) & (hi >= 0), 0.0, np.minimum(np.abs(lo), np.abs(hi)))
    return np.cos(amax), np.cos(amin)


def abs_max(lo: Arr, hi: Arr) -> Arr:
    """max |a| over [a]."""
    return np.maximum(np.abs(lo), np.abs(hi))
