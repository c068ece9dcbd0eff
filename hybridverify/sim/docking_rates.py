"""Bounds on the docking quantities between two control samples (issue 12, point 4).

The properties of the docking problems are judged at the trace points (docs/automata-format.md,
"Between samples"); this module states, for the quantities they read, what is known between
two points, on the :class:`~hybridverify.automata.trace.BetweenSamples` of the trace:

- **slopes** dq/dt at every point, exact from the state by the chain rule (the positions'
  rates (4.1), (4.14) do not depend on the input);
- **curvature bounds** lo <= d2q/dt2 <= hi on every sample interval (second order: the
  property evaluator's Hermite bound, error <= (hi - lo) h^2 / 8, about 1e-3 m here);
- **rate bounds** |dq/dt| <= L for ``body_clearance`` (first order: the body distance is
  1-Lipschitz but not smooth enough for a curvature bound inside the dock bore);
- **steady** quantities that keep their value between two points of one mode (mode flags,
  the problem's settings, the held inputs).

With P the AUV position in the ROV frame (5.46), d = J1(eta2_rov) P its earth-frame offset,
Dv and Da its earth-frame relative velocity and acceleration, w_r, dw_r the ROV's body rates
and angular acceleration:

    P' = J1^T Dv - w_r x P,    |P''| <= |Da| + |w_r| |Dv| + |dw_r| |P| + |w_r| |P'|,
    |P|' = P.P'/|P|,           -|P''| <= |P|'' <= |P''| + |P'|^2 / |P|

(the same for the projections |P_xy| = ``dist_rov`` and |P_yz| = ``dock_offset``, and for
``dist_dock`` = |d| with the earth-frame Dv, Da; ``latch_margin`` = -``dist_dock`` - 1 mm
outside the docked modes).  Everything over an interval follows from the values at its two ends
and three acceleration bounds, which are the assumption (:data:`ASSUMES`): over one sample
(inputs held, one mode) |Da| (the current, uniform in space, cancels), and each vehicle's
angular acceleration, stay within ``ACCEL_FACTOR`` times the larger of the 6-DOF model's values
at the two ends, computed with the interval's held input, plus ``ACCEL_MARGIN`` /
``ANGULAR_MARGIN``.  ``tests/sim/test_docking_rates.py`` checks this on simulated runs by
evaluating the model at 16 points inside every sample.  A speed over an interval is bounded
from its end values and those accelerations (a function with |f'| <= a has max <=
(f0 + f1 + a h) / 2).
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import partial
from typing import Any

import casadi as ca
import numpy as np

from hybridverify.automata.trace import BetweenSamples, Trace
from hybridverify.sim.plant import AUV_ETA, AUV_NU, ROV_ETA, ROV_NU

__all__ = ["between_samples", "ASSUMES", "ACCEL_FACTOR", "ACCEL_MARGIN", "ANGULAR_MARGIN",
           "STEADY", "rotations", "interval_inputs", "plant_rates"]

#: over one sample, the accelerations stay within this factor of the larger end value ...
ACCEL_FACTOR = 2.0
#: ... plus this much (m/s^2, relative linear acceleration of the two vehicles)
ACCEL_MARGIN = 0.2
#: ... plus this much (rad/s^2, each vehicle's angular acceleration)
ANGULAR_MARGIN = 0.2
#: the quantities constant between two trace points of one mode
STEADY = frozenset({"exempt_margin", "zone_allowed", "in_final_approach", "latched",
                    "dock_radius", "accept_angle", "k_minspeed", "safety_radius",
                    "maneuver_done", "X_prop", "delta_R", "delta_S"})

ASSUMES = (f"over each control sample (inputs held, one mode) the relative linear acceleration "
           f"of the two vehicles and each vehicle's angular acceleration stay within "
           f"{ACCEL_FACTOR:g} x the larger of the 6-DOF model's values at the sample's two ends "
           f"plus {ACCEL_MARGIN:g} m/s^2 / {ANGULAR_MARGIN:g} rad/s^2; the current is uniform "
           "in space; the trace follows the model (RK4 error neglected); body_clearance is "
           "1-Lipschitz in each hull point away from the back face of the ROV")


def rotations(att: np.ndarray) -> np.ndarray:
    """J1 (2.2) for an (n, 3) array of [phi, theta, psi]: (n, 3, 3), body to earth."""
    cf, sf = np.cos(att[:, 0]), np.sin(att[:, 0])
    ct, st = np.cos(att[:, 1]), np.sin(att[:, 1])
    cp, sp = np.cos(att[:, 2]), np.sin(att[:, 2])
    return np.stack([
        np.stack([cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st], axis=-1),
        np.stack([sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf], axis=-1),
        np.stack([-st, ct * sf, ct * cf], axis=-1)], axis=1)


def interval_inputs(times: np.ndarray, holds: Sequence[tuple[float, np.ndarray]]) -> np.ndarray:
    """The held input of every interval [times[k], times[k+1]]: the last controller sample
    at or before times[k] (``holds``: (time, input) in call order)."""
    if not holds:
        return np.zeros((max(len(times) - 1, 0), 8))
    ht = np.array([h[0] for h in holds])
    hu = np.array([np.asarray(h[1], dtype=float) for h in holds])
    idx = np.searchsorted(ht, np.asarray(times[:-1]) + 1e-12, side="right") - 1
    return hu[np.clip(idx, 0, len(hu) - 1)]


def plant_rates(rhs: ca.Function, x: np.ndarray, u: np.ndarray, c: np.ndarray) -> np.ndarray:
    """d/dt x of the joint plant at many points at once: (m, 24) from (m, 24), (m, 8), (m, 3)."""
    if len(x) == 0:
        return np.zeros((0, x.shape[1] if x.ndim == 2 else 24))
    return np.asarray(rhs.map(len(x))(x.T, u.T, c.T)).T


def _accelerations(f: np.ndarray, x: np.ndarray, R_a: np.ndarray,
                   R_r: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """|Da| (earth frame, relative), |dw_a|, |dw_r| at points with plant rates ``f``."""
    nu_a, nu_r = x[:, AUV_NU], x[:, ROV_NU]
    acc_a = np.einsum("nij,nj->ni", R_a, f[:, AUV_NU][:, :3] + np.cross(nu_a[:, 3:], nu_a[:, :3]))
    acc_r = np.einsum("nij,nj->ni", R_r, f[:, ROV_NU][:, :3] + np.cross(nu_r[:, 3:], nu_r[:, :3]))
    return (np.linalg.norm(acc_a - acc_r, axis=1), np.linalg.norm(f[:, AUV_NU][:, 3:], axis=1),
            np.linalg.norm(f[:, ROV_NU][:, 3:], axis=1))


def _sup(v: np.ndarray, rate: np.ndarray, h: np.ndarray) -> np.ndarray:
    """The largest value over each interval of a function with end values v and |f'| <= rate."""
    return 0.5 * (v[:-1] + v[1:] + rate * h)


