"""Matching condition (2.92) for the ocean current, and the cross-track sliding condition.

**Matching (2.86)-(2.93).** A disturbance x' = A x + B u + E d is matched when E = B Gamma for
some Gamma, i.e. range(E) is inside range(B): then the switching term of the sliding-mode law
can reject it.  We answer with a rank test and report the unmatched part, the residual of the
projection of E onto range(B), (I - B B^+) E.  A structural answer comes with it: the
generic (structural) rank of [B E] versus that of B, from the sparsity patterns.

**Where the current enters** (derived from the 6-DOF model by differentiation, not assumed):

* *relative-velocity states* (the model's own nu = nu_r, as in (5.37)-(5.41)): the dynamics
  (4.1) are written in nu_r and do not contain the current (constant, irrotational current,
  Fossen's Property 8.1); the current enters only the position kinematics (4.2),
  eta' = J (nu_r + nu_c), i.e. x' = u cos psi - v sin psi + Ucx, y' = ... + Ucy (5.37),
  z' = ... + Wcz.  So the steering states [v, r, psi] see no current (E = 0, vacuously
  matched); the cross-track error eps (the lateral position in the track frame) gets
  eps' = ... + Uc_perp, and depth z gets z' = ... + Wcz: both enter a row where B is zero,
  so they are **unmatched**;
* *ground-velocity states* (nu_g = nu_r + nu_c, the form used when velocities are measured
  over ground): then the current enters the dynamics rows through the relative-velocity
  damping, lift and Coriolis terms, E = -(d f / d nu_r) J1^T (plus d/dt nu_c, zero at the
  operating point), and the question is whether that column is parallel to B.

**Cross-track sliding (5.22)-(5.23).** The same grid + mean-value method as the autopilot
surfaces (:mod:`~hybridverify.certificates.sliding`), for sigma (5.29) of the local law
(:mod:`~hybridverify.certificates.crosstrack`) on the 6-DOF model, with the current components
in the box as a bounded (unmatched) disturbance.  The region is given in *surface coordinates*:
sigma itself is a box coordinate (the lateral position follows from it by inverting (5.29)),
so the region is the slab phi <= |sigma| <= sigma_max times a box of the other variables,
with the boundary layer excluded exactly.  (In state coordinates the thin layer |sigma| < phi
= 0.05 m/s^2 cuts every cell obliquely and the cells needed to resolve it grow like
(L extent / phi)^(d-1).)
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.certificates import crosstrack as ct
from hybridverify.certificates.cover import (CellEvaluation, CoverSettings, center_halfwidth,
                                             certify_box)
from hybridverify.certificates.sx_interval_eval import IntervalFunction
from hybridverify.certificates.sliding import (VARIABLES, SlidingResult, StateBox, _full_state,
                                               gains_record, verdict_from_cover)
from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.errors import InputError
from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.kinematics import rotation_rows
from hybridverify.vehicles.lauv import LAUV
from hybridverify.verdicts import Status, Verdict

CURRENT_NAMES = ("ucx", "vcy", "wcz")
# subsystem states as indices into the 12-state [eta; nu]; "crosstrack" adds the lateral
# position in the track frame (track along the x axis, so eps = y)
SUBSYSTEMS = {
    "steering": (("v", "r", "psi"), (7, 11, 5), 1),
    "crosstrack": (("v", "r", "psi", "eps"), (7, 11, 5, 1), 1),
    "diving": (("w", "q", "theta", "z"), (8, 10, 4, 2), 2),
}


def structural_rank(M: np.ndarray, tol: float = 0.0) -> int:
    """Generic rank of the sparsity pattern of M (maximum bipartite matching of non-zeros)."""
    M = np.atleast_2d(np.asarray(M, dtype=float))
    rows, cols = M.shape
    nz = [[j for j in range(cols) if abs(M[i, j]) > tol] for i in range(rows)]
    match_col: dict[int, int] = {}

    def augment(i: int, seen: set[int]) -> bool:
        for j in nz[i]:
            if j in seen:
                continue
            seen.add(j)
            if j not in match_col or augment(match_col[j], seen):
                match_col[j] = i
                return True
        return False

    return sum(1 for i in range(rows) if augment(i, set()))


def matching_condition(B: np.ndarray, E: np.ndarray, *, tol: float = 1e-9,
                       states: Sequence[str] | None = None,
                       disturbances: Sequence[str] | None = None) -> Verdict:
    """Is range(E) inside range(B)?  (2.92).  ``holds`` = matched, ``violated`` = unmatched.

    The margin is minus the relative norm of the unmatched part ||(I - B B^+) E|| / ||E||
    (0 when matched).  Details give the residual, Gamma = B^+ E, ranks and structural ranks.
    """
    B = np.atleast_2d(np.asarray(B, dtype=float))
    E = np.atleast_2d(np.asarray(E, dtype=float))
    if B.shape[0] != E.shape[0]:
        raise InputError("B and E must have the same number of rows")
    if not (np.all(np.isfinite(B)) and np.all(np.isfinite(E))):
        raise InputError("B and E must be finite")
    Bp = np.linalg.pinv(B)
    gamma = Bp @ E
    resid = E - B @ gamma
    e_norm = float(np.linalg.norm(E))
    r_norm = float(np.linalg.norm(resid))
    rank_b = int(np.linalg.matrix_rank(B))
    rank_be = int(np.linalg.matrix_rank(np.hstack([B, E]))) if e_norm > 0 else rank_b
    s_b = structural_rank(B)
    s_be = structural_rank(np.hstack([B, E]))
    col_res = [float(np.linalg.norm(resid[:, j])) for j in range(E.shape[1])]
    col_norm = [float(np.linalg.norm(E[:, j])) for j in range(E.shape[1])]
    details = {"B": B, "E": E, "Gamma": gamma, "residual": resid, "rank_B": rank_b,
               "rank_BE": rank_be, "structural_rank_B": s_b, "structural_rank_BE": s_be,
               "column_residual": col_res, "column_norm": col_norm}
    if states is not None:
        details["states"] = list(states)
    if disturbances is not None:
        details["disturbances"] = list(disturbances)
    if e_norm == 0.0:
        return Verdict(Status.HOLDS, 0.0, "the disturbance does not enter these states (E = 0): "
                       "matched vacuously", details)
    rel = r_norm / e_norm
    if rel <= tol:
        return Verdict(Status.HOLDS, 0.0, f"E is in the range of B (residual {rel:.2e}): matched "
                       "(2.92)", details)
    structural = ("structurally unmatched" if s_be > s_b else
                  "structurally matchable, numerically unmatched")
    return Verdict(Status.VIOLATED, -rel, f"unmatched (2.92): {100 * rel:.3g}% of E lies outside "
                   f"range(B) ({structural}; rank [B E] = {rank_be} > rank B = {rank_b})",
                   details)


def operating_point(lauv: LAUV, U0: float) -> tuple[list[float], list[float], list[float]]:
    """Straight, level flight at surge U0 (eta = 0), steady thrust, fins at zero."""
    eta = [0.0] * 6
    nu = [float(U0), 0.0, 0.0, 0.0, 0.0, 0.0]
    return eta, nu, [lauv.steady_thrust(U0), 0.0, 0.0]


def _symbolic_open_loop(lauv: LAUV, formulation: str):
    """(state, inputs, current, f): open-loop derivative in relative or ground velocities."""
    x = ca.SX.sym("x", 12)
    uin = ca.SX.sym("u", 3)
    vc = ca.SX.sym("vc", 3)
    xs = [x[i] for i in range(12)]
    eta, nu = xs[:6], xs[6:]
    cur = [vc[i] for i in range(3)]
    if formulation == "relative":
        ed, nd = lauv.rhs(eta, nu, [uin[i] for i in range(3)], cur)
        return x, uin, vc, ca.vertcat(*ed, *nd)
    if formulation != "ground":
        raise InputError(f"unknown formulation `{formulation}`", hint="relative or ground")
    R = rotation_rows(eta[3], eta[4], eta[5])
    nu_c = [S.dot([R[0][i], R[1][i], R[2][i]], cur) for i in range(3)]
    nu_r = [nu[i] - nu_c[i] for i in range(3)] + nu[3:]
    ed, nd = lauv.rhs(eta, nu_r, [uin[i] for i in range(3)], cur)
    nu_c_vec = ca.vertcat(*nu_c)
    eta_vec = ca.vertcat(*eta)
    nu_c_dot = ca.jtimes(nu_c_vec, eta_vec, ca.vertcat(*ed))
    nd_g = [nd[i] + nu_c_dot[i] for i in range(3)] + nd[3:]
    return x, uin, vc, ca.vertcat(*ed, *nd_g)


@dataclass(frozen=True)
class Linearization:
    """Rows of one subsystem: x' = A x + B u + E d at the operating point."""

    subsystem: str
    formulation: str
    states: tuple[str, ...]
    B: np.ndarray
    E: np.ndarray
    U0: float


