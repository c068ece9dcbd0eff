"""Theorem 6 (5.48) on a trace: the tracking error stays inside the bridge bounds w1, w2.

During the final approach, once the LAUV is inside the reach tube (by more than the bisection
tolerance) and until it docks, we take the edges y_lo(t) < y_hi(t) of the certified tube along
y at the LAUV's own x, heading and yaw rate: the interval of y for which ``tube.inside``
holds, found by bisection outward from the LAUV's position.  In the form of (5.48) the
tracking error is measured from the tube's centre line, eps = y - (y_lo + y_hi)/2, and both
bridge bounds are its half-width, w1 = w2 = (y_hi - y_lo)/2, so that w - |eps| is exactly the
distance to the nearer edge.  A later sample outside the tube gets w = 0: (5.48) then fails.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hybridverify.check.results import CaseResult
from hybridverify.tube_view import TubeView

SPAN = 3.0     # m searched on each side of the LAUV
TOL = 2e-3     # m bisection tolerance (the bounds are shrunk by it: conservative)


def _edge(inside: Callable[[float], bool], y_in: float, y_out: float, tol: float) -> float:
    """Boundary between an inside y_in and an outside y_out, returned on the inside side."""
    while abs(y_out - y_in) > tol:
        mid = 0.5 * (y_in + y_out)
        if inside(mid):
            y_in = mid
        else:
            y_out = mid
    return y_in


def bridge_bounds(tube: TubeView, x: float, y: float, psi: float, r: float,
                  span: float = SPAN, tol: float = TOL) -> tuple[float, float] | None:
    """(w1, w2) of the tube at (x, psi, r) around y, or None when (x, y, psi, r) is outside."""
    def inside(yy: float) -> bool:
        return bool(tube.inside(np.array([x, yy, psi, r]))[0])

    if not inside(y):
        return None
    lo = y - span if not inside(y - span) else None
    hi = y + span if not inside(y + span) else None
    w1 = y - span if lo is None else _edge(inside, y, lo, tol)
    w2 = y + span if hi is None else _edge(inside, y, hi, tol)
    return w1, w2


def attainability_series(case_result: CaseResult, tube: TubeView | None, every: int = 2
                         ) -> dict[str, list[float]] | None:
    """t, eps, w1, w2 over the final approach of a docked case (None when not applicable).

    Samples from the first one inside the tube to docking; a later sample outside the tube
    gets w1 = w2 = eps (zero margin), so that Theorem 6 is reported violated, not skipped.
    """
    s = case_result.series
    if tube is None or not case_result.docked or s.get("inside_brs") is None:
        return None
    inside = np.asarray(s["inside_brs"], dtype=bool)
    idx = np.nonzero(inside)[0]
    if len(idx) == 0:
        return None
    t_dock = case_result.dock_time
    ts, eps, w1, w2 = [], [], [], []
    rel = s["rel"]
    psi = s["psi"]
    r = s["r"]
    started = False
    for i in range(idx[0], len(s["t"]), every):
        if s["t"][i] > t_dock:
            break
        y = float(rel[i, 1])
        b = bridge_bounds(tube, rel[i, 0], y, psi[i], r[i])
        if not started:
            if b is None or min(b[1] - y, y - b[0]) <= TOL:
                continue
            started = True
        ts.append(float(s["t"][i]))
        if b is None:
            eps.append(0.0)
            w1.append(0.0)
            w2.append(0.0)
        else:
            centre, half = 0.5 * (b[0] + b[1]), 0.5 * (b[1] - b[0])
            eps.append(y - centre)
            w1.append(half)
            w2.append(half)
    if len(ts) < 2:
        return None
    return {"t": ts, "eps": eps, "w1": w1, "w2": w2}
