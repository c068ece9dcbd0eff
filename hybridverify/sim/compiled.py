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
