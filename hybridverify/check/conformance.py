"""Reachset conformance of the reduced model (5.5)-(5.8) against the 6-DOF LAUV (measured).

In the check layer: it flies the regulation layer (control/autopilot.py) with a reach tube, and
the reach layer imports neither control nor sim (tests/test_layering.py).

Syntax:   runs = fly_6dof(tube, starts, deviations); res = runs.residual_max()
          table = measure_mismatch(spec, count=40, seed=1, safety_factor=1.5)
          report = adversarial_6dof(tube, count=200, seed=3)
Method:   in the sense of reachset conformance (Roehm and Althoff): the 6-DOF LAUV (4.1)-(4.2)
          is flown under the tube's certified strategy as the vehicle runs it (the rudder of
          ``Tube.policy`` evaluated every control period and held, the surge and depth held by
          the regulation layer, control/autopilot.py), from inside states of the tube, under
          piecewise-constant currents inside the box; along every trace, each channel of the
          reduced model gets its residual
              e_x   = x'_6dof   - (U cos psi + ucx + dx)              (5.5), m/s
              e_y   = y'_6dof   - (U sin psi + vcy + dy)              (5.6), m/s
              e_yaw = psi''_6dof - (a r + c |r| r + b delta_held)     (5.8), rad/s^2
          with r = psi' the heading rate (Euler rate, so (5.7) holds exactly) and delta_held the
          rudder applied (the hold is a term of its own, reach/disturbance.py), taken at every
          control sample (20 Hz) until the dock plane x = 0 is reached.  The ``[mismatch]``
          bound of a channel is the largest |e| seen times a stated safety factor.
Meaning:  a measured bound, not a proof: it covers the traces flown, and a test re-runs a small
          version and checks the declared table still covers what it measures
          (tests/reach/test_reach_conformance.py).  The tube is proved GIVEN the bound
          (membership.py); docs/reach.md, "Model mismatch", says which is which.
Frames:   the ROV heads along earth x at u_rov over ground from the origin (table 6.1), so the
          ROV frame is the earth frame shifted by u_rov t; the current is earth-fixed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.vehicles import LAUV

#: the control period of the simulation layer (sim/closed_loop.py: sample_time = 0.05 s)
CONTROL_PERIOD = 0.05
SUBSTEPS = 5            # RK4 steps per control period
#: ROV front face: half-width (y) and half-height (z) of its 2.1 x 1.6 x 1.7 m body, m
ROV_HALF_WIDTH, ROV_HALF_HEIGHT = 0.8, 0.85


@lru_cache(maxsize=4)
def _functions(surge: float, period: float, substeps: int):
    """Compiled (step, observe): one held control period of the 6-DOF loop, and the reduced
    quantities [x', y', psi', psi''] of a 6-DOF state (earth-frame rates)."""
    lauv = LAUV()
    ap = LAUVAutopilot(lauv)
    speed = ap.scheduled_speed(surge)
    x = ca.SX.sym("x", 12)
    dr = ca.SX.sym("dr")
    vc = ca.SX.sym("vc", 3)
    eta, nu = [x[i] for i in range(6)], [x[i] for i in range(6, 12)]
    inputs, _ = ap.inputs(eta, nu, References(psi=0.0, depth=0.0, surge=surge, rudder=dr),
                          speed=speed)
    u = ca.vertcat(*inputs)
    f = lauv._derivative_function
    h = period / substeps
    xk = x
    for _ in range(substeps):
        k1 = f(xk, u, vc)
        k2 = f(xk + 0.5 * h * k1, u, vc)
        k3 = f(xk + 0.5 * h * k2, u, vc)
        k4 = f(xk + h * k3, u, vc)
        xk = xk + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    step = ca.Function("held_step", [x, dr, vc], [xk, u[1]])
    xd = f(x, u, vc)
    phi, theta = x[3], x[4]
    psid = (x[10] * ca.sin(phi) + x[11] * ca.cos(phi)) / ca.cos(theta)
    psidd = ca.mtimes(ca.jacobian(psid, x), xd)
    observe = ca.Function("observe", [x, dr, vc], [ca.vertcat(xd[0], xd[1], psid, psidd)])
    return step, observe


@dataclass(frozen=True)
class SixDofRuns:
    """Traces of the 6-DOF LAUV flying the held certified strategy (arrays over traces)."""

    times: np.ndarray        # (T,) s
    reduced: np.ndarray      # (S, T, 4) ROV-frame [x, y, psi, psi'] at the samples
    depth: np.ndarray        # (S, T) z (m, down)
    residual: np.ndarray     # (S, T, 3) [e_x, e_y, e_yaw]; NaN after the crossing
    active: np.ndarray       # (S, T) before the dock plane x = 0 was reached
    cross: np.ndarray        # (S, 3) [y, z, psi] where x = 0 was crossed (NaN: not reached)
    cross_time: np.ndarray   # (S,) s (NaN: not reached)
    rho: float
    k: float

    def residual_max(self) -> np.ndarray:
        """max |e| per channel over every active sample of every trace (3,)."""
        r = np.abs(self.residual[self.active])
        return r.max(axis=0) if r.size else np.zeros(3)

    @property
    def dock_distance(self) -> np.ndarray:
        """hypot(y, z) at the crossing of the dock plane (NaN when not reached), m."""
        return np.hypot(self.cross[:, 0], self.cross[:, 1])

    def outcome(self, dock_radius: float = 0.5) -> np.ndarray:
        """"docked" (through the dock mouth), "collided" (the ROV's front face outside the
        mouth) or "missed" (beside the ROV, or the plane not reached)."""
        d = self.dock_distance
        y, z = np.abs(self.cross[:, 0]), np.abs(self.cross[:, 1])
        hit_face = (y < ROV_HALF_WIDTH) & (z < ROV_HALF_HEIGHT)
        return np.where(d < dock_radius, "docked",
                        np.where(np.isfinite(d) & hit_face, "collided", "missed"))

    def tube_distance(self, budget: float) -> np.ndarray:
        """The reduced target distance of the claim, min over the time budget: the smaller of
        the closest sample and the crossing value sqrt(y^2 + k psi^2) (5.10), m."""
        x, y, psi = (self.reduced[..., i] for i in range(3))
        d = np.sqrt(x ** 2 + y ** 2 + self.k * psi ** 2)
        d = np.where(self.active & (self.times[None] <= budget + 1e-9), d, np.inf).min(axis=1)
        c = np.sqrt(self.cross[:, 0] ** 2 + self.k * self.cross[:, 2] ** 2)
        c = np.where(np.isfinite(c) & (self.cross_time <= budget + 1e-9), c, np.inf)
        return np.minimum(d, c)


def fly_6dof(tube, starts: np.ndarray, deviations: np.ndarray, duration: float | None = None,
             *, surge0: float | None = None, roll0: float = 0.0,
             period: float = CONTROL_PERIOD) -> SixDofRuns:
    """Fly the held certified strategy on the 6-DOF LAUV from ROV-frame starts (S, 4) with
    piecewise-constant deviations (S, K, 2) over the tube horizon (the last piece after it).

    The initial 6-DOF state: at the start's position and heading, level (roll ``roll0``),
    surge ``surge0`` through the water (default the tube's U), no sway, yaw rate = psi'.
    """
    m = tube.model
    U = float(m.U)
    T = float(tube.horizon)
    duration = T + 3.0 if duration is None else float(duration)
    step, observe = _functions(U, float(period), SUBSTEPS)
    starts = np.atleast_2d(np.asarray(starts, dtype=float))
    devs = np.asarray(deviations, dtype=float)
    S, K = devs.shape[0], devs.shape[1]
    if starts.shape[0] != S:
        raise ValueError("one deviation history per start")
    policies = [tube.policy(s0, -T) for s0 in starts]
    if any(p is None for p in policies):
        raise ValueError("every start must be inside the tube at t = -T")
    nsteps = int(math.ceil(duration / period - 1e-9))
    stepN, obsN = step.map(S), observe.map(S)
    x = np.zeros((12, S))
    x[0], x[1], x[5] = starts[:, 0], starts[:, 1], starts[:, 2]
    x[3] = roll0
    x[6] = U if surge0 is None else surge0
    x[11] = starts[:, 3]
    nominal = np.array([m.nominal[0], m.nominal[1], 0.0])
    times = np.arange(nsteps + 1) * period
    reduced = np.full((S, nsteps + 1, 4), np.nan)
    depth = np.full((S, nsteps + 1), np.nan)
    residual = np.full((S, nsteps + 1, 3), np.nan)
    active = np.zeros((S, nsteps + 1), dtype=bool)
    cross = np.full((S, 3), np.nan)
    cross_time = np.full(S, np.nan)
    alive = np.ones(S, dtype=bool)
    prev = None
    for i in range(nsteps + 1):
        t = i * period
        piece = min(int(t / T * K + 1e-9), K - 1)
        vc = (nominal[:, None] + np.vstack([devs[:, piece].T, np.zeros((1, S))]))
        z = np.column_stack([x[0] - m.u_rov * t, x[1], x[5], np.zeros(S)])
        obs0 = np.asarray(obsN(x, np.zeros((1, S)), vc))
        z[:, 3] = obs0[2]
        # crossing of x = 0 between the last sample and this one (linear interpolation)
        newly = alive & (z[:, 0] >= 0.0)
        if i > 0 and newly.any():
            zp, dp = prev
            w = (0.0 - zp[newly, 0]) / (z[newly, 0] - zp[newly, 0])
            cross[newly, 0] = zp[newly, 1] + w * (z[newly, 1] - zp[newly, 1])
            cross[newly, 1] = dp[newly] + w * (x[2, newly] - dp[newly])
            cross[newly, 2] = zp[newly, 2] + w * (z[newly, 2] - zp[newly, 2])
            cross_time[newly] = t - period + w * period
        alive &= ~newly
        reduced[:, i], depth[:, i] = z, x[2]
        active[:, i] = alive
        if i == nsteps or not alive.any():
            break
        dr = np.array([p.control(z[j], t) for j, p in enumerate(policies)])
        obs = np.asarray(obsN(x, dr[None], vc))
        a_, c_, b_ = m.a, m.c, m.b
        r = obs[2]
        residual[:, i, 0] = obs[0] - (U * np.cos(x[5]) + vc[0])
        residual[:, i, 1] = obs[1] - (U * np.sin(x[5]) + vc[1])
        residual[:, i, 2] = obs[3] - (a_ * r + c_ * np.abs(r) * r + b_ * dr)
        residual[~alive, i] = np.nan
        prev = (z, x[2].copy())
        x_new, _ = stepN(x, dr[None], vc)
        x = np.asarray(x_new)
    return SixDofRuns(times=times, reduced=reduced, depth=depth, residual=residual,
                      active=active, cross=cross, cross_time=cross_time, rho=float(m.rho),
                      k=float(m.k))


def corner_histories(bound: tuple[float, float], pieces: int, count: int, seed: int,
                     random_values: bool = False) -> np.ndarray:
    """Deviation histories (count, pieces, 2): the four constant corners first, then random
    piecewise-constant ones, bang-bang at the corners or (``random_values``) uniform in the box."""
    bx, by = bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    rng = np.random.default_rng(seed)
    out = [np.repeat(corners[:, None], pieces, axis=1)]
    extra = max(0, count - 4)
    if random_values:
        out.append(rng.uniform(-1, 1, size=(extra, pieces, 2)) * np.array([bx, by]))
    else:
        out.append(corners[rng.integers(0, 4, size=(extra, pieces))])
    return np.concatenate(out)[:count]


def inside_starts(tube, count: int, seed: int, box: dict[str, tuple[float, float]] | None = None
                  ) -> np.ndarray:
    """``count`` states the tube calls inside at t = -T, drawn uniformly from a box of
    (x, y, psi, r) (default: the region around the test plan's direct-dock start)."""
    box = box or {"x": (-3.6, -0.6), "y": (-1.0, 0.8), "psi": (-0.55, 0.0), "r": (-0.03, 0.03)}
    rng = np.random.default_rng(seed)
    lo = np.array([box[k][0] for k in ("x", "y", "psi", "r")])
    hi = np.array([box[k][1] for k in ("x", "y", "psi", "r")])
    found = []
    for _ in range(200):
        S = lo + (hi - lo) * rng.uniform(size=(4000, 4))
        ins, _ = tube.inside_many(S, -tube.horizon)
        found.extend(S[ins])
        if len(found) >= count:
            break
    if len(found) < count:
        raise ValueError(f"only {len(found)} inside states found in the box")
    return np.asarray(found[:count])


#: the operating settings measured: (nominal current [ucx, vcy] in the ROV frame, LAUV surge
#: through the water): the spec's own, and the test plan's direct-dock start (problem 4 case 5:
#: 0.3 m/s cross current at 1.0 m/s over ground, surge hypot(1.0, 0.3) as check/tubes.py sets)
SETTINGS = (((0.0, 0.0), 1.0), ((0.0, 0.3), math.hypot(1.0, 0.3)))


def operating_tube(spec, nominal: tuple[float, float], surge: float):
    """The tube whose inside states span the operating box: the spec without its [mismatch]
    (the reduced model with the hold), at one setting."""
    import dataclasses
    from hybridverify.reach.tube import Tube
    base = dataclasses.replace(spec, mismatch=None)
    return Tube(base.with_overrides(current_nominal=nominal, surge=surge))


def measure_mismatch(spec, count: int = 40, histories: int = 4, seed: int = 1,
                     safety_factor: float = 1.5, settings=SETTINGS) -> dict:
    """The conformance measurement: at each setting, fly ``count`` inside starts of the
    operating tube, each under ``histories`` current histories (the constant corners, then
    random bang-bang), and return the largest residual per channel over all traces and the
    table bound (times ``safety_factor``)."""
    worst = np.zeros(3)
    traces = samples = 0
    outcomes: dict[str, int] = {}
    for i, (nominal, surge) in enumerate(settings):
        tube = operating_tube(spec, nominal, surge)
        starts = inside_starts(tube, count, seed + 100 * i)
        S = np.repeat(starts, histories, axis=0)
        devs = np.concatenate([corner_histories(tube.model.bound, 10, histories, seed + j)
                               for j in range(count)])
        runs = fly_6dof(tube, S, devs)
        worst = np.maximum(worst, runs.residual_max())
        traces += S.shape[0]
        samples += int(runs.active.sum())
        for o in runs.outcome():
            outcomes[str(o)] = outcomes.get(str(o), 0) + 1
    return {"channels": ["x", "y", "yaw"], "max_residual": worst.tolist(),
            "bound": (worst * safety_factor).tolist(), "safety_factor": safety_factor,
            "traces": traces, "samples": samples, "outcomes": outcomes}


def adversarial_6dof(tube, count: int = 200, seed: int = 0, corners: int = 4,
                     bang_bang: int = 4, uniform: int = 4, pieces: int = 10,
                     box: dict[str, tuple[float, float]] | None = None) -> dict:
    """The adversarial 6-DOF evaluation: ``count`` states the tube calls inside at t = -T,
    each flown by the held certified strategy on the 6-DOF LAUV under the four constant
    corner currents, ``bang_bang`` random piecewise-constant corner histories and ``uniform``
    random piecewise-constant histories inside the box (``pieces`` pieces over T).  Counts
    docked / missed / collided at the dock plane, the traces whose reduced distance never came
    within rho in the budget T (the claim, read on the 6-DOF vehicle), and the worst dock
    distance at the crossing."""
    starts = inside_starts(tube, count, seed, box)
    per = corners + bang_bang + uniform
    devs = []
    for j in range(count):
        c = corner_histories(tube.model.bound, pieces, corners + bang_bang, seed + 1 + j)
        u = corner_histories(tube.model.bound, pieces, 4 + uniform, seed + 7919 + j,
                             random_values=True)[4:]
        devs.append(np.concatenate([c, u]))
    S = np.repeat(starts, per, axis=0)
    runs = fly_6dof(tube, S, np.concatenate(devs))
    out = runs.outcome()
    d = runs.dock_distance
    td = runs.tube_distance(tube.horizon)
    _, margin = tube.inside_many(starts, -tube.horizon)
    return {"states": int(count), "histories_per_state": int(per), "traces": int(S.shape[0]),
            "docked": int((out == "docked").sum()), "missed": int((out == "missed").sum()),
            "collided": int((out == "collided").sum()),
            "claim_violations": int((td > tube.model.rho).sum()),
            "worst_dock_distance": float(np.nanmax(np.where(np.isfinite(d), d, np.inf))),
            "worst_tube_distance": float(td.max()), "min_margin": float(margin.min()),
            "runs": runs}


def main(argv: list[str] | None = None) -> int:
    """``python -m hybridverify.check.conformance [SPEC] [COUNT]``: re-run the measurement
    and print the [mismatch] table it supports."""
    import sys
    from hybridverify.reach import load_spec
    args = sys.argv[1:] if argv is None else argv
    spec = load_spec(args[0] if args else "docking_6dof")
    count = int(args[1]) if len(args) > 1 else 40
    sf = spec.mismatch.safety_factor if spec.mismatch is not None else 1.5
    res = measure_mismatch(spec, count=count, safety_factor=sf)
    print(f"# {res['traces']} traces, {res['samples']} samples, outcomes {res['outcomes']}")
    print(f"# max residual x {res['max_residual'][0]:.4f} m/s, y {res['max_residual'][1]:.4f} "
          f"m/s, yaw {res['max_residual'][2]:.4f} rad/s^2; safety factor {sf:g}")
    print("[mismatch]")
    for name, b in zip(res["channels"], res["bound"]):
        print(f"{name} = {math.ceil(b * 1e4) / 1e4:.4f}")
    print(f"safety_factor = {sf:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
