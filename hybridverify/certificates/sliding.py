"""Sliding and reaching conditions (2.69)-(2.70), (2.79)-(2.80) on the nonlinear 6-DOF LAUV.

For the autopilot's steering surface s = k^T [v, r, psi - psi_ref] and diving surface
s = k^T [w, q, theta, z - z_ref] (2.76), (5.42)-(5.44), we check

    (1/2) d/dt s^2 <= -eta_c |s|       wherever |s| >= phi                           (2.69)

over a declared state box, where ds/dt is the chain rule of s through the full 6-DOF model
(4.1)-(4.2) driven by the *saturated* autopilot (rudder, stern plane and speed laws together),
not through the linear design model.  ``eta_c`` is the reaching rate being certified; it need
not equal the design gain eta, and with the fins at +/-20 degrees it cannot: outside the
boundary layer the fin saturates and the rate is bounded by about k^T B delta_max.

Soundness (see :mod:`~hybridverify.certificates.cover`): the box is tiled by cells; on each,
the mean-value inequality with an interval enclosure of the gradient of ds/dt
(:mod:`~hybridverify.certificates.sx_interval_eval`) bounds the condition over the whole cell.  The
verdict is ``holds`` only when every cell is certified or lies inside the boundary layer;
``unknown`` with the covered fraction when the refinement budget ran out; ``violated`` with the
state when a cell centre surely breaks the condition.

The box is over named variables (``VARIABLES``); the others are pinned at ``fixed`` values
(0 unless given; the surge defaults to the speed reference).  The claim is exactly: for every
state in the product of the box intervals and the pinned values, the condition holds.

Reaching time (2.70): ``check_reaching_time`` tests a trace of s against the bound implied by
the certified rate, t_reach <= (|s(0)| - phi)/eta_c (the printed |s(0)|/eta is the phi = 0 case).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Literal

import casadi as ca
import numpy as np

from hybridverify.certificates.cover import (CellEvaluation, CoverResult, CoverSettings,
                                             center_halfwidth, certify_box)
from hybridverify.certificates.sx_interval_eval import IntervalFunction
from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.errors import InputError
from hybridverify.verdicts import Status, Verdict

VARIABLES: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
                              "ucx", "vcy", "wcz")
# a surface value used as a box coordinate (the cross-track check boxes sigma instead of y)
SURFACE_COORDINATE = "sigma"
BOX_ORDER: tuple[str, ...] = (SURFACE_COORDINATE,) + VARIABLES
Surface = Literal["steering", "diving"]
# indices into the 12-state [eta; nu] of each subsystem's states, in design order
SUBSYSTEM_STATES = {"steering": (7, 11, 5), "diving": (8, 10, 4, 2)}


@dataclass(frozen=True)
class StateBox:
    """A box of named variables around an operating point (SI units, radians).

    ``bounds``: {name: (low, high)} for the boxed variables; ``fixed``: values of others
    (default 0); ``grid``: base grid divisions per boxed variable (default 1).
    """

    bounds: Mapping[str, tuple[float, float]]
    fixed: Mapping[str, float] = field(default_factory=dict)
    grid: Mapping[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for name, pair in self.bounds.items():
            if name not in BOX_ORDER:
                raise InputError(f"unknown state variable `{name}`", location="box",
                                 hint="variables: " + ", ".join(BOX_ORDER))
            lo, hi = (float(v) for v in pair)
            if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
                raise InputError(f"box bounds of `{name}` must be finite with low < high, "
                                 f"got ({lo}, {hi})", location="box")
        for name, val in self.fixed.items():
            if name not in VARIABLES:
                raise InputError(f"unknown state variable `{name}`", location="fixed")
            if name in self.bounds:
                raise InputError(f"`{name}` is both boxed and fixed", location="fixed")
            if not np.isfinite(float(val)):
                raise InputError(f"fixed value of `{name}` must be finite", location="fixed")
        for name, n in self.grid.items():
            if name not in self.bounds or int(n) < 1:
                raise InputError(f"grid entry `{name}` must name a boxed variable, n >= 1",
                                 location="grid")

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(v for v in BOX_ORDER if v in self.bounds)

    @property
    def lower(self) -> tuple[float, ...]:
        return tuple(float(self.bounds[n][0]) for n in self.names)

    @property
    def upper(self) -> tuple[float, ...]:
        return tuple(float(self.bounds[n][1]) for n in self.names)

    @property
    def base_grid(self) -> tuple[int, ...]:
        return tuple(int(self.grid.get(n, 1)) for n in self.names)

    def pinned(self, defaults: Mapping[str, float]) -> dict[str, float]:
        """Values of the variables that are not boxed."""
        out = {}
        for v in VARIABLES:
            if v not in self.bounds:
                out[v] = float(self.fixed.get(v, defaults.get(v, 0.0)))
        return out

    def to_dict(self) -> dict:
        return {"names": list(self.names), "lower": list(self.lower), "upper": list(self.upper),
                "grid": list(self.base_grid)}


def _full_state(names: Sequence[str], X: ca.SX, pinned: Mapping[str, float]) -> list:
    idx = {n: i for i, n in enumerate(names)}
    return [X[idx[v]] if v in idx else float(pinned[v]) for v in VARIABLES]


def symbolic_closed_loop(autopilot: LAUVAutopilot, refs: References
                         ) -> tuple[ca.SX, ca.SX, list, dict]:
    """(Z, f(Z), inputs, signals): the 6-DOF closed loop under the saturated autopilot on the
    15 variables Z = [eta; nu; current] (current constant), symbolic."""
    Z = ca.SX.sym("z", len(VARIABLES))
    zs = [Z[i] for i in range(len(VARIABLES))]
    eta, nu, cur = zs[:6], zs[6:12], zs[12:]
    inputs, signals = autopilot.inputs(eta, nu, refs)
    eta_dot, nu_dot = autopilot.vehicle.rhs(eta, nu, inputs, cur)
    f = ca.vertcat(*eta_dot, *nu_dot, 0.0, 0.0, 0.0)
    return Z, f, inputs, signals


@dataclass(frozen=True)
class SurfaceModel:
    """s(x) and ds/dt(x) of a surface as a function of the boxed variables (symbolic)."""

    names: tuple[str, ...]
    pinned: dict[str, float]
    function: ca.Function         # x_box -> [s, sdot]

    @cached_property
    def interval(self) -> IntervalFunction:
        return IntervalFunction(self.function)

    def values(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Float (s, sdot) at points (N, d)."""
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        fm = self.function.map(pts.shape[0])
        s, sd = fm(pts.T)
        return np.asarray(s).ravel(), np.asarray(sd).ravel()

    def evaluate_cells(self, lo: np.ndarray, hi: np.ndarray) -> CellEvaluation:
        """Interval data of each cell for :func:`certify_box`."""
        c, h = center_halfwidth(lo, hi)
        at_c = self.interval(c, c, gradient=False)
        over = self.interval(lo, hi, gradient=True)
        gs = over.gradient_bound(0)
        spread = gs * h
        ds = np.sum(spread, axis=1)
        s_lo = np.maximum(at_c.lo[0] - ds, over.lo[0])
        s_hi = np.minimum(at_c.hi[0] + ds, over.hi[0])
        return CellEvaluation(s_center=0.5 * (at_c.lo[0] + at_c.hi[0]), s_lo=s_lo, s_hi=s_hi,
                              s_spread=spread, sdot_lo=at_c.lo[1], sdot_hi=at_c.hi[1],
                              grad=over.gradient_bound(1))


