"""The reach tube: certified membership, slices, optimal-control boundary and serialization.

Syntax:   tube = compute_tube(load_spec("docking")); ok, margin = tube.inside([x, y, psi, r], t)
          tube.cone_heading; tube.ocp_boundary(); tube.certified_boundary(t); tube.summary()
          Tube.from_json(tube.to_json())
Typed:    Tube satisfies hybridverify.tube_view.TubeView, the view that control, sim, check and
          report type their tube with (they sit below or beside the reach layer).
Semantics (docs/reach.md):
          BRS_at(t): states from which the strategy puts the state in M at time 0, for every
          admissible current;  BRS_by(t): ... in M at some time in [t, 0] (the tube, default).
          Time t is in [-T, 0]: -t is the time left.  ``inside`` is an INNER approximation: it
          is decided by certificate.py from bounds, never by an optimizer.
Stored:   slices (margins on (x, y) grids at fixed psi, r and times) and the CasADi boundary are
          evidence and plot data.  Membership is recomputed from the spec when a tube is loaded,
          so a stale or edited file cannot make a state "inside".
Lazy:     compute_tube builds the certificate and only plans the boundary solves and the
          slices: they are computed on first use (a supervised run only queries membership).
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify.errors import InputError
from hybridverify.reach import cache as _cache
from hybridverify.reach.disturbance import disturbance_terms
from hybridverify.reach import library as _library
from hybridverify.reach.membership import Certifier, Enclosure
from hybridverify.reach.membership_sway import SwayCertifier
from hybridverify.reach.pivot_chain import PivotChainStrategy, PivotTrackingPolicy
from hybridverify.reach.dynamics import DockingModel
from hybridverify.reach.ocp import BoundarySolution, boundary_sweep
from hybridverify.reach.reach_spec import SEMANTICS, ReachSpec
from hybridverify.reach.strategy import ChainStrategy, TrackingPolicy, default_poles
from hybridverify.tube_view import CertifiedBoundary, OcpBoundary

FORMAT = "hybridverify-reach-tube/2"   # 2: slice margins stored exactly


@dataclass(frozen=True)
class Slice:
    """Certified margins on an (x, y) grid at one time, for the spec's slice psi and r."""

    t: float
    xs: np.ndarray
    ys: np.ndarray
    margin: np.ndarray   # (nx, ny), inside <=> margin > 0

    @property
    def inside(self) -> np.ndarray:
        return self.margin > 0

    @property
    def cell_area(self) -> float:
        return float((self.xs[1] - self.xs[0]) * (self.ys[1] - self.ys[0]))

    @property
    def area(self) -> float:
        """Area of the certified slice (grid points times cell area), m^2."""
        return float(self.inside.sum()) * self.cell_area

    def extents(self) -> dict[str, list[float] | None]:
        ins = self.inside
        if not ins.any():
            return {"x": None, "y": None}
        X, Y = np.meshgrid(self.xs, self.ys, indexing="ij")
        return {"x": [float(X[ins].min()), float(X[ins].max())],
                "y": [float(Y[ins].min()), float(Y[ins].max())]}

    def to_dict(self) -> dict:
        # margins exactly (JSON floats round-trip float64): a rounded margin could be larger
        # than the certified one, and a tube from the cache must give the same certificate
        # cells as a fresh one
        return {"t": self.t, "xs": self.xs.tolist(), "ys": self.ys.tolist(),
                "margin": self.margin.tolist()}

    @staticmethod
    def from_dict(d: dict) -> "Slice":
        return Slice(float(d["t"]), np.asarray(d["xs"], float), np.asarray(d["ys"], float),
                     np.asarray(d["margin"], float))


def _axis_heading(xs: np.ndarray, ymid: np.ndarray, w: np.ndarray | None = None) -> float | None:
    """Heading of the least-squares line y = m x through the dock, travelling towards +x."""
    keep = np.isfinite(ymid) & (xs < 0)
    if keep.sum() < 2:
        return None
    x, y = xs[keep], ymid[keep]
    wt = np.ones_like(x) if w is None else w[keep]
    slope = float(np.sum(wt * x * y) / np.sum(wt * x * x))
    return math.atan(slope)


