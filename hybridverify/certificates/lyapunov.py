"""Quadratic stability with decay rate alpha by LMIs, (2.62)-(2.63), solved with cvxpy + Clarabel.

V(x) = x^T P x is a common Lyapunov function with decay rate alpha for the matrices A_i when

    P > 0,     A_i^T P + P A_i + 2 alpha P <= 0     for every vertex A_i,

so V' <= -2 alpha V along x' = A(t) x for any A(t) in the convex hull of the vertices
(Lyapunov's direct method, Theorems 4-5).  We bisect on alpha for the largest rate the solver
certifies.  The solver is not trusted: each returned P is checked with numpy eigenvalues
(P's smallest eigenvalue > 0, every LMI's largest eigenvalue <= 0); a P that fails the check
counts as infeasible.  Constraints carry a small margin (P >= I, LMI <= -margin I) so that the
solver's tolerance does not decide the check.

Verdicts: ``holds`` when some alpha > ``min_alpha`` is certified (margin alpha - min_alpha);
``violated`` when a realizable matrix (the linearization at a real parameter point) has an
eigenvalue with non-negative real part (then no Lyapunov function exists: Lyapunov's indirect
method); ``unknown`` when the LMI is infeasible but no such matrix was found (a common
quadratic P may not exist although each matrix is stable, or the over-approximation of the
polytope is too loose).  Infeasibility is never an exception.

``certify_designs`` builds the claims of the certificate: for the steering and diving designs,
the reduced sliding dynamics (nominal) and the full closed loop with the sector gain,
nominal, over the hydrodynamic derivatives at +/-20 % and over the speed range 0.6-2.0 m/s
(:mod:`~hybridverify.certificates.polytopes`).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, field

import cvxpy as cp
import numpy as np

from hybridverify.certificates import polytopes as poly
from hybridverify.certificates.polytopes import Subsystem, Vertex
from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.control.smc import SlidingModeDesign
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES, LAUV
from hybridverify.verdicts import Status, Verdict


@dataclass(frozen=True)
class LMICheck:
    """Eigenvalue check of a candidate P (numpy, independent of the solver)."""

    ok: bool
    min_eig_P: float
    max_eig_lmi: float


#: The float slack of the eigenvalue check relative to n ||L||_F (the checker's own copy is
#: certificates/checker/lmi_claims.py EIG_SLACK; the two are kept equal by a test).
EIG_SLACK = 64.0 * np.finfo(float).eps


def check_lyapunov(P: np.ndarray, vertices: Sequence[np.ndarray], alpha: float) -> LMICheck:
    """P symmetric with eig(P) > 0 and eig(A^T P + P A + 2 alpha P) <= 0 for each vertex."""
    P = np.asarray(P, dtype=float)
    if P.ndim != 2 or P.shape[0] != P.shape[1] or not np.all(np.isfinite(P)):
        return LMICheck(False, float("nan"), float("nan"))
    if not np.array_equal(P, P.T):
        return LMICheck(False, float("nan"), float("nan"))
    try:
        return _eigen_check(P, vertices, alpha)
    except np.linalg.LinAlgError:           # eigvalsh did not converge (e.g. a huge P)
        return LMICheck(False, float("nan"), float("inf"))


def _eigen_check(P: np.ndarray, vertices: Sequence[np.ndarray], alpha: float) -> LMICheck:
    eig_p = np.linalg.eigvalsh(P)
    min_p = float(eig_p.min())
    worst = -np.inf
    ok = bool(np.all(np.isfinite(eig_p)) and min_p > 0.0)
    for A in vertices:
        L = A.T @ P + P @ A + 2.0 * alpha * P
        L = 0.5 * (L + L.T)
        if not np.all(np.isfinite(L)):     # an overflowing L must fail, not be skipped by max
            return LMICheck(False, min_p, float("inf"))
        eig = np.linalg.eigvalsh(L)
        if not np.all(np.isfinite(eig)):
            return LMICheck(False, min_p, float("inf"))
        top = float(eig.max())
        worst = max(worst, top)
        # the checker's float slack (checker/lmi_claims.py EIG_SLACK), so that what passes
        # here passes there
        ok = ok and top + EIG_SLACK * P.shape[0] * float(np.linalg.norm(L)) <= 0.0
    return LMICheck(ok, min_p, float(worst))


@dataclass
class DecayLMI:
    """The LMI family in alpha, compiled once (alpha is a cvxpy parameter)."""

    vertices: list[np.ndarray]
    margin: float = 1e-7

    def __post_init__(self) -> None:
        n = self.vertices[0].shape[0]
        self.P = cp.Variable((n, n), symmetric=True)
        self.alpha = cp.Parameter(nonneg=True)
        eye = np.eye(n)
        cons = [self.P >> eye]
        for A in self.vertices:
            cons.append(A.T @ self.P + self.P @ A + 2 * self.alpha * self.P
                        << -self.margin * eye)
        self.problem = cp.Problem(cp.Minimize(cp.trace(self.P)), cons)

    def solve(self, alpha: float) -> np.ndarray | None:
        """A P that passes the eigenvalue check at ``alpha``, or None."""
        self.alpha.value = float(alpha)
        try:
            with warnings.catch_warnings():
                # "solution may be inaccurate": the eigenvalue check below decides
                warnings.simplefilter("ignore")
                self.problem.solve(solver=cp.CLARABEL)
        except (cp.error.SolverError, ValueError, ArithmeticError):
            return None
        if self.P.value is None:
            return None
        P = np.asarray(self.P.value, dtype=float)
        P = 0.5 * (P + P.T)
        if not check_lyapunov(P, self.vertices, alpha).ok:
            return None
        return P


@dataclass
class LyapunovResult:
    """Largest certified decay rate, its P, and the verdict."""

    verdict: Verdict
    alpha: float | None
    P: np.ndarray | None
    vertices: list[Vertex]
    alpha_upper: float
    check: LMICheck | None = None
    counterexample: dict | None = None
    iterations: int = 0
    from_cache: bool = False          # alpha and P came from the solution cache (re-checked)
    cache_key: str | None = None      # the solution cache's key of this bisection, if asked


def spectral_abscissa(A: np.ndarray) -> float:
    return float(np.max(np.linalg.eigvals(A).real))


def max_decay_rate(vertices: Sequence[Vertex], *, min_alpha: float = 0.0,
                   rel_tol: float = 1e-3, max_iter: int = 30, margin: float = 1e-7,
                   falsifiers: Sequence[Vertex] = (), cache: bool = False) -> LyapunovResult:
    """Bisection on alpha for the LMI (2.62)-(2.63) over ``vertices``.

    ``falsifiers``: extra realizable matrices (e.g. linearizations at sampled parameters)
    examined only to find an instability, never used to prove anything.
    ``cache``: take the bisection's answer (alpha, P) from the on-disk solution cache when an
    entry for exactly these inputs passes the eigenvalue check, and store a fresh one
    (:mod:`hybridverify.certificates.solution_cache`; the result's ``from_cache`` says which).
    The falsifiers, the upper bound and the verdict are always computed here.
    """
    vertices = list(vertices)
    if not vertices:
        raise ValueError("need at least one vertex matrix")
    mats = [np.asarray(v.A, dtype=float) for v in vertices]
    for cand in list(vertices) + list(falsifiers):
        if cand.realizable and spectral_abscissa(cand.A) >= 0.0:
            ce = {"label": cand.label, "spectral_abscissa": spectral_abscissa(cand.A)}
            return LyapunovResult(
                Verdict(Status.VIOLATED, -spectral_abscissa(cand.A),
                        "a realizable closed-loop matrix has an eigenvalue with Re >= 0 "
                        f"({ce['spectral_abscissa']:.4g}): no Lyapunov function exists",
                        {"counterexample": ce}),
                None, None, vertices, 0.0, counterexample=ce)
    upper = min(-spectral_abscissa(A) for A in mats)   # alpha < -max Re(eig) for each vertex
    if upper <= min_alpha:
        return LyapunovResult(Verdict(Status.UNKNOWN, None, f"a vertex matrix has spectral "
                                      f"abscissa {-upper:.4g} >= -{min_alpha:g}: no decay rate "
                                      f"above {min_alpha:g} can be certified on this polytope",
                                      {"alpha_upper": upper}), None, None, vertices, upper)
    key = None
    if cache:
        from hybridverify.certificates import solution_cache
        key = solution_cache.solution_key(mats, min_alpha=min_alpha, rel_tol=rel_tol,
                                          max_iter=max_iter, margin=margin)
        found = solution_cache.load(key, mats[0].shape[0])
        if found is not None and min_alpha < found.alpha < upper \
                and check_lyapunov(found.P, mats, found.alpha).ok:
            return _certified(found.alpha, found.P, mats, vertices, upper, found.iterations,
                              min_alpha, from_cache=True, cache_key=key)
    lmi = DecayLMI(mats, margin)
    P0 = lmi.solve(min_alpha)
    it = 1
    if P0 is None:
        return LyapunovResult(Verdict(Status.UNKNOWN, None, "the LMI is infeasible at alpha = "
                                      f"{min_alpha:g} (or its solution failed the eigenvalue "
                                      "check): no common quadratic Lyapunov function found",
                                      {"alpha_upper": upper}), None, None, vertices, upper,
                              iterations=it)
    lo, hi, best = min_alpha, upper, P0
    while hi - lo > rel_tol * hi and it < max_iter:
        mid = 0.5 * (lo + hi)
        P = lmi.solve(mid)
        it += 1
        if P is None:
            hi = mid
        else:
            lo, best = mid, P
    if lo <= min_alpha:
        chk = check_lyapunov(best, mats, lo)
        return LyapunovResult(Verdict(Status.UNKNOWN, None, f"only alpha = {lo:g} certified, not "
                                      f"above {min_alpha:g}", {"alpha_upper": upper}),
                              None, None, vertices, upper, chk, iterations=it)
    if key is not None:
        from hybridverify.certificates import solution_cache
        solution_cache.store(key, solution_cache.Solution(lo, best, it))
    return _certified(lo, best, mats, vertices, upper, it, min_alpha, cache_key=key)


def _certified(alpha: float, P: np.ndarray, mats: list[np.ndarray], vertices: list[Vertex],
               upper: float, iterations: int, min_alpha: float,
               from_cache: bool = False, cache_key: str | None = None) -> LyapunovResult:
    """The ``holds`` result of a P certified at rate alpha (its eigenvalue check recomputed)."""
    chk = check_lyapunov(P, mats, alpha)
    verdict = Verdict(Status.HOLDS, alpha - min_alpha,
                      f"common quadratic Lyapunov function with decay rate alpha = {alpha:.6g} "
                      f"on {len(mats)} vertex matrices (upper bound {upper:.6g})",
                      {"alpha": alpha, "alpha_upper": upper, "min_eig_P": chk.min_eig_P,
                       "max_eig_lmi": chk.max_eig_lmi})
    return LyapunovResult(verdict, alpha, P, vertices, upper, chk, iterations=iterations,
                          from_cache=from_cache, cache_key=cache_key)


# -- the claims of the certificate ----------------------------------------------------------

@dataclass
class LyapunovClaim:
    """One Lyapunov claim: what was certified and the data a checker needs."""

    name: str
    subsystem: Subsystem
    dynamics: str                     # "sliding_reduced" | "closed_loop_sector"
    uncertainty: dict
    design: SlidingModeDesign
    result: LyapunovResult
    basis: np.ndarray | None = None
    design_speed: float = 1.5
    extra: dict = field(default_factory=dict)

    def claim_data(self) -> dict:
        r = self.result
        d = self.design
        return {
            "subsystem": self.subsystem, "dynamics": self.dynamics,
            "uncertainty": self.uncertainty, "design_speed": float(self.design_speed),
            "gains": {"K": [float(x) for x in d.K], "k": [float(x) for x in d.k],
                      "eta": d.eta, "phi": d.phi,
                      "poles": [[complex(p).real, complex(p).imag] for p in d.poles]},
            "basis": None if self.basis is None else self.basis.tolist(),
            "vertices": [np.asarray(v.A).tolist() for v in r.vertices],
            "P": None if r.P is None else r.P.tolist(),
            "alpha": r.alpha,
            "alpha_upper": r.alpha_upper,
            "min_eig_P": None if r.check is None or r.P is None else r.check.min_eig_P,
            "max_eig_lmi": None if r.check is None or r.P is None else r.check.max_eig_lmi,
            "counterexample": r.counterexample,
        }


def derivative_falsifiers(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign,
                          U0: float, names: Sequence[str], relative: float,
                          limit: int = 4096) -> list[Vertex]:
    """Linearizations (upper sector gain) at the vertices of the derivative box (falsification)."""
    A0, B0 = poly.subsystem_matrices(lauv, subsystem, U0)
    relevant = []
    for n in names:
        A1, B1 = poly.subsystem_matrices(lauv.scaled({n: 1.0 + relative}), subsystem, U0)
        if not (np.array_equal(A1, A0) and np.array_equal(B1, B0)):
            relevant.append(n)
    if 2 ** len(relevant) > limit:
        return []
    _, g_hi = poly.sector_gains(design)
    out = []
    for signs in itertools.product((-1.0, 1.0), repeat=len(relevant)):
        factors = {n: 1.0 + s * relative for n, s in zip(relevant, signs)}
        A, B = poly.subsystem_matrices(lauv.scaled(factors), subsystem, U0)
        out.append(Vertex(poly.closed_loop(A, B, design, g_hi),
                          {"factors": factors, "U0": U0, "gamma": "hi"}, True))
    return out


def certify_design(lauv: LAUV, subsystem: Subsystem, design: SlidingModeDesign, U0: float, *,
                   relative: float = 0.2, speed_range: tuple[float, float] = (0.6, 2.0),
                   speed_knots: int = 6, names: Sequence[str] = HYDRODYNAMIC_DERIVATIVES,
                   cache: bool = False) -> list[LyapunovClaim]:
    """The four Lyapunov claims of one design (reduced nominal; closed loop nominal,
    derivatives +/- relative, speed range); ``cache``: see :func:`max_decay_rate`."""
    claims = []
    V, As = poly.reduced_sliding_matrix(design)
    res = max_decay_rate([Vertex(As, {"reduced": True}, True)], cache=cache)
    claims.append(LyapunovClaim(f"lyapunov.{subsystem}.sliding_nominal", subsystem,
                                "sliding_reduced", {"type": "nominal", "U0": U0}, design, res,
                                basis=V, design_speed=U0))
    res = max_decay_rate(poly.nominal_vertices(lauv, subsystem, design, U0), cache=cache)
    claims.append(LyapunovClaim(f"lyapunov.{subsystem}.closed_loop_nominal", subsystem,
                                "closed_loop_sector", {"type": "nominal", "U0": U0}, design,
                                res, design_speed=U0))
    verts = poly.derivative_vertices(lauv, subsystem, design, U0, names, relative)
    fals = derivative_falsifiers(lauv, subsystem, design, U0, names, relative)
    res = max_decay_rate(verts, falsifiers=fals, cache=cache)
    claims.append(LyapunovClaim(f"lyapunov.{subsystem}.closed_loop_derivatives", subsystem,
                                "closed_loop_sector",
                                {"type": "derivatives", "U0": U0, "names": list(names),
                                 "relative": relative}, design, res, design_speed=U0))
    lo, hi = speed_range
    verts = poly.speed_vertices(lauv, subsystem, design, lo, hi, speed_knots)
    fals = poly.speed_samples(lauv, subsystem, design, lo, hi)
    res = max_decay_rate(verts, falsifiers=fals, cache=cache)
    knots, _ = poly.speed_polygon(lo, hi, speed_knots)
    claims.append(LyapunovClaim(f"lyapunov.{subsystem}.closed_loop_speed", subsystem,
                                "closed_loop_sector",
                                {"type": "speed", "range": [lo, hi],
                                 "knots": [float(t) for t in knots]}, design, res,
                                design_speed=U0))
    return claims


def certify_autopilot(autopilot: LAUVAutopilot | None = None, **kwargs) -> list[LyapunovClaim]:
    """Lyapunov claims for the steering and diving designs of the autopilot."""
    ap = autopilot or LAUVAutopilot()
    U0 = ap.gains.design_speed
    return (certify_design(ap.vehicle, "steering", ap.steering, U0, **kwargs)
            + certify_design(ap.vehicle, "diving", ap.diving, U0, **kwargs))