def current_linearization(lauv: LAUV, subsystem: str, U0: float, *,
                          formulation: str = "relative") -> Linearization:
    """B (fin column) and E (current columns [Ucx, Vcy, Wcz]) of a subsystem, by exact
    differentiation of the 6-DOF model at straight level flight (track along x)."""
    if subsystem not in SUBSYSTEMS:
        raise InputError(f"unknown subsystem `{subsystem}`", hint=", ".join(SUBSYSTEMS))
    states, rows, fin = SUBSYSTEMS[subsystem]
    x, uin, vc, f = _symbolic_open_loop(lauv, formulation)
    fr = ca.vertcat(*[f[i] for i in rows])
    jac = ca.Function("current_jacobian", [x, uin, vc], [ca.jacobian(fr, uin), ca.jacobian(fr, vc)])
    eta, nu, inputs = operating_point(lauv, U0)
    Ju, Jc = jac(np.array(eta + nu), np.array(inputs), np.zeros(3))
    B = np.asarray(Ju)[:, [fin]]
    E = np.asarray(Jc)
    E[np.abs(E) < 1e-15] = 0.0
    return Linearization(subsystem, formulation, states, B, E, float(U0))


def check_current_matching(lauv: LAUV | None = None, U0: float = 1.5, *,
                           tol: float = 1e-9) -> dict[str, Verdict]:
    """Matching condition (2.92) of the current for each subsystem and formulation."""
    lauv = lauv or LAUV()
    out = {}
    for formulation in ("relative", "ground"):
        for sub in SUBSYSTEMS:
            lin = current_linearization(lauv, sub, U0, formulation=formulation)
            out[f"{sub}.{formulation}"] = matching_condition(
                lin.B, lin.E, tol=tol, states=lin.states, disturbances=CURRENT_NAMES)
    return out