class Tube:
    """A computed reach tube (see the module docstring)."""

    def __init__(self, spec: ReachSpec, slices: list[Slice] | None = None,
                 boundary_rows: list[dict] | None = None, compute_seconds: float | None = None):
        self.spec = spec
        self.model = DockingModel.from_spec(spec)
        o = spec.options
        poles = tuple(o.strategy_poles) or default_poles(self.model.kind)
        # "lauv-sway": the pivot-chain law and its certifier (membership_sway.py)
        sway = self.model.kind == "lauv-sway"
        self.strategy = (PivotChainStrategy if sway else ChainStrategy).from_poles(self.model,
                                                                                  poles)
        self._policy_class = PivotTrackingPolicy if sway else TrackingPolicy
        self.poles = poles
        self.enclosure = Enclosure.build(self.strategy, spec.horizon, o.step,
                                         rate_direction=spec.hold is not None)
        steps = sorted({max(1, int(round(t / o.step))) for t in o.transfer_times})
        self.certifier = (SwayCertifier if sway else Certifier)(
            self.strategy, self.enclosure, math.radians(o.heading_limit_deg), tuple(steps))
        self._slices = slices or []
        self._slice_times: list[float] | None = None
        self._boundary_rows = boundary_rows or []
        self._boundary_xs: np.ndarray | None = None
        self.compute_seconds = compute_seconds
        self._library: _library.Library | None = None

    @property
    def library(self) -> "_library.Library | None":
        """The library of certified cells when the spec has a [library] table (built or
        loaded from the cache on first use, library.py), else None."""
        if self._library is None and self.spec.library is not None:
            self._library = _library.library_for(self)
        return self._library

    def _evaluate(self, s: np.ndarray, taus: np.ndarray, semantics: str):
        """(inside, margin, library candidate or -1): the library's certified cells, else
        the pointwise certificate (the union of two sound inner sets, docs/reach.md)."""
        lib = self.library
        if lib is None:
            ins, mar = self.certifier.evaluate(s, taus, semantics)
            return ins, mar, np.full(s.shape[0], -1)
        return lib.query(s, taus, semantics,
                         lambda st, ta: self.certifier.evaluate(st, ta, semantics))

    def _timed(self, work):
        t0 = time.perf_counter()
        out = work()
        if self.compute_seconds is not None:
            self.compute_seconds += time.perf_counter() - t0
        return out

    @property
    def boundary_rows(self) -> list[dict]:
        """The optimal-control boundary solves (outer estimate: evidence, never membership).
        :func:`compute_tube` only plans them; they are solved on first use."""
        if self._boundary_xs is not None:
            xs, self._boundary_xs = self._boundary_xs, None
            o = self.spec.options
            self._boundary_rows = self._timed(lambda: boundary_sweep(
                self.model, self.spec.horizon, self.spec.semantics, o.ocp_intervals, xs,
                o.slice_psi, o.slice_r))
        return self._boundary_rows

    @boundary_rows.setter
    def boundary_rows(self, value: list[dict]) -> None:
        self._boundary_xs = None
        self._boundary_rows = list(value)

    @property
    def slices(self) -> list[Slice]:
        """The stored slices.  :func:`compute_tube` only plans them: they are certified on
        first use (a supervised run queries membership and never reads them), so a tube's
        build costs its certificate and boundary, and its slices only where they are read."""
        if self._slice_times is not None:
            times, self._slice_times = self._slice_times, None
            xs, ys = _grid(self)            # reads the boundary: solved first
            self._slices = self._timed(lambda: self.compute_slices(times, xs, ys))
        return self._slices

    @slices.setter
    def slices(self, value: list[Slice]) -> None:
        self._slice_times = None
        self._slices = list(value)

    # -- membership ------------------------------------------------------------------------------
    @property
    def horizon(self) -> float:
        return float(self.spec.horizon)

    @property
    def semantics(self) -> str:
        return self.spec.semantics

    def _semantics(self, semantics: str | None) -> str:
        """The spec's semantics for None, else ``semantics`` if it is "at" or "by"."""
        if semantics is None:
            return self.semantics
        if semantics not in SEMANTICS:
            raise InputError(f"unknown semantics {semantics!r}", hint="`at` or `by`")
        return semantics

    @property
    def lauv_surge(self) -> float:
        """The LAUV's surge through the water U the tube was computed for (m/s)."""
        return float(self.spec.model.surge)

    @property
    def rov_surge(self) -> float:
        """The ROV's surge u_rov the tube was computed for (m/s)."""
        return float(self.spec.model.rov_surge)

    @property
    def reach_radius(self) -> float:
        """A distance from the dock beyond which no state is in the tube (so no query is needed).

        In the time budget T of the tube, the LAUV moves relative to the ROV by at most
        (U + |nominal current| + |current bound| + u_rov) T; a state farther than that plus the
        target radius from the dock cannot reach the target (plus 1 m).
        """
        spec = self.spec
        speed = (spec.model.surge + math.hypot(*spec.current.nominal)
                 + math.hypot(*spec.current.bound) + spec.model.rov_surge)
        return speed * spec.horizon + spec.target.radius + 1.0

    def _check_states(self, states: Any) -> np.ndarray:
        try:
            s = np.asarray(states, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"state must be numbers, got {states!r}") from None
        if s.ndim == 1:
            s = s[None]
        n = self.model.n
        if s.ndim != 2 or s.shape[1] != n:
            raise InputError(f"a state has {n} entries ({', '.join(self.model.state_names)}), "
                             f"got shape {tuple(np.shape(states))}")
        if not np.all(np.isfinite(s)):
            raise InputError("state entries must be finite")
        return s

    def _check_times(self, times: Any, count: int) -> np.ndarray:
        t = np.broadcast_to(np.asarray(-self.horizon if times is None else times, dtype=float),
                            (count,))
        if not np.all(np.isfinite(t)):
            raise InputError("time must be finite")
        if np.any(t > 1e-12):
            raise InputError(f"time must be <= 0 (t in [-T, 0], -t is the time left), got "
                             f"{float(t.max()):g}")
        return t

    def inside(self, state: Any, t: float | None = None, semantics: str | None = None
               ) -> tuple[bool, float]:
        """(inside, margin) of one ROV-frame state at time t (default -T): margin > 0 inside.

        margin (m) is rho minus the certified worst-case distance bound, or rho times the
        smallest rudder/heading slack when that is smaller (for a saturating prefix of the
        library also minus the prefix's largest x, docs/reach.md "Saturating prefixes").
        t < -T under "by" uses the full
        horizon (sound: BRS_by grows with the time left); under "at" it is not claimed.
        """
        s = self._check_states(state)
        if s.shape[0] != 1:
            raise InputError("inside() takes one state; use inside_many() for several")
        tt = self._check_times(t, 1)
        ins, mar, _ = self._evaluate(s, -tt, self._semantics(semantics))
        return bool(ins[0]), float(mar[0])

    def decide_inside(self, state: Any, first: int | None = None) -> tuple[bool, int | None]:
        """The decision of :meth:`inside` (t = -T, the spec's semantics) for one state, with
        less work (:meth:`Certifier.decide`: the same floats decide it), and the candidate
        that certifies it (None: outside); ``first``: the candidate that certified the
        previous query of a run.  Bad input goes through :meth:`inside`'s checks."""
        s = np.asarray(state, dtype=float)
        if s.shape != (self.model.n,) or not np.all(np.isfinite(s)) or self.library is not None:
            # a library's cells answer before the pointwise certificate (_evaluate), so with
            # a [library] the decision is inside's own; its candidate is the library's
            return bool(self.inside(state)[0]), None
        return self.certifier.decide(s, self.horizon, self.semantics, first)

    def inside_many(self, states: Any, times: Any = None, semantics: str | None = None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """Vectorized ``inside``: states (N, n), times scalar or (N,)."""
        s = self._check_states(states)
        tt = self._check_times(times, s.shape[0])
        ins, mar, _ = self._evaluate(s, -tt, self._semantics(semantics))
        return ins, mar

    def policy(self, state: Any, t: float | None = None, semantics: str | None = None
               ) -> TrackingPolicy | None:
        """The certified strategy for a state that is inside (None when it is not).

        The strategy starts at this state: time s = 0 of the policy is time t of the tube.
        """
        s = self._check_states(state)
        tt = self._check_times(t, 1)
        sem = self._semantics(semantics)
        if self.library is not None:
            lib_in, _, lib_cand = self._evaluate(s, -tt, sem)
            if lib_in[0] and lib_cand[0] >= 0:
                return self.library.policy(int(lib_cand[0]), s[0])
        ins, _, cand = self.certifier.evaluate(s, -tt, sem, with_candidate=True)
        if not ins[0]:
            return None
        c = int(cand[0])
        if c == 0:
            return self._policy_class.plain(self.strategy)
        sf = self.certifier.transfer_steps[c - 1] * self.enclosure.step
        return self._policy_class.transfer(self.strategy, s[0], sf)

    # -- geometry -----------------------------------------------------------------------------
    def slice_state(self, X: np.ndarray, Y: np.ndarray) -> np.ndarray:
        o = self.spec.options
        cols = [X.ravel(), Y.ravel(), np.full(X.size, o.slice_psi)]
        if self.model.n == 5:
            cols.append(np.full(X.size, self.slice_v))
        if self.model.n >= 4:
            cols.append(np.full(X.size, o.slice_r))
        return np.stack(cols, axis=1)

    def compute_slices(self, times: list[float], xs: np.ndarray, ys: np.ndarray) -> list[Slice]:
        """Certified margins on the grid for each time (one vectorized evaluation)."""
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        S = self.slice_state(X, Y)
        scores = self.certifier.node_scores(S)
        out = []
        for t in times:
            margin, _ = self.certifier.select(scores, np.full(S.shape[0], -t), self.semantics)
            if self.library is not None:
                lm, _ = self.library.lookup(S, np.full(S.shape[0], -t), self.semantics)
                margin = np.maximum(margin, lm)
            out.append(Slice(float(t), xs.copy(), ys.copy(), margin.reshape(X.shape)))
        return out

    @property
    def slice_psi(self) -> float:
        """The heading psi (rad) every stored (x, y) slice is taken at."""
        return float(self.spec.options.slice_psi)

    @property
    def slice_r(self) -> float:
        """The yaw rate r (rad/s) every stored (x, y) slice is taken at."""
        return float(self.spec.options.slice_r)

    @property
    def slice_v(self) -> float | None:
        """The sway velocity v (m/s) the slices of a "lauv-sway" tube are taken at (the
        spec's options.slice_v, default 0), None for the other kinds."""
        if self.model.kind != "lauv-sway":
            return None
        v = self.spec.options.slice_v
        return 0.0 if v is None else float(v)

    @property
    def cone_heading(self) -> float | None:
        """Heading (rad, ROV frame) of the cone axis, travelling towards the dock (section 5.5).

        The least-squares line through the dock and the midpoints of the optimal-control
        boundary of the t = -T slice (the thesis' cone); the certified slice when no boundary.
        """
        b = self.ocp_boundary()
        if b.size:
            h = _axis_heading(b.x0, 0.5 * (b.upper + b.lower))
            if h is not None:
                return h
        return self.certified_cone_heading

    @property
    def certified_cone_heading(self) -> float | None:
        """The same axis fitted to the certified t = -T slice."""
        if not self.slices:
            return None
        sl = self.slices[0]
        ins = sl.inside
        mids = np.array([sl.ys[ins[i]].mean() if ins[i].any() else np.nan
                         for i in range(len(sl.xs))])
        return _axis_heading(sl.xs, mids, ins.sum(axis=1).astype(float))

    def ocp_boundary(self) -> OcpBoundary:
        """The optimal-control (outer-estimate) boundary of the t = -T slice: for each swept x0
        with both solves, the upper and lower y0, and every solve with its trajectory."""
        rows = [r for r in self.boundary_rows if r.get("upper") and r.get("lower")]
        return OcpBoundary(x0=np.array([r["x0"] for r in rows]),
                           upper=np.array([r["upper"].y0 for r in rows]),
                           lower=np.array([r["lower"].y0 for r in rows]),
                           solutions=tuple(r[k] for r in self.boundary_rows
                                           for k in ("upper", "lower") if r.get(k)))

    def certified_boundary(self, t: float | None = None) -> CertifiedBoundary:
        """Per x column of the certified slice nearest time t (default -T), the extreme
        inside y (InputError when the tube has no slices)."""
        sl = self.slice_at(t)
        ins = sl.inside
        keep = ins.any(axis=1)
        up = np.array([sl.ys[ins[i]].max() for i in range(len(sl.xs)) if keep[i]])
        lo = np.array([sl.ys[ins[i]].min() for i in range(len(sl.xs)) if keep[i]])
        return CertifiedBoundary(t=sl.t, x=sl.xs[keep], upper=up, lower=lo)

    def slice_at(self, t: float | None = None) -> Slice:
        """The stored slice nearest time t (default -T); InputError when there are none."""
        if not self.slices:
            raise InputError("this tube has no slices")
        tt = -self.horizon if t is None else float(t)
        return min(self.slices, key=lambda s: abs(s.t - tt))

    def outer_area(self) -> float | None:
        """Area of the optimal-control outer estimate of the t = -T slice (trapezoid), m^2."""
        b = self.ocp_boundary()
        if b.size < 2:
            return None
        return float(np.trapezoid(np.maximum(b.upper - b.lower, 0.0), b.x0))

    def conservatism(self) -> dict[str, float | None]:
        """Certified area over the outer estimate, on the x-range of the boundary solves."""
        b = self.ocp_boundary()
        outer = self.outer_area()
        if outer is None or not self.slices or outer <= 0:
            return {"certified_area": None, "outer_area": outer, "ratio": None}
        sl = self.slices[0]
        lo, hi = float(b.x0.min()), float(b.x0.max())
        cols = (sl.xs >= lo - 1e-9) & (sl.xs <= hi + 1e-9)
        cert = float(sl.inside[cols].sum()) * sl.cell_area
        return {"certified_area": cert, "outer_area": outer, "ratio": cert / outer}

    # -- what the certificate claims ---------------------------------------------------------
    @property
    def claim(self) -> str:
        """What ``inside`` rests on, one sentence: proved about which model, under which
        control timing, given which measured bounds (docs/reach.md, "What the claim assumes")."""
        spec, m = self.spec, self.model
        law = (f"the certified law sampled every {spec.hold.period:g} s and held (zero-order "
               f"hold; rudder step <= {math.degrees(spec.hold.rudder_step):g} deg checked on "
               "every box)" if spec.hold is not None else
               "the certified law applied in continuous time")
        sway = m.kind == "lauv-sway"
        model = ("the 5-state model [x, y, psi, v, r] (sway and yaw rows (5.37)-(5.38) with "
                 "their quadratic damping)" if sway else "the reduced model (5.5)-(5.8)")
        text = (f"proof: from every state called inside, {law} brings {model} "
                f"into d <= {m.rho:g} m within the time left, for every current in "
                f"{list(m.nominal)} +/- {list(m.bound)} m/s")
        if sway:
            text += (f", with the sway velocity v relative to the water measured (a state of "
                     f"the law, like psi and r) and the state kept in |v| <= "
                     f"{m.sway_limit:g} m/s, |r| <= {m.yaw_rate_limit:g} rad/s (checked on "
                     "every box)")
        if sway and spec.mismatch is not None:
            mm = spec.mismatch
            text += (f", given the vehicle's residual against that model within x {mm.x:g} "
                     f"m/s, y {mm.y:g} m/s, sway {mm.sway or 0.0:g} m/s^2, yaw {mm.yaw:g} "
                     f"rad/s^2 per channel; those bounds are measured, not proved "
                     f"({mm.measured_by or 'conformance test'}, safety factor "
                     f"{mm.safety_factor:g})")
        elif sway:
            text += "; the vehicle is taken to be that model (no [mismatch] table)"
        elif spec.mismatch is not None:
            mm = spec.mismatch
            text += (f", given the vehicle's residual against (5.5)-(5.8) within x {mm.x:g} "
                     f"m/s, y {mm.y:g} m/s, yaw {mm.yaw:g} rad/s^2 per channel; those bounds "
                     f"are measured, not proved ({mm.measured_by or 'conformance test'}, "
                     f"safety factor {mm.safety_factor:g})")
        else:
            text += "; the vehicle is taken to be the reduced model (no [mismatch] table)"
        return text + "."

    @property
    def hold_period(self) -> float | None:
        """The control period the certificate covers (s), None for continuous time."""
        return None if self.spec.hold is None else float(self.spec.hold.period)

    # -- reports -------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """Plain-JSON summary: times, slice extents and areas, cone heading, coefficients."""
        m = self.model
        ch = self.cone_heading
        cch = self.certified_cone_heading
        return {
            "name": self.spec.name,
            "semantics": self.semantics,
            "horizon": self.horizon,
            "times": [s.t for s in self.slices],
            "model": {"dynamics": m.kind, "surge": m.U, "rov_surge": m.u_rov,
                      "coefficients": m.coefficients(), "control_limit": m.control_limit,
                      "current_nominal": list(m.nominal), "current_bound": list(m.bound),
                      "current_shape": "ball" if m.ball else "box", "k": m.k, "radius": m.rho},
            "strategy": {"poles": list(self.poles), "gains": list(self.strategy.gains),
                         "candidates": list(self.certifier.candidate_names)},
            "slice_at": {"psi": self.spec.options.slice_psi, "r": self.spec.options.slice_r,
                         **({} if self.slice_v is None else {"v": self.slice_v})},
            "slices": [{"t": s.t, "area": s.area, **s.extents()} for s in self.slices],
            "cone_heading": ch, "cone_heading_deg": None if ch is None else math.degrees(ch),
            "certified_cone_heading": cch,
            "certified_cone_heading_deg": None if cch is None else math.degrees(cch),
            "boundary_points": self.ocp_boundary().size,
            "conservatism": self.conservatism(),
            "disturbance_envelope_at_T": self.enclosure.delta[-1].tolist(),
            "disturbance": disturbance_terms(m, self.strategy.order).to_dict(),
            "hold_period": self.hold_period,
            "library": None if self.library is None else {
                "cells": self.library.grid.size,
                "certified_cells": self.library.certified_cells,
                "candidates": [c.name for c in self.library.family.candidates],
                "build_seconds": self.library.build_seconds},
            "claim": self.claim,
            "compute_seconds": self.compute_seconds,
            "digest": self.spec.digest(),
        }

    # -- serialization -------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        rows = []
        for r in self.boundary_rows:
            rows.append({"x0": r["x0"],
                         "upper": r["upper"].to_dict() if r.get("upper") else None,
                         "lower": r["lower"].to_dict() if r.get("lower") else None})
        return {"format": FORMAT, "digest": self.spec.digest(), "spec": self.spec.to_dict(),
                "slices": [s.to_dict() for s in self.slices], "boundary": rows,
                "compute_seconds": self.compute_seconds}

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True)

    @staticmethod
    def from_json(text: str) -> "Tube":
        """Rebuild a tube; membership is recomputed from the stored spec."""
        try:
            d = json.loads(text)
        except json.JSONDecodeError as exc:
            raise InputError(f"not a tube file: {exc}") from None
        return Tube.from_dict(d)

    @staticmethod
    def from_dict(d: Any) -> "Tube":
        """Rebuild a tube from its parsed document (``to_dict``); see ``from_json``."""
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise InputError("not a tube file", hint=f"expected format {FORMAT}")
        try:
            spec = ReachSpec.from_dict(d["spec"])
            slices = [Slice.from_dict(s) for s in d["slices"]]
            rows = [{"x0": float(r["x0"]),
                     "upper": BoundarySolution.from_dict(r["upper"]) if r["upper"] else None,
                     "lower": BoundarySolution.from_dict(r["lower"]) if r["lower"] else None}
                    for r in d["boundary"]]
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"malformed tube file: {exc}") from None
        if d.get("digest") != spec.digest():
            raise InputError("tube file is stale or edited (digest mismatch)",
                             hint="recompute it with compute_tube")
        return Tube(spec, slices, rows, d.get("compute_seconds"))

    def save(self, path: str | Path) -> None:
        Path(path).write_text(self.to_json())

    @staticmethod
    def load(path: str | Path) -> "Tube":
        try:
            return Tube.from_json(Path(path).read_text())
        except OSError as exc:
            raise InputError(f"cannot read tube: {exc.strerror}", file=str(path)) from None


