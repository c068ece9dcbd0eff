"""Matrix polytopes for the Lyapunov LMIs: which closed-loop matrices must share one P.

The closed loop with the fixed sliding-mode gains (K, k designed at U0 = 1.5 m/s, nominal
derivatives) is, inside the boundary layer |s| <= phi and with the fin unsaturated,

    x' = A x + B u,   u = -K x - (eta / k^T B_0) tanh(s/phi),   s = k^T x           (5.42)
       = (A - B (K + gamma k^T)) x,    gamma = eta tanh(s/phi) / (s k^T B_0)
                                       in [eta tanh(1) / (phi k^T B_0), eta / (phi k^T B_0)]

(B_0 is the design input matrix; gamma is a sector gain: tanh(y)/y lies in [tanh 1, 1] for
|y| <= 1).  This is the *full closed loop in x coordinates*, with the nonlinearity kept as a
time-varying sector gain; it equals the reduced dynamics on s = 0 plus the coupling terms
(any orthogonal change of coordinates to (z, s) is a similarity).  We certify it, rather than
the reduced matrix, because under perturbed parameters k is no longer a left null vector of
A - B K and the reduced dynamics are no longer decoupled from s.

Why vertices suffice (soundness of the polytope):

* A and B of :func:`~hybridverify.vehicles.steering_subsystem` / ``diving_subsystem`` are
  M^-1 times matrices affine in the hydrodynamic derivatives, and M does not depend on them:
  each entry of A, B is affine in the derivatives.  We bound each entry by an interval (exact
  vertex enumeration over the derivatives that affect it) and take the box of entries.  The
  closed-loop matrix is multi-affine in (entries, gamma) (gamma multiplies B), so every
  closed-loop matrix over the box is a convex combination of the vertex matrices, and an LMI
  that is affine in the matrix holds on all of them when it holds on the vertices.
* In U0 the entries of A are affine and those of B are proportional to U0 |U0| = U0^2
  (U0 > 0).  With mu = U0^2 the matrices are affine in (U0, mu); the arc {(U, U^2)} on
  [U_lo, U_hi] lies in the polygon bounded by the chord and the tangents at the knots (the
  parabola is convex), whose vertices are the end points and the tangent intersections
  ((t_i + t_{i+1})/2, t_i t_{i+1}).

Canonical vertex order (the checker re-derives it): varying entries (interval width > 0)
in row-major order of A, then of B; vertex index bit j < m picks the upper end of varying
entry j, bit m picks the upper sector gain.  Speed polygons: polygon vertex index, then gamma.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from hybridverify.control.smc import SlidingModeDesign
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES, LAUV
from hybridverify.vehicles.linear import diving_subsystem, steering_subsystem

Subsystem = Literal["steering", "diving"]
_BUILDERS = {"steering": steering_subsystem, "diving": diving_subsystem}


@dataclass(frozen=True)
class Vertex:
    """One vertex matrix of a polytope, with where it came from."""

    A: np.ndarray
    label: dict = field(default_factory=dict, hash=False)
    realizable: bool = False      # the matrix is the linearization at a real parameter point


def subsystem_matrices(lauv: LAUV, subsystem: Subsystem, U0: float
                       ) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the decoupled subsystem (5.38)/(5.41) derived from the 6-DOF parameters."""
    if subsystem not in _BUILDERS:
        raise ValueError(f"unknown subsystem {subsystem!r}")
    sub = _BUILDERS[subsystem](lauv, U0)
    return np.array(sub.A, dtype=float), np.array(sub.B, dtype=float).reshape(-1, 1)


def sector_gains(design: SlidingModeDesign) -> tuple[float, float]:
    """[gamma_lo, gamma_hi] of the tanh boundary-layer law inside |s| <= phi (2.73)."""
    g = design.eta / (design.phi * design.kB)
    return float(g * np.tanh(1.0)), float(g)


def reduced_sliding_matrix(design: SlidingModeDesign) -> tuple[np.ndarray, np.ndarray]:
    """(V, A_s): an orthonormal basis V of {k^T x = 0} and A_s = V^T A_c V (2.84)-(2.85).

    Exact sliding dynamics for the design model, where k^T A_c = 0 so the surface is invariant.
    """
    k = np.asarray(design.k, dtype=float).reshape(1, -1)
    _, _, vh = np.linalg.svd(k)
    V = vh[1:].T
    return V, V.T @ design.Ac @ V


def closed_loop(A: np.ndarray, B: np.ndarray, design: SlidingModeDesign,
                gamma: float) -> np.ndarray:
    """A - B (K + gamma k^T): the closed loop with sector gain gamma."""
    gain = np.asarray(design.K, dtype=float) + gamma * np.asarray(design.k, dtype=float)
    return A - B.reshape(-1, 1) @ gain.reshape(1, -1)


def nominal_vertices(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign,
                     U0: float) -> list[Vertex]:
    """The two sector extremes at the nominal parameters and speed U0."""
    A, B = subsystem_matrices(lauv, subsystem, U0)
    g_lo, g_hi = sector_gains(design)
    return [Vertex(closed_loop(A, B, design, g), {"gamma": tag}, tag == "hi")
            for tag, g in (("lo", g_lo), ("hi", g_hi))]


