"""Multivariable sliding-mode control: design (2.74)-(2.85) and the law (2.83) with tanh (2.73).

Design (single input, section 2.5.1.2):

* choose the sliding-dynamics poles, one of them at 0, and place them by state feedback:
  A_c = A - B K (2.84), with K from Ackermann's formula;
* the sliding surface is s = k^T (x - x_ref) (2.76), with k the left null vector of A_c
  (k^T A_c = 0, (2.85)), normalized to unit length with k^T B > 0;
* the law (2.83) with the boundary layer (2.73):
  u = [k^T B]^-1 [k^T x_ref' - k^T A x - eta tanh(s/phi)] = -K x + [k^T B]^-1 [k^T x_ref'
  - eta tanh(s/phi)], since K = [k^T B]^-1 k^T A when k^T A_c = 0.  Along the closed loop
  s' = -eta tanh(s/phi) (2.80) on the design model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import NamedTuple

import numpy as np

from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.scalar import Scalar


def ackermann(A: np.ndarray, B: np.ndarray, poles: Sequence[complex]) -> np.ndarray:
    """State feedback K (1 x n) with eig(A - B K) = poles, for a single input (Ackermann)."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1, 1)
    n = A.shape[0]
    if len(poles) != n:
        raise ValueError(f"need {n} poles, got {len(poles)}")
    ctrb = np.hstack([np.linalg.matrix_power(A, i) @ B for i in range(n)])
    if np.linalg.matrix_rank(ctrb) < n:
        raise ValueError("the pair (A, B) is not controllable: poles cannot be placed")
    coeffs = np.real(np.poly(poles))  # characteristic polynomial, leading 1
    pA = sum(c * np.linalg.matrix_power(A, n - i) for i, c in enumerate(coeffs))
    e_n = np.zeros((1, n))
    e_n[0, -1] = 1.0
    return e_n @ np.linalg.solve(ctrb, pA)


def left_null_vector(Ac: np.ndarray, B: np.ndarray) -> np.ndarray:
    """Unit k with k^T A_c = 0 (2.85), signed so that k^T B > 0."""
    _, sv, vh = np.linalg.svd(np.asarray(Ac, dtype=float).T)
    if sv[-1] > 1e-8 * max(1.0, sv[0]):
        raise ValueError("A_c has no pole at the origin: no sliding surface (2.85)")
    k = vh[-1]
    k = k / np.linalg.norm(k)
    kb = float(k @ np.asarray(B, dtype=float).ravel())
    if abs(kb) < 1e-12:
        raise ValueError("k^T B = 0: the surface is not reachable by the input")
    return k if kb > 0 else -k


@dataclass(frozen=True)
class SlidingModeDesign:
    """A designed sliding-mode controller for x' = A x + B u (single input)."""

    A: np.ndarray
    B: np.ndarray
    poles: tuple[complex, ...]
    K: np.ndarray            # (n,)
    k: np.ndarray            # (n,) sliding surface
    eta: float
    phi: float
    angle_states: tuple[int, ...] = field(default=())   # error wrapped to [-pi, pi]
    c: np.ndarray | None = None   # known constant term of x' = A x + B u + c

    @property
    def kc(self) -> float:
        return 0.0 if self.c is None else float(self.k @ self.c)

    @property
    def Ac(self) -> np.ndarray:
        """Closed-loop matrix A - B K (2.84)."""
        return self.A - np.outer(self.B.ravel(), self.K)

    @property
    def kB(self) -> float:
        return float(self.k @ self.B.ravel())

    def sliding_dynamics(self) -> np.ndarray:
        """A_c restricted to the surface s = 0: an (n-1)x(n-1) matrix in a basis of ker k^T.

        Its eigenvalues are the placed poles other than the one at the origin that the surface
        removes (the stable part of A_c on the sliding surface, used by the LMI certificate).
        """
        _, _, vh = np.linalg.svd(self.k.reshape(1, -1))
        basis = vh[1:].T  # orthonormal basis of {x : k^T x = 0}
        return basis.T @ self.Ac @ basis

    @cached_property
    def gains(self) -> "LawGains":
        """The numbers the law (2.83) reads, as floats (made once)."""
        return LawGains(tuple(float(v) for v in self.K), tuple(float(v) for v in self.k),
                        float(self.eta), float(self.phi), self.kB, self.kc, self.angle_states)

    def surface(self, x: Sequence[Scalar], x_ref: Sequence[Scalar]) -> Scalar:
        """s = k^T (x - x_ref) (2.76), with angle errors wrapped."""
        return sliding_surface(self.gains, x, x_ref)

    def law(self, x: Sequence[Scalar], x_ref: Sequence[Scalar],
            x_ref_dot: Sequence[Scalar] | None = None) -> tuple[Scalar, Scalar]:
        """(u, s) from the law (2.83) with the tanh boundary layer (2.73) (floats or symbols).

        With a known constant term c, the equivalent control also cancels k^T c.
        """
        return sliding_law(self.gains, x, x_ref, x_ref_dot)


class LawGains(NamedTuple):
    """What the law (2.83) reads of a design: K, k, eta, phi, k^T B, k^T c and the angle
    states; floats, or symbols for a compiled law whose design is an input
    (``hybridverify/sim/compiled.py``)."""

    K: tuple
    k: tuple
    eta: Scalar
    phi: Scalar
    kB: Scalar
    kc: Scalar
    angle_states: tuple[int, ...]


def sliding_surface(g: LawGains, x: Sequence[Scalar], x_ref: Sequence[Scalar]) -> Scalar:
    """s = k^T (x - x_ref) (2.76), with angle errors wrapped."""
    s = 0.0
    for i, (xi, ri) in enumerate(zip(x, x_ref)):
        e = xi - ri
        if i in g.angle_states:
            e = S.wrap(e)
        s = s + g.k[i] * e
    return s


def sliding_law(g: LawGains, x: Sequence[Scalar], x_ref: Sequence[Scalar],
                x_ref_dot: Sequence[Scalar] | None = None) -> tuple[Scalar, Scalar]:
    """(u, s) of the law (2.83) with the tanh boundary layer (2.73) for the gains ``g``."""
    s = sliding_surface(g, x, x_ref)
    ff = 0.0 if x_ref_dot is None else S.dot(list(g.k), x_ref_dot)
    ff = ff - g.kc
    u = -S.dot(list(g.K), x) + (ff - g.eta * S.tanh(s / g.phi)) / g.kB
    return u, s


def design_sliding_mode(A: np.ndarray, B: np.ndarray, poles: Sequence[complex], *, eta: float,
                        phi: float, angle_states: Sequence[int] = (),
                        c: np.ndarray | None = None) -> SlidingModeDesign:
    """Sliding-mode design (2.81)-(2.85): K by pole placement, k the left null vector of A_c."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float).reshape(-1, 1)
    if not any(abs(p) < 1e-12 for p in poles):
        raise ValueError("one sliding pole must be at the origin (2.85)")
    if eta <= 0 or phi <= 0:
        raise ValueError("eta and phi must be positive")
    K = ackermann(A, B, poles).ravel()
    Ac = A - B @ K.reshape(1, -1)
    k = left_null_vector(Ac, B)
    return SlidingModeDesign(A=A, B=B, poles=tuple(complex(p) for p in poles), K=K, k=k,
                             eta=float(eta), phi=float(phi), angle_states=tuple(angle_states),
                             c=None if c is None else np.asarray(c, dtype=float))