def _default_refs(autopilot: LAUVAutopilot) -> References:
    return References(psi=0.0, depth=0.0, surge=autopilot.gains.design_speed)


def surface_model(autopilot: LAUVAutopilot, surface: Surface, box: StateBox,
                  refs: References | None = None) -> SurfaceModel:
    """s and its derivative along the 6-DOF closed loop (2.79), as functions of the box."""
    if surface not in SUBSYSTEM_STATES:
        raise InputError(f"unknown surface `{surface}`", hint="steering or diving")
    refs = refs or _default_refs(autopilot)
    Z, f, _, signals = symbolic_closed_loop(autopilot, refs)
    s = signals["s_steer"] if surface == "steering" else signals["s_dive"]
    sdot = ca.jtimes(s, Z, f)
    names = box.names
    if SURFACE_COORDINATE in names:
        raise InputError("the autopilot surfaces are checked on state boxes; `sigma` is the "
                         "cross-track coordinate")
    pinned = box.pinned({"u": float(refs.surge)})
    X = ca.SX.sym("x", len(names))
    sub = ca.vertcat(*_full_state(names, X, pinned))
    s_x, sdot_x = ca.substitute([s, sdot], [Z], [sub])
    fun = ca.Function(f"{surface}_surface", [X], [s_x, sdot_x])
    return SurfaceModel(names, pinned, fun)


