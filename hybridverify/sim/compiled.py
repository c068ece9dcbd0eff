"""Compiled closed loops: the autopilots and the LAUV folded into one CasADi function.

For runs whose references are fixed in advance (autopilot steps, the benchmark, sweeps), the
controller sample and the RK4 interval are one symbolic step, and ``mapaccum`` chains N of them
so a whole run is one call with no Python in the loop.  The laws are the very same code as in
the Python loop (:class:`~hybridverify.control.autopilot.LAUVAutopilot` on symbols), so the two
paths agree to rounding; ``tests/sim/test_closed_loop.py``
(``test_python_loop_and_compiled_run_agree``) checks that.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.control.smc import LawGains
from hybridverify.sim.integrate import rk4_interval
from hybridverify.vehicles import scalar as S


@dataclass(frozen=True)
class CompiledRun:
    """Samples of a compiled autopilot run: times, LAUV states [eta; nu] and held inputs."""

    t: np.ndarray
    x: np.ndarray
    inputs: np.ndarray


def lauv_rhs_function(autopilot: LAUVAutopilot) -> ca.Function:
    """d/dt [eta; nu] of the LAUV as a CasADi function (x, u, current)."""
    x = ca.SX.sym("x", 12)
    u = ca.SX.sym("u", 3)
    c = ca.SX.sym("c", 3)
    e, n = autopilot.vehicle.rhs(S.to_list(x)[:6], S.to_list(x)[6:], S.to_list(u), S.to_list(c))
    return ca.Function("lauv_rhs", [x, u, c], [ca.vertcat(*e, *n)])


def autopilot_step_function(autopilot: LAUVAutopilot, sample_time: float,
                            substeps: int, design_speed: float | None = None) -> ca.Function:
    """One control sample plus one ZOH interval: (x, refs[psi, depth, surge], current) -> x+.

    The steering and diving laws are designed at ``design_speed`` (default: the autopilot's
    fixed design speed); :func:`run_autopilot` passes the speed the Python loop would
    schedule for its surge reference.
    """
    f = lauv_rhs_function(autopilot)
    x = ca.SX.sym("x", 12)
    r = ca.SX.sym("r", 3)
    c = ca.SX.sym("c", 3)
    xs = S.to_list(x)
    speed = autopilot.gains.design_speed if design_speed is None else design_speed
    inputs, _ = autopilot.inputs(xs[:6], xs[6:], References(psi=r[0], depth=r[1], surge=r[2]),
                                 speed=speed)
    u = ca.vertcat(*inputs)
    x_next = rk4_interval(f, x, u, c, c, sample_time, substeps)
    return ca.Function("autopilot_step", [x, r, c], [x_next, u])


def run_autopilot(autopilot: LAUVAutopilot, x0: np.ndarray, refs: References, duration: float,
                  current: tuple[float, float, float] = (0.0, 0.0, 0.0),
                  sample_time: float = 0.05, substeps: int = 4,
                  step: ca.Function | None = None) -> CompiledRun:
    """A closed-loop autopilot run with constant references and current, in one call."""
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (12,) or not np.all(np.isfinite(x0)):
        raise ValueError("x0 must be 12 finite numbers [eta; nu]")
    n = int(round(duration / sample_time))
    step = step or autopilot_step_function(autopilot, sample_time, substeps,
                                           autopilot.scheduled_speed(float(refs.surge)))
    chain = chain_function(step, n)
    ref = np.array([float(refs.psi), float(refs.depth), float(refs.surge)])
    xs, us = chain(x0, np.tile(ref, (n, 1)).T, np.tile(np.asarray(current, float), (n, 1)).T)
    xs = np.hstack([x0.reshape(-1, 1), np.asarray(xs)]).T
    us = np.asarray(us).T
    if not np.all(np.isfinite(xs)):
        raise FloatingPointError("the compiled run diverged (non-finite state)")
    return CompiledRun(t=np.arange(n + 1) * sample_time, x=xs, inputs=us)


def chain_function(step: ca.Function, n: int) -> ca.Function:
    """``step`` applied n times, feeding its first output back (mapaccum)."""
    x = ca.SX.sym("x", step.size1_in(0))
    r = ca.SX.sym("r", step.size1_in(1))
    c = ca.SX.sym("c", step.size1_in(2))
    xn, u = step(x, r, c)
    acc = ca.Function("acc", [x, r, c], [xn, u])
    return acc.mapaccum("chain", n, [0], [0])


# -- the supervised docking run's per-sample functions (hybridverify.sim.docking_system) --------

def _col(rows, j: int) -> list:
    return [rows[0][j], rows[1][j], rows[2][j]]


def _rt_times(rows, v) -> list:
    """R^T v for R given as rows."""
    return [rows[0][i] * v[0] + rows[1][i] * v[1] + rows[2][i] * v[2] for i in range(3)]


def _r_times(rows, v) -> list:
    return [rows[i][0] * v[0] + rows[i][1] * v[1] + rows[i][2] * v[2] for i in range(3)]


def _cross(a, b) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


#: The entries of :func:`frames_function`'s output, in order, with their sizes.
FRAME_OUTPUTS = (("pose", 6), ("velocity", 3), ("drift", 2), ("current_rov", 3), ("v_rel", 3),
                 ("axis", 3), ("body", 1))


def body_distance(px, py, pz, dock_radius, size):
    """Distance from a point (ROV frame) to the ROV body, on symbols: the box x in [0, L],
    |y| <= W/2, |z| <= H/2 with the dock bored through it, negative inside the material; the
    same cases, in the same order, as ``DockingSystem._body_distance``."""
    L, W, H = (float(v) for v in size)
    radial = ca.hypot(py, pz)
    bore = ca.logic_and(radial < dock_radius, px <= L)
    in_bore = ca.if_else(px <= 0.0, ca.hypot(px, dock_radius - radial), dock_radius - radial)
    dx = ca.fmax(ca.fmax(0.0 - px, 0.0), px - L)
    dy = ca.fmax(ca.fabs(py) - W / 2, 0.0)
    dz = ca.fmax(ca.fabs(pz) - H / 2, 0.0)
    outside = ca.sqrt(dx * dx + dy * dy + dz * dz)
    depth = ca.fmin(ca.fmin(ca.fmin(ca.fmin(px, L - px), W / 2 - ca.fabs(py)),
                            H / 2 - ca.fabs(pz)), radial - dock_radius)
    box = ca.if_else(outside == 0.0, -depth, outside)
    return ca.if_else(bore, in_bore, box)


def frames_function(rov_size: tuple[float, float, float]) -> ca.Function:
    """The ROV-frame view of one joint state, as the maneuvers and the docking quantities read it.

    (x[24], current[3], p[2] = [dock_radius, half hull length]) -> one vector of the entries of
    :data:`FRAME_OUTPUTS`: pose (5.46)-(5.47) (position R_rov^T (p_auv - p_rov) and the Euler
    angles of R_rov^T R_auv, as :func:`~hybridverify.vehicles.kinematics.to_rov_frame`), the AUV
    velocity relative to the ROV frame, the water drift at the AUV (both as
    :meth:`~hybridverify.control.maneuver.ManeuverContext.from_vehicles`), the current in ROV
    axes, the relative velocity R_rov^T (R_auv nu_auv - R_rov nu_rov) (4.27), the LAUV body
    axis in ROV axes, and the smallest :func:`body_distance` of the hull's nose, centre and
    tail points (of an ROV of size ``rov_size``).
    """
    x = ca.SX.sym("x", 24)
    c = ca.SX.sym("c", 3)
    p = ca.SX.sym("p", 2)
    return ca.Function("docking_frames", [x, c, p], [_frames_expr(x, c, p, rov_size)])


def step_frames_function(stepper: ca.Function, rov_size: tuple[float, float, float]
                         ) -> ca.Function:
    """The plant's RK4 interval and the frames of the state it reaches, in one function:
    (x, u, c0, c1, dt, p) -> [x(t + dt) (24); frames of x(t + dt) under c1 (as
    :func:`frames_function`)].  ``stepper`` is :attr:`hybridverify.sim.plant.Plant.stepper`,
    expanded here on symbols, so the state is the stepper's to rounding."""
    x = ca.SX.sym("x", 24)
    u = ca.SX.sym("u", 8)
    c0 = ca.SX.sym("c0", 3)
    c1 = ca.SX.sym("c1", 3)
    dt = ca.SX.sym("dt")
    p = ca.SX.sym("p", 2)
    x_next = stepper(x, u, c0, c1, dt)
    return ca.Function("docking_step_frames", [x, u, c0, c1, dt, p],
                       [ca.vertcat(x_next, _frames_expr(x_next, c1, p, rov_size))])