def entry_intervals(lauv: LAUV, subsystem: Subsystem, U0: float, names: Sequence[str],
                    relative: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                              bool]:
    """Entry-wise bounds of A and B over derivatives in [1 - r, 1 + r] x nominal.

    Computed by exact enumeration of the vertices of the sub-box of derivatives that affect
    each entry (an affine function takes its extremes at vertices).  Returns (A_lo, A_hi,
    B_lo, B_hi, disjoint) where ``disjoint`` says that each derivative affects at most one
    entry, so that every vertex of the entry box is the image of a vertex of the derivative
    box (then the vertex matrices are realizable).
    """
    A0, B0 = subsystem_matrices(lauv, subsystem, U0)
    affects: dict[str, np.ndarray] = {}
    for name in names:
        A1, B1 = subsystem_matrices(lauv.scaled({name: 1.0 + relative}), subsystem, U0)
        affects[name] = np.concatenate([(A1 != A0).ravel(), (B1 != B0).ravel()])
    n_a = A0.size
    entries = np.concatenate([A0.ravel(), B0.ravel()])
    lo, hi = entries.copy(), entries.copy()
    disjoint = all(int(np.sum(m)) <= 1 for m in affects.values())
    for e in range(entries.size):
        group = [n for n in names if affects[n][e]]
        if not group:
            continue
        vals = []
        for signs in itertools.product((-1.0, 1.0), repeat=len(group)):
            factors = {n: 1.0 + s * relative for n, s in zip(group, signs)}
            A1, B1 = subsystem_matrices(lauv.scaled(factors), subsystem, U0)
            vals.append(np.concatenate([A1.ravel(), B1.ravel()])[e])
        lo[e], hi[e] = min(vals), max(vals)
    shape_a, shape_b = A0.shape, B0.shape
    return (lo[:n_a].reshape(shape_a), hi[:n_a].reshape(shape_a),
            lo[n_a:].reshape(shape_b), hi[n_a:].reshape(shape_b), disjoint)


def derivative_vertices(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign, U0: float,
                        names: Sequence[str] = HYDRODYNAMIC_DERIVATIVES,
                        relative: float = 0.2) -> list[Vertex]:
    """Vertices of the closed loop over the derivatives at +/- ``relative``, in canonical order."""
    if not 0 < relative < 1:
        raise ValueError("relative perturbation must be in (0, 1)")
    A_lo, A_hi, B_lo, B_hi, disjoint = entry_intervals(lauv, subsystem, U0, names, relative)
    lo = np.concatenate([A_lo.ravel(), B_lo.ravel()])
    hi = np.concatenate([A_hi.ravel(), B_hi.ravel()])
    varying = [e for e in range(lo.size) if hi[e] > lo[e]]
    g_lo, g_hi = sector_gains(design)
    n_a = A_lo.size
    out = []
    for gi, g in enumerate((g_lo, g_hi)):
        for bits in range(2 ** len(varying)):
            vals = lo.copy()
            for j, e in enumerate(varying):
                if (bits >> j) & 1:
                    vals[e] = hi[e]
            A = vals[:n_a].reshape(A_lo.shape)
            B = vals[n_a:].reshape(B_lo.shape)
            out.append(Vertex(closed_loop(A, B, design, g),
                              {"entries": bits, "gamma": "hi" if gi else "lo"},
                              realizable=bool(disjoint and gi == 1)))
    return out


def speed_polygon(u_lo: float, u_hi: float, knots: int = 6) -> tuple[np.ndarray,
                                                                        list[tuple[float, float]]]:
    """Knots t_0..t_N on [u_lo, u_hi] and the polygon vertices (U, mu) enclosing mu = U^2."""
    if not 0 < u_lo < u_hi:
        raise ValueError("speed range must satisfy 0 < low < high")
    t = np.linspace(u_lo, u_hi, knots + 1)
    t[0], t[-1] = u_lo, u_hi
    verts = [(float(t[0]), float(t[0] * t[0]))]
    for a, b in zip(t[:-1], t[1:]):
        verts.append((float(0.5 * (a + b)), float(a * b)))
    verts.append((float(t[-1]), float(t[-1] * t[-1])))
    return t, verts


def speed_vertices(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign,
                   u_lo: float = 0.6, u_hi: float = 2.0, knots: int = 6) -> list[Vertex]:
    """Vertices of the closed loop over the speed range, fixed gains (polygon in (U, U^2))."""
    _, poly = speed_polygon(u_lo, u_hi, knots)
    g_lo, g_hi = sector_gains(design)
    _, B1 = subsystem_matrices(lauv, subsystem, 1.0)
    out = []
    last = len(poly) - 1
    for gi, g in enumerate((g_lo, g_hi)):
        for pi, (U, mu) in enumerate(poly):
            A, _ = subsystem_matrices(lauv, subsystem, U)
            B = mu * B1          # B is proportional to U0 |U0|
            out.append(Vertex(closed_loop(A, B, design, g),
                              {"U": U, "mu": mu, "gamma": "hi" if gi else "lo"},
                              realizable=bool(gi == 1 and pi in (0, last))))
    return out


def speed_samples(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign,
                  u_lo: float = 0.6, u_hi: float = 2.0, n: int = 29) -> list[Vertex]:
    """Linearizations (gamma_hi) at sampled real speeds: used only to falsify, never to prove."""
    _, g_hi = sector_gains(design)
    out = []
    for U in np.linspace(u_lo, u_hi, n):
        A, B = subsystem_matrices(lauv, subsystem, float(U))
        out.append(Vertex(closed_loop(A, B, design, g_hi), {"U": float(U), "gamma": "hi"},
                          True))
    return out
