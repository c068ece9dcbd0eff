"""Reachset conformance of the reduced models against the 6-DOF LAUV (measured).

In the check layer: it flies the regulation layer (control/autopilot.py) with a reach tube, and
the reach layer imports neither control nor sim (tests/test_layering.py).

Syntax:   runs = fly_6dof(tube, starts, deviations, initial="trim"); res = runs.residual_max()
          table = measure_mismatch(spec, count=40, seed=1, safety_factor=1.5)
          report = adversarial_6dof(tube, count=200, seed=3)
          python -m hybridverify.check.conformance docking_6dof [COUNT] [--model yaw|sway|both]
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
5-state:  on the same traces, the residuals against the 5-state model [x, y, psi, v, r] whose
          sway and yaw rows are those of the steering subsystem (5.37)-(5.38) with the
          quadratic damping of the same 6-DOF rows (vehicles.sway_yaw_rows), v the sway
          velocity through the water (step 1 of the sway-state reach model, docs/reach.md):
              e_x   = x'_6dof   - (U cos psi - v sin psi + ucx + dx),  m/s
              e_y   = y'_6dof   - (U sin psi + v cos psi + vcy + dy),  m/s
              e_v   = v'_6dof   - (sway row of (5.38)),                m/s^2
              e_yaw = psi''_6dof - (yaw row of (5.38)),                rad/s^2
          ``--model sway`` prints them, with the pivot length l = -b_v/b_r and the zeros of
          y and y_p = y + l psi (vehicles.pivot_length, vehicles.lateral_zeros).
Start:    the measurement starts every trace from the trimmed flight (``initial="trim"``,
          :func:`trimmed_state`): the LAUV flies at a roll of about -6.7 deg, where the
          restoring moment z_G W sin phi balances the propeller torque K_prop X_prop, with a
          small sway (0.003 m/s) and pitch; a start at phi = 0 (``initial="level"``) adds a
          roll transient over the first 0.5 s (p' ~ 8 rad/s^2 at t = 0) that is an artefact
          of the test, not of the vehicle in flight, and that reaches the sway residual through
          the inertia coupling M[1,3] = -m z_G (docs/reach.md, "Model mismatch").  The trim is
          flown, not solved: 20 s of the same held loop at zero rudder from level flight, so
          it is the steady state of the loop the test flies (regulation layer, hold, RK4)
          without a second formulation of it; at zero rudder that steady flight is a slow
          turn (r = -0.0024 rad/s from the roll trim), not an equilibrium of the heading, so
          only the attitude, depth and velocities are taken from it (position, heading and
          heading rate are the start's).  Its convergence is checked.
Meaning:  a measured bound, not a proof: it covers the traces flown, and a test re-runs a small
          version and checks the declared table still covers what it measures
          (tests/reach/test_reach_conformance.py).  The tube is proved GIVEN the bound
          (membership.py); docs/reach.md, "Model mismatch", says which is which.
Frames:   the ROV heads along earth x at u_rov over ground from the origin (table 6.1), so the
          ROV frame is the earth frame shifted by u_rov t; the current is earth-fixed.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from functools import lru_cache

import casadi as ca
import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.errors import InputError
from hybridverify.vehicles import LAUV, lateral_zeros, pivot_length, sway_yaw_rows

#: the control period of the simulation layer (sim/closed_loop.py: sample_time = 0.05 s)
CONTROL_PERIOD = 0.05
SUBSTEPS = 5            # RK4 steps per control period
#: ROV front face: half-width (y) and half-height (z) of its 2.1 x 1.6 x 1.7 m body, m
ROV_HALF_WIDTH, ROV_HALF_HEIGHT = 0.8, 0.85
#: the residual channels of each reduced model: "yaw" the reach model (5.5)-(5.8) of the
#: [mismatch] table, "sway" the 5-state model with the (5.37)-(5.38) rows
MODEL_CHANNELS = {"yaw": ("x", "y", "yaw"), "sway": ("x", "y", "sway", "yaw")}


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
    observe = ca.Function("observe", [x, dr, vc],
                          [ca.vertcat(xd[0], xd[1], psid, psidd, xd[7])])
    return step, observe


#: the states of the 6-DOF vector [x, y, z, phi, theta, psi, u, v, w, p, q, r] a trimmed start
#: takes from the trimmed flight: depth, roll, pitch, and the velocities but the yaw rate
TRIMMED_STATES = (2, 3, 4, 6, 7, 8, 9, 10)
TRIM_SECONDS = 20.0


@lru_cache(maxsize=8)
def _trimmed(surge: float, period: float, substeps: int) -> tuple[float, ...]:
    step, _ = _functions(surge, period, substeps)
    x = np.zeros(12)
    x[6] = surge
    prev = x
    for _ in range(int(round(TRIM_SECONDS / period))):
        prev, x = x, np.asarray(step(x, 0.0, np.zeros(3))[0]).ravel()
    change = np.abs(x - prev)[list(TRIMMED_STATES)].max()
    if not change < 1e-6 * period / CONTROL_PERIOD:
        raise RuntimeError(f"the trimmed flight at {surge} m/s has not settled after "
                           f"{TRIM_SECONDS:g} s (change {change:.2e} per period)")
    return tuple(float(q) for q in x)


def trimmed_state(surge: float, period: float = CONTROL_PERIOD) -> np.ndarray:
    """The 6-DOF state (12,) of the trimmed flight at ``surge`` through the water: the held loop
    of the test (regulation layer for surge and depth, zero rudder, still water) flown for 20 s
    from level flight, settled to < 1e-6 per control period in depth, roll, pitch and the
    velocities (a RuntimeError otherwise).  At 1 m/s: phi = -6.69 deg, v = 0.0029 m/s."""
    return np.array(_trimmed(float(surge), float(period), SUBSTEPS))


@dataclass(frozen=True)
class SixDofRuns:
    """Traces of the 6-DOF LAUV flying the held certified strategy (arrays over traces)."""

    times: np.ndarray        # (T,) s
    reduced: np.ndarray      # (S, T, 4) ROV-frame [x, y, psi, psi'] at the samples
    depth: np.ndarray        # (S, T) z (m, down)
    residual: np.ndarray     # (S, T, 3) [e_x, e_y, e_yaw] of (5.5)-(5.8); NaN after the crossing
    residual_sway: np.ndarray  # (S, T, 4) [e_x, e_y, e_v, e_yaw] of the 5-state model; NaN after
    active: np.ndarray       # (S, T) before the dock plane x = 0 was reached
    cross: np.ndarray        # (S, 3) [y, z, psi] where x = 0 was crossed (NaN: not reached)
    cross_time: np.ndarray   # (S,) s (NaN: not reached)
    rho: float
    k: float

    def residual_max(self, model: str = "yaw") -> np.ndarray:
        """max |e| per channel over every active sample of every trace: (3,) for the reduced
        model (5.5)-(5.8) (``model="yaw"``), (4,) for the 5-state model (``"sway"``)."""
        if model not in MODEL_CHANNELS:
            raise ValueError(f"model {model!r}: one of {sorted(MODEL_CHANNELS)}")
        res = self.residual if model == "yaw" else self.residual_sway
        r = np.abs(res[self.active])
        return r.max(axis=0) if r.size else np.zeros(res.shape[-1])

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
             *, surge0: float | None = None, roll0: float = 0.0, initial: str = "level",
             period: float = CONTROL_PERIOD, policies=None) -> SixDofRuns:
    """Fly the held certified strategy on the 6-DOF LAUV from ROV-frame starts (S, n) of the
    tube's model (n = 4: [x, y, psi, r]; n = 5, "lauv-sway": [x, y, psi, v, r], v the sway
    through the water, set in the 6-DOF start after the trim) with piecewise-constant
    deviations (S, K, 2) over the tube horizon (the last piece after it); ``policies`` (one
    per start) replaces the tube's certified ones (``Tube.policy``) when given.

    The initial 6-DOF state: at the start's position and heading, yaw rate = psi', and
    ``initial="level"``: level (roll ``roll0``), surge ``surge0`` through the water (default
    the tube's U), no sway; ``initial="trim"``: depth, attitude and the other velocities of
    the trimmed flight at the tube's U (:func:`trimmed_state`; surge ``surge0`` if given).
    """
    if initial not in ("level", "trim"):
        raise ValueError(f"initial {initial!r}: 'level' or 'trim'")
    if initial == "trim" and roll0 != 0.0:
        raise ValueError("roll0 is for a level start; a trimmed start takes the trim's roll")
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
    n = int(tube.model.n)
    if starts.shape[1] != n:
        raise ValueError(f"starts need {n} columns ({', '.join(tube.model.state_names)})")
    if policies is None:
        # one certified policy per distinct start (a start flown under several histories
        # repeats its row)
        unique: dict[bytes, object] = {}
        policies = [unique.setdefault(s0.tobytes(), tube.policy(s0, -T))
                    if s0.tobytes() not in unique else unique[s0.tobytes()] for s0 in starts]
        if any(p is None for p in policies):
            raise ValueError("every start must be inside the tube at t = -T")
    elif len(policies) != S:
        raise ValueError("one policy per start")
    nsteps = int(math.ceil(duration / period - 1e-9))
    stepN, obsN = step.map(S), observe.map(S)
    x = np.zeros((12, S))
    x[0], x[1], x[5] = starts[:, 0], starts[:, 1], starts[:, 2]
    x[3] = roll0
    x[6] = U
    if initial == "trim":
        trim = trimmed_state(U, period)
        for i in TRIMMED_STATES:
            x[i] = trim[i]
    if surge0 is not None:
        x[6] = surge0
    x[11] = starts[:, n - 1]
    if n == 5:
        x[7] = starts[:, 3]
    rows = sway_yaw_rows(LAUV(), U)
    nominal = np.array([m.nominal[0], m.nominal[1], 0.0])
    times = np.arange(nsteps + 1) * period
    reduced = np.full((S, nsteps + 1, 4), np.nan)
    depth = np.full((S, nsteps + 1), np.nan)
    residual = np.full((S, nsteps + 1, 3), np.nan)
    residual_sway = np.full((S, nsteps + 1, 4), np.nan)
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
        zp_ = z if n == 4 else np.column_stack([z[:, :3], x[7], z[:, 3]])
        dr = np.array([p.control(zp_[j], t) for j, p in enumerate(policies)])
        obs = np.asarray(obsN(x, dr[None], vc))
        a_, c_, b_ = m.a, m.c, m.b
        r = obs[2]
        residual[:, i, 0] = obs[0] - (U * np.cos(x[5]) + vc[0])
        residual[:, i, 1] = obs[1] - (U * np.sin(x[5]) + vc[1])
        residual[:, i, 2] = obs[3] - (a_ * r + c_ * np.abs(r) * r + b_ * dr)
        residual[~alive, i] = np.nan
        psi, v = x[5], x[7]
        v_rate, r_rate = rows.rates(v, r, dr)
        residual_sway[:, i, 0] = obs[0] - (U * np.cos(psi) - v * np.sin(psi) + vc[0])
        residual_sway[:, i, 1] = obs[1] - (U * np.sin(psi) + v * np.cos(psi) + vc[1])
        residual_sway[:, i, 2] = obs[4] - v_rate
        residual_sway[:, i, 3] = obs[3] - r_rate
        residual_sway[~alive, i] = np.nan
        prev = (z, x[2].copy())
        x_new, _ = stepN(x, dr[None], vc)
        x = np.asarray(x_new)
    return SixDofRuns(times=times, reduced=reduced, depth=depth, residual=residual,
                      residual_sway=residual_sway,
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


def inside_starts(tube, count: int, seed: int, box: dict[str, tuple[float, float]] | None = None,
                  batch: int = 4000) -> np.ndarray:
    """``count`` states the tube calls inside at t = -T, drawn uniformly from a box of
    (x, y, psi, r) (default: the region around the test plan's direct-dock start); for a
    "lauv-sway" tube with v = the trimmed flight's sway (:func:`trimmed_state`)."""
    box = box or {"x": (-3.6, -0.6), "y": (-1.0, 0.8), "psi": (-0.55, 0.0), "r": (-0.03, 0.03)}
    rng = np.random.default_rng(seed)
    lo = np.array([box[k][0] for k in ("x", "y", "psi", "r")])
    hi = np.array([box[k][1] for k in ("x", "y", "psi", "r")])
    found = []
    for _ in range(200):
        S = lo + (hi - lo) * rng.uniform(size=(batch, 4))
        if tube.model.n == 5:     # the sway of the trimmed flight
            S = np.insert(S, 3, trimmed_state(tube.model.U)[7], axis=1)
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


#: the transfer time (s) of the pivot-chain law the "lauv-sway" conformance traces fly
SWAY_TRANSFER = 10.0


def yaw_twin(spec):
    """The "lauv-yaw" spec of the same problem as a "lauv-sway" spec (no sway keys): its held
    operating tube gives the starts of the 5-state conformance traces."""
    import dataclasses
    m = dataclasses.replace(spec.model, dynamics="lauv-yaw", sway_limit=None,
                            yaw_rate_limit=None)
    o = dataclasses.replace(spec.options, slice_v=None)
    return dataclasses.replace(spec, model=m, options=o, mismatch=None)


def sway_traces(spec, nominal, surge, count: int, histories: int, seed: int, initial: str):
    """The 5-state conformance traces of a "lauv-sway" spec at one setting: the inside states
    of the held 4-state operating tube of the same problem (:func:`yaw_twin`; the region the
    docking_6dof measurement flies), with v = the trimmed sway, each flown by the pivot-chain
    law (reach/pivot_chain.py) tracking its rest-to-rest reference over SWAY_TRANSFER s,
    sampled and held, under ``histories`` current histories.  The pivot-chain tube's own
    inside states are too few to span the operating box (docs/reach.md, "Sway as a state")."""
    from hybridverify.reach.pivot_chain import PivotTrackingPolicy
    tube4 = operating_tube(yaw_twin(spec), nominal, surge)
    tube5 = operating_tube(spec, nominal, surge)
    starts4 = inside_starts(tube4, count, seed)
    starts = np.insert(starts4, 3, trimmed_state(tube5.model.U)[7], axis=1)
    S = np.repeat(starts, histories, axis=0)
    devs = np.concatenate([corner_histories(tube5.model.bound, 10, histories, seed + j)
                           for j in range(count)])
    pols = [PivotTrackingPolicy.transfer(tube5.strategy, s0, SWAY_TRANSFER) for s0 in S]
    return fly_6dof(tube5, S, devs, initial=initial, policies=pols)


def measure_mismatch(spec, count: int = 40, histories: int = 4, seed: int = 1,
                     safety_factor: float = 1.5, settings=SETTINGS,
                     initial: str = "trim") -> dict:
    """The conformance measurement: at each setting, fly ``count`` inside starts of the
    operating tube from the trimmed flight (``initial``, see :func:`fly_6dof`), each under
    ``histories`` current histories (the constant corners, then random bang-bang), and return
    the largest residual per channel over all traces and the table bound (times
    ``safety_factor``) for the reduced model (5.5)-(5.8) (top level, the spec's [mismatch]
    channels) and for the 5-state model (under ``"sway"``, same traces)."""
    worst = np.zeros(3)
    worst_sway = np.zeros(4)
    traces = samples = 0
    outcomes: dict[str, int] = {}
    for i, (nominal, surge) in enumerate(settings):
        if spec.model.dynamics == "lauv-sway":
            runs = sway_traces(spec, nominal, surge, count, histories, seed + 100 * i, initial)
            S = runs.reduced
        else:
            tube = operating_tube(spec, nominal, surge)
            starts = inside_starts(tube, count, seed + 100 * i)
            S = np.repeat(starts, histories, axis=0)
            devs = np.concatenate([corner_histories(tube.model.bound, 10, histories, seed + j)
                                   for j in range(count)])
            runs = fly_6dof(tube, S, devs, initial=initial)
        worst = np.maximum(worst, runs.residual_max())
        worst_sway = np.maximum(worst_sway, runs.residual_max("sway"))
        traces += S.shape[0]
        samples += int(runs.active.sum())
        for o in runs.outcome():
            outcomes[str(o)] = outcomes.get(str(o), 0) + 1
    return {"channels": list(MODEL_CHANNELS["yaw"]), "max_residual": worst.tolist(),
            "bound": (worst * safety_factor).tolist(), "safety_factor": safety_factor,
            "traces": traces, "samples": samples, "outcomes": outcomes, "initial": initial,
            "sway": {"channels": list(MODEL_CHANNELS["sway"]),
                     "max_residual": worst_sway.tolist(),
                     "bound": (worst_sway * safety_factor).tolist()}}


def adversarial_6dof(tube, count: int = 200, seed: int = 0, corners: int = 4,
                     bang_bang: int = 4, uniform: int = 4, pieces: int = 10,
                     box: dict[str, tuple[float, float]] | None = None,
                     initial: str = "level", batch: int = 4000) -> dict:
    """The adversarial 6-DOF evaluation: ``count`` states the tube calls inside at t = -T,
    each flown by the held certified strategy on the 6-DOF LAUV under the four constant
    corner currents, ``bang_bang`` random piecewise-constant corner histories and ``uniform``
    random piecewise-constant histories inside the box (``pieces`` pieces over T).  Counts
    docked / missed / collided at the dock plane, the traces whose reduced distance never came
    within rho in the budget T (the claim, read on the 6-DOF vehicle), and the worst dock
    distance at the crossing.  ``initial``: the 6-DOF start (:func:`fly_6dof`)."""
    starts = inside_starts(tube, count, seed, box, batch)
    per = corners + bang_bang + uniform
    devs = []
    for j in range(count):
        c = corner_histories(tube.model.bound, pieces, corners + bang_bang, seed + 1 + j)
        u = corner_histories(tube.model.bound, pieces, 4 + uniform, seed + 7919 + j,
                             random_values=True)[4:]
        devs.append(np.concatenate([c, u]))
    S = np.repeat(starts, per, axis=0)
    runs = fly_6dof(tube, S, np.concatenate(devs), initial=initial)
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
            "starts_outside_target": int((tube.model.distance(starts) > tube.model.rho).sum()),
            "runs": runs}


MODEL_UNITS = {"x": "m/s", "y": "m/s", "sway": "m/s^2", "yaw": "rad/s^2"}


def _positive_int(text: str) -> int:
    import argparse
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive whole number of starts")
    return n


def _print_table(title: str, channels, worst, sf: float, note: str = "") -> None:
    """A [mismatch] table: the largest residual per channel times the safety factor, rounded up
    to 1e-4."""
    seen = ", ".join(f"{c} {w:.4f} {MODEL_UNITS[c]}" for c, w in zip(channels, worst))
    print(f"# {title}: max residual {seen}; safety factor {sf:g}")
    print("[mismatch]" + note)
    for c, w in zip(channels, worst):
        print(f"{c} = {math.ceil(w * sf * 1e4) / 1e4:.4f}")
    print(f"safety_factor = {sf:g}")


def _real(zeros: np.ndarray) -> str:
    return ", ".join(f"{z.real:+.3f}" if abs(z.imag) < 1e-12 else f"{z:.3f}" for z in zeros)


def main(argv: list[str] | None = None) -> int:
    """``python -m hybridverify.check.conformance [SPEC] [COUNT] [--model yaw|sway|both]
    [--start trim|level]``: re-run the measurement and print the [mismatch] table it supports
    for the reduced model (5.5)-(5.8) (``yaw``, the default), the 5-state model (``sway``, with
    its pivot length and zeros), or both."""
    import argparse
    from hybridverify.reach import load_spec
    ap = argparse.ArgumentParser(prog="python -m hybridverify.check.conformance",
                                 description="6-DOF conformance of the reduced reach models")
    ap.add_argument("spec", nargs="?", default="docking_6dof",
                    help="reach spec (default docking_6dof)")
    ap.add_argument("count", nargs="?", type=_positive_int, default=40,
                    help="inside starts per setting (default 40; 4 histories each)")
    ap.add_argument("--model", choices=("yaw", "sway", "both"), default=None,
                    help="yaw: (5.5)-(5.8), the [mismatch] channels; sway: the 5-state model "
                         "with the (5.37)-(5.38) rows; both (default: the spec's own model)")
    ap.add_argument("--start", choices=("trim", "level"), default="trim",
                    help="trim: from the trimmed flight (default); level: phi = 0")
    args = ap.parse_args(sys.argv[1:] if argv is None else argv)
    try:
        spec = load_spec(args.spec)
    except InputError as e:
        print(f"error: {e.one_line()}", file=sys.stderr)
        return 2
    if args.model is None:
        args.model = "sway" if spec.model.dynamics == "lauv-sway" else "yaw"
    sf = spec.mismatch.safety_factor if spec.mismatch is not None else 1.5
    res = measure_mismatch(spec, count=args.count, safety_factor=sf, initial=args.start)
    print(f"# {res['traces']} traces ({args.start} starts), {res['samples']} samples, "
          f"outcomes {res['outcomes']}")
    if args.model in ("yaw", "both"):
        _print_table("reduced model (5.5)-(5.8)", res["channels"], res["max_residual"], sf)
    if args.model in ("sway", "both"):
        sway = res["sway"]
        _print_table("5-state model [x, y, psi, v, r], (5.37)-(5.38) rows", sway["channels"],
                     sway["max_residual"], sf, "   # 5-state model (dynamics = \"lauv-sway\")")
        lauv, U = LAUV(), float(spec.model.surge)
        zeros = lateral_zeros(lauv, U)
        print(f"# pivot length l = -b_v/b_r = {pivot_length(lauv):.4f} m; at U = {U:g} m/s "
              f"zeros of y: {_real(zeros['y'])} rad/s, of y_p = y + l psi: "
              f"{_real(zeros['y_p'])} rad/s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