def _grid(tube: Tube) -> tuple[np.ndarray, np.ndarray]:
    m, o, T = tube.model, tube.spec.options, tube.horizon
    _, vhi = m.closing_speed_range(0.0)
    x_lo = -max(vhi, 0.05) * T - m.rho - 0.2
    x_hi = m.rho + 0.2
    b = tube.ocp_boundary()
    if b.size:
        y_lo = min(float(b.lower.min()) - 0.3, -m.rho - 0.1)
        y_hi = max(float(b.upper.max()) + 0.3, m.rho + 0.1)
    else:
        half = m.rho + (abs(m.nominal[1]) + m.bound[1]) * T + 0.5
        y_lo, y_hi = -half, half
    return np.linspace(x_lo, x_hi, o.slice_grid[0]), np.linspace(y_lo, y_hi, o.slice_grid[1])


def compute_tube(spec: ReachSpec, *, cache: bool = False) -> Tube:
    """Compute the tube of a spec: certificate, slices and (optionally) the OCP boundary.

    ``cache=True`` reuses a tube stored under cache.cache_dir() for the same digest, when the
    document's own digest and spec are those of ``spec`` (a file of another spec under this
    name is rejected), and stores the result there when it can; any cache problem falls back
    to computing.
    """
    digest = spec.digest() if cache else None      # (the digest costs a ms: only for the cache)
    if cache:
        # the cache is an input (cache.py): its document must be of the spec asked for, by the
        # digest stored inside (cache.load), by the stored spec (from_dict) and by this check;
        # anything else is recomputed and overwritten below, never used
        doc = _cache.load(digest)
        if doc is not None:
            try:
                cached = Tube.from_dict(doc)
            except InputError:
                cached = None
            if cached is not None and cached.spec.digest() == digest:
                return cached
    t0 = time.perf_counter()
    tube = Tube(spec)
    o = spec.options
    if o.ocp and o.ocp_points > 0:
        # beyond -(slowest closing speed) T - rho the adversary's constant -bx keeps the
        # vehicle out of the target for the whole horizon: no robust state lies there
        m = tube.model
        slow = m.U + m.nominal[0] - m.u_rov - m.bound[0]
        far = -(max(slow, 0.05) * spec.horizon + 0.8 * m.rho)
        tube._boundary_xs = np.linspace(far, -0.1, o.ocp_points)   # solved on first use
    times = list(o.slice_times) or [float(v) for v in np.linspace(-spec.horizon, 0.0, 6)]
    tube._slice_times = sorted(times)          # certified on first use (Tube.slices)
    tube.compute_seconds = time.perf_counter() - t0
    if cache:
        _cache.store(digest, tube.to_dict())
    return tube
