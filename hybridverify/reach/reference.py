"""Flat-output references for the lateral chain: polynomial rest-to-rest transfers.

Syntax:   R = RestToRest(order, sf); c = R.coefficients(xi0); R.derivatives(c, s, q)
Idea:     y is a flat output of the lateral chain of strategy.py (xi = (y, y', y'')), so any
          smooth y_ref(s) is a feasible disturbance-free motion with input v_ref = y_ref^(n).
          The reference used here is the degree-(2n-1) polynomial that starts at the measured
          (y, y', y'') and is at rest, y = y' = y'' = 0, from s = sf on (the vehicle then holds
          the line y = 0 with the crab angle that cancels the nominal current).
          The tracking law v = v_ref(s) - K (xi - xi_ref(s)) leaves the exact error dynamics
          e' = A e + e1 dy of the feedback law, so the certificate keeps its exactness; see
          certificate.py.  This is the "recorded controls plus feedback" strategy of
          notes/reach-soundness.md with an analytic record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class RestToRest:
    """The rest-to-rest polynomial of an order-n chain over [0, sf]."""

    order: int
    sf: float

    @property
    def degree(self) -> int:
        return 2 * self.order - 1

    @cached_property
    def _high_from_low(self) -> np.ndarray:
        """G with c_high = G c_low, from y^(q)(sf) = 0 for q < n."""
        n, sf = self.order, self.sf
        deg = self.degree
        rows = np.zeros((n, deg + 1))
        for q in range(n):
            for i in range(q, deg + 1):
                rows[q, i] = math.factorial(i) / math.factorial(i - q) * sf ** (i - q)
        low, high = rows[:, :n], rows[:, n:]
        return -np.linalg.solve(high, low)

    def coefficients(self, xi0: np.ndarray) -> np.ndarray:
        """Monomial coefficients (N, 2n) from chain states xi0 (N, n) = (y, y', y'', ...)."""
        xi0 = np.atleast_2d(xi0)
        low = xi0 / np.array([math.factorial(i) for i in range(self.order)])
        return np.concatenate([low, low @ self._high_from_low.T], axis=1)

    def derivative_matrix(self, s: np.ndarray, q: int) -> np.ndarray:
        """T (len(s), 2n) with (c @ T.T) = y^(q)(s) on [0, sf] (no masking)."""
        deg = self.degree
        s = np.asarray(s, dtype=float)
        T = np.zeros((s.size, deg + 1))
        for i in range(q, deg + 1):
            T[:, i] = math.factorial(i) / math.factorial(i - q) * s ** (i - q)
        return T

    def evaluate(self, coeffs: np.ndarray, s: float, q: int) -> np.ndarray:
        """y^(q)(s) for s >= 0 (zero from sf on)."""
        if s >= self.sf:
            return np.zeros(coeffs.shape[0])
        return coeffs @ self.derivative_matrix(np.array([s]), q)[0]