def _speed_used(autopilot: LAUVAutopilot, refs: References) -> float:
    """The design speed of the laws the autopilot applies for these references (gain
    scheduling, when the autopilot has it, picks it from the commanded surge)."""
    sched = getattr(autopilot, "scheduled_speed", None)
    return float(sched(refs.surge)) if sched is not None else float(
        autopilot.gains.design_speed)


def _designs(autopilot: LAUVAutopilot, speed: float):
    at_s = getattr(autopilot, "steering_at", None)
    at_d = getattr(autopilot, "diving_at", None)
    if at_s is not None and at_d is not None:
        return at_s(speed), at_d(speed)
    return autopilot.steering, autopilot.diving


def gains_record(autopilot: LAUVAutopilot, refs: References | None = None) -> dict:
    """The controller data a checker needs to re-evaluate the autopilot laws (5.42)-(5.44):
    the designs in use for ``refs`` (the design speed, K, k, eta, phi, poles and k^T c, the
    cancelled constant term of the diving model), and the speed law."""
    refs = refs or _default_refs(autopilot)
    g = autopilot.gains
    speed = _speed_used(autopilot, refs)
    steering, diving = _designs(autopilot, speed)

    def design(d):
        kc = float(getattr(d, "kc", 0.0))
        return {"K": [float(v) for v in d.K], "k": [float(v) for v in d.k],
                "eta": float(d.eta), "phi": float(d.phi), "kc": kc,
                "poles": [[float(complex(p).real), float(complex(p).imag)] for p in d.poles]}

    return {"design_speed": speed, "steering": design(steering), "diving": design(diving),
            "speed": {"eta": float(g.speed_eta), "phi": float(g.speed_phi)}}


@dataclass
class SlidingResult:
    """Verdict of a sliding-condition check and the cells that prove it."""

    verdict: Verdict
    surface: str
    box: StateBox
    pinned: dict[str, float]
    references: dict[str, float]
    eta_c: float
    phi: float
    cover: CoverResult
    gains: dict

    def claim_data(self) -> dict:
        """The ``sliding_condition`` claim body of a certificate."""
        cv = self.cover
        return {
            "surface": self.surface, "eta_c": self.eta_c, "phi": self.phi,
            "box": self.box.to_dict(), "pinned": dict(sorted(self.pinned.items())),
            "references": self.references, "gains": self.gains,
            "cells": _cells_record(cv),
            "covered_fraction": cv.volume_fraction,
            "certified_rate": cv.certified_rate,
            "counterexample": cv.counterexample,
        }


def _cells_record(cv: CoverResult) -> dict:
    return {"base": [list(b) for b in cv.bases], "path": [list(p) for p in cv.paths],
            "status": list(cv.status), "side": list(cv.sides),
            "sdot_center": list(cv.sdot_center), "grad": [list(g) for g in cv.grads]}