def _frames_expr(x: ca.SX, c: ca.SX, p: ca.SX, rov_size: tuple[float, float, float]) -> ca.SX:
    from hybridverify.vehicles.kinematics import rotation_rows
    xs = S.to_list(x)
    cs = S.to_list(c)
    dock_radius, half = p[0], p[1]
    ea, na, er, nr = xs[0:6], xs[6:12], xs[12:18], xs[18:24]
    R_rov = rotation_rows(*er[3:6])
    R_auv = rotation_rows(*ea[3:6])
    pos = _rt_times(R_rov, [ea[i] - er[i] for i in range(3)])
    Rrel = [_rt_times(R_rov, _col(R_auv, j)) for j in range(3)]   # columns of R_rov^T R_auv
    r00, r10, r20 = Rrel[0]
    r21, r22 = Rrel[1][2], Rrel[2][2]
    theta = ca.atan2(-r20, ca.hypot(r00, r10))
    ct = ca.cos(theta)
    psi = ca.atan2(r10 / ct, r00 / ct)
    phi = ca.atan2(r21 / ct, r22 / ct)
    omega = nr[3:6]
    a = _r_times(R_auv, na[0:3])
    b = _r_times(R_rov, nr[0:3])
    rel_ground = [a[i] - b[i] for i in range(3)]
    v_rel = _rt_times(R_rov, rel_ground)
    w = _cross(omega, pos)
    velocity = [v_rel[i] - w[i] for i in range(3)]
    drift = [-(nr[i] + w[i]) for i in range(2)]
    current_rov = _rt_times(R_rov, cs)
    axis = Rrel[0]
    hull = [body_distance(pos[0] + k * axis[0], pos[1] + k * axis[1], pos[2] + k * axis[2],
                          dock_radius, rov_size) for k in (half, 0.0, -half)]
    body = ca.fmin(ca.fmin(hull[0], hull[1]), hull[2])
    return ca.vertcat(*pos, phi, theta, psi, *velocity, *drift, *current_rov, *v_rel, *axis, body)