# -- cross-track sliding condition -------------------------------------------------------------

CROSSTRACK_BOX_VARIABLES = ("sigma", "psi", "u", "v", "r", "phi", "p", "ucx", "vcy", "wcz")


@dataclass(frozen=True)
class CrossTrackModel:
    """sigma' of the cross-track law on the 6-DOF closed loop, in surface coordinates.

    The box coordinates are sigma itself and the other boxed variables; the lateral position
    is recovered from them, y = -eps, eps = (sigma + U r cos psi_c + lambda1 U sin psi_c) /
    lambda2 (5.29) (track along +x).  Outputs [sigma, sigma'].
    """

    names: tuple[str, ...]
    pinned: dict[str, float]
    gains: ct.CrossTrackGains
    function: ca.Function

    def values(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        s, sd = self.function.map(pts.shape[0])(pts.T)
        return np.asarray(s).ravel(), np.asarray(sd).ravel()


def crosstrack_model(autopilot: LAUVAutopilot, box: StateBox,
                     gains: ct.CrossTrackGains = ct.CrossTrackGains(),
                     depth_ref: float = 0.0, surge_ref: float | None = None) -> CrossTrackModel:
    """Track along the x axis (psi_trk = 0, eps = -y); rudder (5.28) saturated; speed and
    depth autopilots as in the regulation layer; the current is a boxed or pinned variable."""
    for name in box.names:
        if name not in CROSSTRACK_BOX_VARIABLES:
            raise InputError(f"`{name}` cannot be boxed in the cross-track check",
                             hint="box " + ", ".join(CROSSTRACK_BOX_VARIABLES))
    for name in ("sigma", "u", "v", "r"):
        if name not in box.names:
            raise InputError(f"the cross-track box must bound `{name}`")
    lauv = autopilot.vehicle
    surge_ref = autopilot.gains.design_speed if surge_ref is None else float(surge_ref)
    yaw = ct.yaw_coefficients(lauv)
    Z = ca.SX.sym("z", len(VARIABLES))
    zs = [Z[i] for i in range(len(VARIABLES))]
    eta, nu, cur = zs[:6], zs[6:12], zs[12:]
    eps = ct.crosstrack_error(eta[0], eta[1], (1.0, 0.0), 0.0)
    psi_cte = ct.heading_error(eta[5], 0.0, nu[0], nu[1])
    U = ct.speed(nu[0], nu[1])
    sigma = ct.surface(eps, psi_cte, nu[5], U, gains)
    delta = ct.rudder(eps, psi_cte, nu[5], nu[1], U, yaw.at(nu[0]), gains)
    refs = References(psi=0.0, depth=depth_ref, surge=surge_ref, rudder=delta)
    inputs, _ = autopilot.inputs(eta, nu, refs)
    ed, nd = lauv.rhs(eta, nu, inputs, cur)
    f = ca.vertcat(*ed, *nd, 0.0, 0.0, 0.0)
    sdot = ca.jtimes(sigma, Z, f)
    pinned = box.pinned({"u": surge_ref, "z": depth_ref})
    pinned.pop("y", None)
    X = ca.SX.sym("x", len(box.names))
    xs = {n: X[i] for i, n in enumerate(box.names)}
    # y from the coordinates: invert (5.29) for eps
    val = {v: xs[v] if v in xs else pinned[v] for v in VARIABLES if v != "y"}
    pc = ct.heading_error(val["psi"], 0.0, val["u"], val["v"])
    Uv = ct.speed(val["u"], val["v"])
    eps_x = (xs["sigma"] + Uv * val["r"] * ca.cos(pc) + gains.lambda1 * Uv * ca.sin(pc)
             ) / gains.lambda2
    full = [(-eps_x if v == "y" else val[v]) for v in VARIABLES]
    s_x, sd_x = ca.substitute([sigma, sdot], [Z], [ca.vertcat(*full)])
    return CrossTrackModel(box.names, pinned, gains,
                           ca.Function("crosstrack_sigma", [X], [s_x, sd_x]))


def crosstrack_slab(trim: dict[str, float], side: int, half_widths: dict[str, float], *,
                    sigma_max: float, gains: ct.CrossTrackGains = ct.CrossTrackGains(),
                    digits: int = 4) -> StateBox:
    """The slab phi <= side * sigma <= sigma_max times trim +/- half-widths of the others."""
    from hybridverify.certificates.sliding import box_around

    for name in ("y", "sigma"):
        if name in half_widths:
            raise InputError(f"`{name}` cannot be given a half-width: sigma is the slab "
                             "coordinate and y follows from it")
    base = box_around(trim, half_widths, digits)
    lo, hi = (gains.phi, sigma_max) if side > 0 else (-sigma_max, -gains.phi)
    fixed = {k: v for k, v in base.fixed.items() if k != "y"}
    return StateBox({"sigma": (lo, hi), **base.bounds}, fixed=fixed)


def check_crosstrack_sliding(autopilot: LAUVAutopilot, box: StateBox, *, eta_c: float,
                             gains: ct.CrossTrackGains = ct.CrossTrackGains(),
                             depth_ref: float = 0.0, surge_ref: float | None = None,
                             settings: CoverSettings = CoverSettings()) -> SlidingResult:
    """Sliding condition (5.23) for sigma (5.29) on the slab of ``box`` (sigma a coordinate),
    with the current components in the box as a bounded disturbance."""
    if not (np.isfinite(eta_c) and eta_c > 0):
        raise InputError(f"eta_c must be positive, got {eta_c}")
    surge_ref = autopilot.gains.design_speed if surge_ref is None else float(surge_ref)
    model = crosstrack_model(autopilot, box, gains, depth_ref, surge_ref)
    lo_u = box.bounds["u"][0]
    if lo_u <= 0:
        raise InputError("the cross-track box needs u > 0 (sideslip atan2(v, u))")
    vmax = max(abs(v) for v in box.bounds["v"])
    psi_b = box.bounds["psi"] if "psi" in box.bounds else (model.pinned["psi"],) * 2
    if max(abs(p) for p in psi_b) + np.arctan(vmax / lo_u) >= np.pi:
        raise InputError("psi_cte must stay inside (-pi, pi) over the box")
    fun = IntervalFunction(model.function)
    names = box.names
    j_sigma = names.index("sigma")

    def evaluate(lo: np.ndarray, hi: np.ndarray) -> CellEvaluation:
        c, h = center_halfwidth(lo, hi)
        at_c = fun(c, c, gradient=False)
        over = fun(lo, hi, gradient=True)
        spread = np.zeros_like(h)
        spread[:, j_sigma] = h[:, j_sigma]
        return CellEvaluation(s_center=c[:, j_sigma], s_lo=lo[:, j_sigma],
                              s_hi=hi[:, j_sigma], s_spread=spread, sdot_lo=at_c.lo[1],
                              sdot_hi=at_c.hi[1], grad=over.gradient_bound(1))

    cv = certify_box(evaluate, names, box.lower, box.upper, box.base_grid, rate=float(eta_c),
                     layer=gains.phi, settings=settings)
    verdict = verdict_from_cover(cv, "cross-track surface")
    references = {"psi_trk": 0.0, "depth": float(depth_ref), "surge": surge_ref}
    g = gains_record(autopilot, References(psi=0.0, depth=depth_ref, surge=surge_ref))
    g["crosstrack"] = gains.to_dict()
    return SlidingResult(verdict, "crosstrack", box, model.pinned, references, float(eta_c),
                         gains.phi, cv, g)
