"""Accurate integration of the plant between control samples (zero-order hold on the inputs).

Controllers run at a fixed sample rate; between samples the inputs are held and the plant is
integrated with classic fourth-order Runge-Kutta at ``substeps`` equal steps, compiled into one
CasADi function so that one call advances the whole interval.  The benchmark
``benchmarks/bench_sim.py`` shows that the result converges as the step is refined.

Time-varying parameters (the ocean current) are interpolated linearly between their values at
the two ends of the interval.
"""

from __future__ import annotations

import casadi as ca


def rk4_interval(f: ca.Function, x: ca.SX, u: ca.SX, p0: ca.SX, p1: ca.SX, dt: ca.SX | float,
                 substeps: int) -> ca.SX:
    """x(t + dt) by RK4 at ``substeps`` steps for x' = f(x, u, p), p linear from p0 to p1."""
    if substeps < 1:
        raise ValueError("substeps must be at least 1")
    h = dt / substeps
    for i in range(substeps):
        a = i / substeps
        pa = p0 + (p1 - p0) * a
        pm = p0 + (p1 - p0) * (a + 0.5 / substeps)
        pb = p0 + (p1 - p0) * (a + 1.0 / substeps)
        k1 = f(x, u, pa)
        k2 = f(x + 0.5 * h * k1, u, pm)
        k3 = f(x + 0.5 * h * k2, u, pm)
        k4 = f(x + h * k3, u, pb)
        x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def make_stepper(f: ca.Function, substeps: int, name: str = "step") -> ca.Function:
    """A CasADi function (x, u, p0, p1, dt) -> x(t + dt) for the held input u."""
    nx, nu, npar = f.size1_in(0), f.size1_in(1), f.size1_in(2)
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", nu)
    p0 = ca.SX.sym("p0", npar)
    p1 = ca.SX.sym("p1", npar)
    dt = ca.SX.sym("dt")
    return ca.Function(name, [x, u, p0, p1, dt], [rk4_interval(f, x, u, p0, p1, dt, substeps)])