def verdict_from_cover(cv: CoverResult, what: str) -> Verdict:
    """Three-valued verdict of a cover: holds only when it is complete."""
    details = {"covered_fraction": cv.volume_fraction, "cells": len(cv.status),
               "certified_rate": cv.certified_rate}
    if cv.counterexample is not None:
        ce = cv.counterexample
        margin = -((ce["sdot"] if ce["s"] > 0 else -ce["sdot"]) + ce["rate"])
        return Verdict(Status.VIOLATED, margin, f"{what}: sliding condition fails at "
                       f"a state with |s| = {abs(ce['s']):.4g} >= phi", {**details,
                                                                         "counterexample": ce})
    if not cv.complete:
        return Verdict(Status.UNKNOWN, None, f"{what}: the cells certify "
                       f"{100 * cv.volume_fraction:.2f}% of the box; the refinement budget ran "
                       f"out before covering the rest", details)
    rate = cv.certified_rate
    if rate is None:
        return Verdict(Status.HOLDS, None, f"{what}: the whole box lies inside the boundary layer "
                       f"(the condition is vacuous)", details)
    return Verdict(Status.HOLDS, rate - cv.rate, f"{what}: (1/2) d/dt s^2 <= -{cv.rate:g} |s| "
                   f"proved on the whole box outside |s| < phi (reaching rate >= {rate:.4g})",
                   details)


def check_sliding_condition(autopilot: LAUVAutopilot, surface: Surface, box: StateBox, *,
                            eta_c: float, refs: References | None = None,
                            phi: float | None = None,
                            settings: CoverSettings = CoverSettings()) -> SlidingResult:
    """Sliding condition (2.69)/(2.79) for the autopilot surface over ``box`` (6-DOF model)."""
    if not (np.isfinite(eta_c) and eta_c > 0):
        raise InputError(f"eta_c must be positive, got {eta_c}")
    refs = refs or _default_refs(autopilot)
    steering, diving = _designs(autopilot, _speed_used(autopilot, refs))
    design = steering if surface == "steering" else diving
    layer = float(design.phi if phi is None else phi)
    if not layer > 0:
        raise InputError("the boundary layer phi must be positive")
    model = surface_model(autopilot, surface, box, refs)
    cv = certify_box(model.evaluate_cells, box.names, box.lower, box.upper, box.base_grid,
                     rate=float(eta_c), layer=layer, settings=settings)
    verdict = verdict_from_cover(cv, f"{surface} surface")
    references = {"psi": float(refs.psi), "depth": float(refs.depth),
                  "surge": float(refs.surge), "psi_rate": float(refs.psi_rate)}
    return SlidingResult(verdict, surface, box, model.pinned, references, float(eta_c), layer,
                         cv, gains_record(autopilot, refs))


