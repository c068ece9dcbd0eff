"""Control and disturbance sets P, Q of (2.42): boxes and balls, with support functions.

Syntax:   Box(lo=(-1,), hi=(1,)).support(g) = max_{u in P} g.u;  Ball(center, radius)
The support function is what makes max-min and min-max of an affine game exact:
    max_u g.u = support_P(g),   min_v h.v = -support_Q(-h).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hybridverify.errors import InputError


@dataclass(frozen=True)
class Box:
    """{u : lo <= u <= hi} (componentwise)."""

    lo: tuple[float, ...]
    hi: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.lo) != len(self.hi) or not self.lo:
            raise InputError("box bounds lo and hi need the same, non-zero length")
        for a, b in zip(self.lo, self.hi):
            if not (math.isfinite(a) and math.isfinite(b)):
                raise InputError(f"box bounds must be finite, got [{a}, {b}]")
            if a > b:
                raise InputError(f"inverted box bounds: lo {a} > hi {b}",
                                 hint="write lo <= hi")

    @property
    def dim(self) -> int:
        return len(self.lo)

    @staticmethod
    def symmetric(half_widths) -> "Box":
        hw = tuple(float(v) for v in np.atleast_1d(half_widths))
        return Box(tuple(-v for v in hw), hw)

    def support(self, g) -> float:
        g = np.atleast_1d(np.asarray(g, dtype=float))
        return float(np.sum(np.maximum(g * np.asarray(self.lo), g * np.asarray(self.hi))))

    def argmax(self, g) -> np.ndarray:
        g = np.atleast_1d(np.asarray(g, dtype=float))
        return np.where(g >= 0, self.hi, self.lo).astype(float)

    def vertices(self) -> np.ndarray:
        grids = np.meshgrid(*[(a, b) for a, b in zip(self.lo, self.hi)], indexing="ij")
        return np.stack([g.ravel() for g in grids], axis=1)

    def center(self) -> np.ndarray:
        return 0.5 * (np.asarray(self.lo) + np.asarray(self.hi))


@dataclass(frozen=True)
class Ball:
    """{u : |u - center| <= radius} (Euclidean)."""

    center: tuple[float, ...]
    radius: float

    def __post_init__(self) -> None:
        if not self.center or not all(math.isfinite(c) for c in self.center):
            raise InputError("ball centre must be finite numbers")
        if not math.isfinite(self.radius) or self.radius < 0:
            raise InputError(f"ball radius must be finite and >= 0, got {self.radius}")

    @property
    def dim(self) -> int:
        return len(self.center)

    def support(self, g) -> float:
        g = np.atleast_1d(np.asarray(g, dtype=float))
        return float(g @ np.asarray(self.center) + self.radius * np.linalg.norm(g))

    def argmax(self, g) -> np.ndarray:
        g = np.atleast_1d(np.asarray(g, dtype=float))
        nrm = np.linalg.norm(g)
        c = np.asarray(self.center, dtype=float)
        return c if nrm == 0 else c + self.radius * g / nrm

    def vertices(self) -> np.ndarray:
        """Sample points on the sphere (the 2^dim axis points), for multistarts."""
        c = np.asarray(self.center, dtype=float)
        pts = [c]
        for i in range(self.dim):
            for sgn in (-1, 1):
                e = np.zeros(self.dim)
                e[i] = sgn * self.radius
                pts.append(c + e)
        return np.asarray(pts)

    def center_point(self) -> np.ndarray:
        return np.asarray(self.center, dtype=float)