def _inf(v: np.ndarray, rate: np.ndarray, h: np.ndarray) -> np.ndarray:
    return 0.5 * (v[:-1] + v[1:] - rate * h)


def _norm_jet(P: np.ndarray, Pd: np.ndarray, axes: list[int], acc: np.ndarray,
              speed: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Slope at the points and curvature bounds per interval of |P[:, axes]|."""
    p, pd = P[:, axes], Pd[:, axes]
    r = np.linalg.norm(p, axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(r > 0, np.sum(p * pd, axis=1) / r, np.nan)
        low = _inf(r, speed, h)
        hi = np.where(low > 0, acc + speed ** 2 / low, np.inf)
    return slope, np.column_stack([-acc, hi])


def between_samples(system: Any, trace: Trace,
                    holds: Sequence[tuple[float, np.ndarray]]) -> BetweenSamples:
    """The slopes, curvature bounds, rate bounds and steady quantities of a docking trace.

    ``system`` is the :class:`~hybridverify.sim.docking_system.DockingSystem` that ran it
    (its plant, current, ROV size and settings), ``holds`` the controller samples it held.
    """
    times = np.asarray(trace.times, dtype=float)
    x = np.asarray(trace.states, dtype=float)
    n = len(times)
    if n < 2:
        return BetweenSamples(steady=STEADY, assumes=ASSUMES)
    h = np.diff(times)
    u = interval_inputs(times, holds)
    constant = getattr(system.current, "constant", None)
    cur = (np.broadcast_to(constant, (n, 3)) if constant is not None else
           np.array([np.asarray(system.current(float(t)), dtype=float) for t in times]))
    # the model at both ends of every interval, with that interval's held input
    m = n - 1
    compiled = getattr(system, "compiled", None)
    rates = compiled.rates if compiled is not None else partial(plant_rates, system.plant.rhs)
    f = rates(np.vstack([x[:-1], x[1:]]), np.vstack([u, u]), np.vstack([cur[:-1], cur[1:]]))
    f0, f1 = f[:m], f[m:]
    R_a = rotations(x[:, AUV_ETA][:, 3:])
    R_r = rotations(x[:, ROV_ETA][:, 3:])
    a0 = _accelerations(f0, x[:-1], R_a[:-1], R_r[:-1])
    a1 = _accelerations(f1, x[1:], R_a[1:], R_r[1:])
    A = ACCEL_FACTOR * np.maximum(a0[0], a1[0]) + ACCEL_MARGIN            # |Da|
    dWa = ACCEL_FACTOR * np.maximum(a0[1], a1[1]) + ANGULAR_MARGIN        # |dw_a|
    dWr = ACCEL_FACTOR * np.maximum(a0[2], a1[2]) + ANGULAR_MARGIN        # |dw_r|
    # velocities at the points (the positions' rates do not depend on the input)
    fp = np.vstack([f0, f1[-1:]])
    dv = fp[:, AUV_ETA][:, :3] - fp[:, ROV_ETA][:, :3]
    d = x[:, AUV_ETA][:, :3] - x[:, ROV_ETA][:, :3]
    w_a, w_r = x[:, AUV_NU][:, 3:], x[:, ROV_NU][:, 3:]
    P = np.einsum("nji,nj->ni", R_r, d)                                   # J1^T d
    Pd = np.einsum("nji,nj->ni", R_r, dv) - np.cross(w_r, P)
    # sup over each interval of the speeds and sizes the bounds need
    V = _sup(np.linalg.norm(dv, axis=1), A, h)
    Wa = _sup(np.linalg.norm(w_a, axis=1), dWa, h)
    Wr = _sup(np.linalg.norm(w_r, axis=1), dWr, h)
    dist = np.linalg.norm(d, axis=1)
    Pmax = _sup(dist, V, h)
    speed = V + Wr * Pmax                                                 # |P'|
    acc = A + Wr * V + dWr * Pmax + Wr * speed                            # |P''|
    derivatives: dict[str, np.ndarray] = {}
    curvature: dict[str, np.ndarray] = {}
    with np.errstate(divide="ignore", invalid="ignore"):
        derivatives["dist_dock"] = np.where(dist > 0, np.sum(d * dv, axis=1) / dist, np.nan)
        low = _inf(dist, V, h)
        curvature["dist_dock"] = np.column_stack([-A, np.where(low > 0, A + V ** 2 / low,
                                                               np.inf)])
    derivatives["dist_rov"], curvature["dist_rov"] = _norm_jet(P, Pd, [0, 1], acc, speed, h)
    derivatives["dock_offset"], curvature["dock_offset"] = _norm_jet(P, Pd, [1, 2], acc, speed,
                                                                     h)
    for i, name in enumerate(("x_rel", "y_rel", "z_rel")):
        derivatives[name] = Pd[:, i]
        curvature[name] = np.column_stack([-acc, acc])
    latched = np.asarray(trace.quantities.get("latched", np.zeros(n, bool)), dtype=bool)
    derivatives["latch_margin"] = np.where(latched, np.nan, -derivatives["dist_dock"])
    curvature["latch_margin"] = -curvature["dist_dock"][:, ::-1]
    rates = {"body_clearance": _clearance_rate(system, P, R_r, R_a, V, Wa, Wr, h)}
    return BetweenSamples(derivatives=derivatives, curvature=curvature, rates=rates,
                          steady=STEADY, assumes=ASSUMES)


def _clearance_rate(system: Any, P: np.ndarray, R_r: np.ndarray, R_a: np.ndarray,
                    V: np.ndarray, Wa: np.ndarray, Wr: np.ndarray, h: np.ndarray) -> np.ndarray:
    """|d/dt body_clearance| bounds per interval: the fastest hull point in the ROV frame.

    The body distance (DockingSystem._body_distance) is 1-Lipschitz in the point except
    across the bore's exit in the back face of the ROV (x = L, radial < dock radius), where
    the exit is not modelled; an interval in which a hull point may reach it gets no bound.
    """
    half = 0.5 * float(system.lauv.length)
    L = float(system.rov.size[0])
    R = float(system.settings.dock_radius)
    axis = np.einsum("nji,nj->ni", R_r, R_a[:, :, 0])                  # AUV axis, ROV frame
    out = np.zeros(len(h))
    for k in (half, 0.0, -half):
        Q = P + k * axis
        q_rate = V + abs(k) * Wa                                         # |Q'| in earth frame
        rate = q_rate + Wr * _sup(np.linalg.norm(Q, axis=1), q_rate, h)
        # the bore's exit disc (x = L, radial < dock radius) is within reach
        crosses = (_sup(Q[:, 0], rate, h) >= L) & (-_sup(-Q[:, 0], rate, h) <= L)
        near_axis = _inf(np.hypot(Q[:, 1], Q[:, 2]), rate, h) < R
        out = np.maximum(out, np.where(crosses & near_axis, np.inf, rate))
    return out