#: Entries of the gains input of :func:`control_function`: steering K (3), k (3), eta, phi,
#: k^T B, k^T c, then diving K (4), k (4), eta, phi, k^T B, k^T c.
GAINS_SIZE = 22


def gains_vector(steering: LawGains, diving: LawGains) -> np.ndarray:
    """The gains input of :func:`control_function` for two designs."""
    return np.array([*steering.K, *steering.k, steering.eta, steering.phi, steering.kB,
                     steering.kc, *diving.K, *diving.k, diving.eta, diving.phi, diving.kB,
                     diving.kc], dtype=float)


def _symbolic_gains(g: list, steering: LawGains, diving: LawGains) -> tuple[LawGains, LawGains]:
    st = LawGains(tuple(g[0:3]), tuple(g[3:6]), g[6], g[7], g[8], g[9], steering.angle_states)
    dv = LawGains(tuple(g[10:14]), tuple(g[14:18]), g[18], g[19], g[20], g[21],
                  diving.angle_states)
    return st, dv


def control_function(autopilot: LAUVAutopilot, rov_controller) -> ca.Function:
    """One control sample of both vehicles: (x[24], refs[6], gains[22], rov_ref[8],
    current[3]) -> u[8].

    ``refs`` = [psi, depth, surge, rudder, psi_rate, rudder_given] for the LAUV autopilots
    (:meth:`~hybridverify.control.autopilot.LAUVAutopilot.inputs` on symbols; ``rudder`` is
    flown when ``rudder_given`` is 1, instead of the heading law); ``gains`` the steering and
    diving designs (:func:`gains_vector`, the scheduled design speed's), so one function
    serves every design speed; ``rov_ref`` = [p_d (3), v_d (3), r_d, e_psi] of the ROV
    reference at the sample (e_psi wrapped), for the law of
    :meth:`~hybridverify.control.rov_control.ROVController.thrust` and the saturating
    allocation of :meth:`~hybridverify.vehicles.rov.ROV.allocate`, written here on symbols.
    """
    from hybridverify.vehicles.kinematics import rotation_rows
    x = ca.SX.sym("x", 24)
    r = ca.SX.sym("r", 6)
    g = ca.SX.sym("g", GAINS_SIZE)
    q = ca.SX.sym("q", 8)
    c = ca.SX.sym("c", 3)
    xs, rs, qs, cs = S.to_list(x), S.to_list(r), S.to_list(q), S.to_list(c)
    gains = _symbolic_gains(S.to_list(g), autopilot.steering.gains, autopilot.diving.gains)
    law, _ = autopilot.inputs(xs[0:6], xs[6:12], References(psi=rs[0], depth=rs[1], surge=rs[2],
                                                            psi_rate=rs[4]), gains=gains)
    given, _ = autopilot.inputs(xs[0:6], xs[6:12], References(psi=rs[0], depth=rs[1],
                                                              surge=rs[2], rudder=rs[3],
                                                              psi_rate=rs[4]), gains=gains)
    u_auv = [law[0], ca.if_else(rs[5] > 0.5, given[1], law[1]), law[2]]
    # ROV: tau = D nu_ff + M (Kp e_b + Kd (nu_ff - nu)), then the allocation
    eta, nu = xs[12:18], xs[18:24]
    rov = rov_controller.rov
    R = rotation_rows(*eta[3:6])
    nu_c = _rt_times(R, cs)
    e_b = _rt_times(R, [qs[i] - eta[i] for i in range(3)])
    vd_b = _rt_times(R, qs[3:6])
    nu_ff = [vd_b[i] - nu_c[i] for i in range(3)] + [0.0, 0.0, qs[6]]
    err = [e_b[0], e_b[1], e_b[2], 0.0, 0.0, qs[7]]
    kp, kd = rov_controller.omega ** 2, 2.0 * rov_controller.zeta * rov_controller.omega
    M = [float(v) for v in rov.inertia_diag]
    D = [float(v) for v in rov.damping_diag]
    tau = [D[i] * nu_ff[i] + M[i] * (kp * err[i] + kd * (nu_ff[i] - nu[i])) for i in range(6)]
    pinv = np.asarray(rov._horizontal_pinv)
    wr = [tau[0], tau[1], tau[5]]
    fh = [float(pinv[i, 0]) * wr[0] + float(pinv[i, 1]) * wr[1] + float(pinv[i, 2]) * wr[2]
          for i in range(4)]
    peak = ca.fmax(ca.fmax(ca.fabs(fh[0]), ca.fabs(fh[1])), ca.fmax(ca.fabs(fh[2]), ca.fabs(fh[3])))
    limit = float(rov.horizontal_thrust_limit)
    fh = [ca.if_else(peak > limit, f * (limit / peak), f) for f in fh]
    fv = ca.fmin(ca.fmax(tau[2], -float(rov.vertical_thrust_limit)),
                 float(rov.vertical_thrust_limit))
    u = ca.vertcat(*u_auv, *fh, fv)
    return ca.Function("docking_control", [x, r, g, q, c], [u])