def check_reaching_time(t: Sequence[float], s: Sequence[float], *, eta: float,
                        phi: float = 0.0) -> Verdict:
    """Reaching-time bound (2.70) on a trace: |s| must enter |s| <= phi by (|s(0)| - phi)/eta.

    With the sliding condition (2.69) at rate eta outside the layer, d|s|/dt <= -eta while
    |s| > phi, so the layer is reached no later than t_bound = max(|s(0)| - phi, 0)/eta
    (phi = 0 gives the printed |s(0)|/eta).  ``holds``: the trace enters the layer by
    t_bound (margin t_bound - t_reach); ``violated``: the trace covers t_bound and is still
    outside (margin t_bound - t at the sample); ``unknown``: the trace ends before both.
    """
    t = np.asarray(t, dtype=float).ravel()
    s = np.asarray(s, dtype=float).ravel()
    if t.size == 0 or t.shape != s.shape:
        raise InputError("t and s must be non-empty series of equal length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(s))):
        raise InputError("t and s must be finite")
    if np.any(np.diff(t) <= 0):
        raise InputError("t must be strictly increasing")
    if not (np.isfinite(eta) and eta > 0) or phi < 0:
        raise InputError("eta must be positive and phi non-negative")
    a = np.abs(s)
    t_bound = max(a[0] - phi, 0.0) / eta
    t_rel = t - t[0]
    inside = np.nonzero(a <= phi)[0]
    details = {"t_bound": t_bound, "s0": float(s[0]), "eta": float(eta), "phi": float(phi)}
    if inside.size:
        k = int(inside[0])
        t_reach = float(t_rel[k])
        if k > 0:  # interpolate the crossing between samples k-1 and k
            a0, a1 = a[k - 1], a[k]
            t_reach = float(t_rel[k - 1] + (t_rel[k] - t_rel[k - 1]) * (a0 - phi) / (a0 - a1))
        details["t_reach"] = t_reach
        if t_reach <= t_bound:
            return Verdict(Status.HOLDS, t_bound - t_reach, f"the trace enters |s| <= {phi:g} at "
                           f"t = {t_reach:.4g} s, within the bound {t_bound:.4g} s (2.70)",
                           details)
        late = float(t_rel[np.searchsorted(t_rel, t_bound, side="right") - 1])
        return Verdict(Status.VIOLATED, t_bound - t_reach, f"the trace is still outside the layer "
                       f"at t = {late:.4g} s > bound {t_bound:.4g} s (2.70)", details)
    if t_rel[-1] >= t_bound:
        return Verdict(Status.VIOLATED, t_bound - float(t_rel[-1]), f"the trace never enters "
                       f"|s| <= {phi:g}; the bound {t_bound:.4g} s (2.70) has passed", details)
    return Verdict(Status.UNKNOWN, None, f"the trace ends at {t_rel[-1]:.4g} s before reaching the "
                   f"layer and before the bound {t_bound:.4g} s", details)


def trim_state(autopilot: LAUVAutopilot, refs: References | None = None) -> dict[str, float]:
    """The closed-loop equilibrium of the 6-DOF model under the autopilot (no current).

    Straight flight at the references is not an equilibrium of (4.1) with the printed roll
    torque of the propeller (K_prop X_prop = -0.58 N m at 1.5 m/s): the vehicle trims at
    phi = -0.22 rad, where z_G W sin(phi) balances it, with small sway, heave, pitch and
    depth offsets.  Solved for nu_dot = 0, (z, phi, theta, psi)' = 0 (scipy fsolve).
    """
    from scipy.optimize import fsolve

    refs = refs or _default_refs(autopilot)
    lauv = autopilot.vehicle

    def residual(z: np.ndarray) -> np.ndarray:
        u, v, w, p, q, r, phi, theta, psi, depth = (float(a) for a in z)
        eta = [0.0, 0.0, depth, phi, theta, psi]
        nu = [u, v, w, p, q, r]
        inputs, _ = autopilot.inputs(eta, nu, refs)
        ed, nd = lauv.derivatives(eta, nu, [float(a) for a in inputs])
        return np.concatenate([nd, ed[2:6]])

    z0 = np.array([float(refs.surge), 0, 0, 0, 0, 0, 0, 0, float(refs.psi), float(refs.depth)])
    sol, info, ier, msg = fsolve(residual, z0, xtol=1e-13, full_output=True)
    if ier != 1 or np.max(np.abs(residual(sol))) > 1e-9:
        raise RuntimeError(f"no closed-loop trim found: {msg}")
    u, v, w, p, q, r, phi, theta, psi, depth = (float(a) for a in sol)
    return {"x": 0.0, "y": 0.0, "z": depth, "phi": phi, "theta": theta, "psi": psi, "u": u,
            "v": v, "w": w, "p": p, "q": q, "r": r, "ucx": 0.0, "vcy": 0.0, "wcz": 0.0}


# half-widths of the declared boxes around the trim (SI, rad); see docs/certificates.md
STEERING_BOX = {"u": 0.05, "v": 0.0125, "r": 0.02, "psi": 0.5, "phi": 0.03, "p": 0.05}
DIVING_BOX = {"u": 0.05, "w": 0.02, "q": 0.02, "theta": 0.05, "z": 4.0, "phi": 0.03}
CROSSTRACK_BOX = {"psi": 0.15, "u": 0.03, "v": 0.01, "r": 0.03, "vcy": 0.2}
CROSSTRACK_SIGMA_MAX = 0.3


def box_around(trim: Mapping[str, float], half_widths: Mapping[str, float],
               digits: int = 4) -> StateBox:
    """A box trim +/- half-width (bounds rounded outward to ``digits``), others pinned at trim."""
    scale = 10.0 ** digits
    bounds = {n: (float(np.floor((trim[n] - h) * scale) / scale),
                  float(np.ceil((trim[n] + h) * scale) / scale))
              for n, h in half_widths.items()}
    fixed = {n: float(v) for n, v in trim.items() if n not in half_widths}
    return StateBox(bounds, fixed=fixed)
