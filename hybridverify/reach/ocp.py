"""CasADi optimal-control solves for the boundary of the docking reach set (section 5.4.2).

Syntax:   ocp = BoundaryOCP(model, horizon, semantics, intervals); ocp.solve(x0, psi0, r0, side, dev)
Problem:  for a fixed start (x0, psi0, r0), find the extreme lateral offset
              max (side * y0)  over y0, delta(.) in [-limit, limit], tf
              s.t.  s' = f(s, delta, dev) of (5.5)-(5.8) with a fixed adversarial deviation dev,
                    d(s(tf))^2 <= rho^2 (5.10),   tf = T ("at")  or  0 < tf <= T ("by")
          by direct multiple shooting (RK4 inside each interval) with IPOPT, output silenced.
Outputs:  the boundary point, its trajectory and the optimal controls along it (the controls of
          section 5.4.3 that "drive the state along the boundary to the goal").
Meaning:  for one fixed admissible current the reachable set contains the robust one, so these
          boundaries estimate the true reach set from OUTSIDE, and the intersection over several
          fixed currents estimates it tighter.  IPOPT finds local optima, so the estimate is
          evidence, never a claim: "inside" is decided by certificate.py (an inner set).  The
          ratio between the two measures the conservatism of the certificate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.reach.dynamics import DockingModel

_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
          "ipopt.max_iter": 150, "ipopt.tol": 1e-7}


@dataclass(frozen=True)
class BoundarySolution:
    """One optimal-control boundary point with its trajectory and controls."""

    side: int                 # +1 upper (max y0), -1 lower (min y0)
    deviation: tuple[float, float]
    success: bool
    y0: float
    tf: float
    times: np.ndarray         # (N+1,) from -tf to 0
    states: np.ndarray        # (N+1, n)
    controls: np.ndarray      # (N,)

    def to_dict(self) -> dict:
        return {"side": self.side, "deviation": list(self.deviation), "success": self.success,
                "y0": self.y0, "tf": self.tf, "times": self.times.tolist(),
                "states": self.states.tolist(), "controls": self.controls.tolist()}

    @staticmethod
    def from_dict(d: dict) -> "BoundarySolution":
        return BoundarySolution(side=int(d["side"]), deviation=tuple(d["deviation"]),
                                success=bool(d["success"]), y0=float(d["y0"]), tf=float(d["tf"]),
                                times=np.asarray(d["times"], dtype=float),
                                states=np.asarray(d["states"], dtype=float),
                                controls=np.asarray(d["controls"], dtype=float))


class BoundaryOCP:
    """A reusable multiple-shooting NLP; parameters (x0, psi0, r0, side, dx, dy)."""

    def __init__(self, model: DockingModel, horizon: float, semantics: str, intervals: int,
                 substeps: int = 2):
        self.model, self.T, self.semantics, self.N = model, float(horizon), semantics, intervals
        n, N = model.n, intervals
        X = ca.SX.sym("X", n)
        u = ca.SX.sym("u")
        d = ca.SX.sym("d", 2)
        dt = ca.SX.sym("dt")
        f = ca.Function("f", [X, u, d], [model.rhs_casadi(X, u, d)])
        xk = X
        hstep = dt / substeps
        for _ in range(substeps):
            k1 = f(xk, u, d)
            k2 = f(xk + hstep / 2 * k1, u, d)
            k3 = f(xk + hstep / 2 * k2, u, d)
            k4 = f(xk + hstep * k3, u, d)
            xk = xk + hstep / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        F = ca.Function("F", [X, u, d, dt], [xk])
        p = ca.SX.sym("p", 6)      # x0, psi0, r0, side, dx, dy
        y0 = ca.SX.sym("y0")
        tf = ca.SX.sym("tf")
        Xs = ca.SX.sym("Xs", n, N)
        Us = ca.SX.sym("Us", N)
        start = ca.vertcat(p[0], y0, p[1], *( [p[2]] if n == 4 else []))
        g = []
        prev = start
        for kk in range(N):
            g.append(F(prev, Us[kk], p[4:6], tf / N) - Xs[:, kk])
            prev = Xs[:, kk]
        xe = Xs[:, N - 1]
        g.append(xe[0] ** 2 + xe[1] ** 2 + model.k * xe[2] ** 2)
        w = ca.vertcat(y0, tf, ca.vec(Xs), Us)
        nlp = {"x": w, "p": p, "f": -p[3] * y0 + 1e-4 * ca.sumsqr(Us), "g": ca.vertcat(*g)}
        self._solver = ca.nlpsol("boundary", "ipopt", nlp, _IPOPT)
        self._ng = n * N + 1
        lim = model.control_limit
        self._lbx = np.concatenate([[-50.0, 0.05 if semantics == "by" else self.T],
                                    -np.inf * np.ones(n * N), -lim * np.ones(N)])
        self._ubx = np.concatenate([[50.0, self.T], np.inf * np.ones(n * N), lim * np.ones(N)])
        self._lbg = np.concatenate([np.zeros(n * N), [-np.inf]])
        self._ubg = np.concatenate([np.zeros(n * N), [model.rho ** 2]])
        self._F = F

    def solve(self, x0: float, psi0: float, r0: float, side: int,
              deviation: tuple[float, float], guess: np.ndarray | None = None
              ) -> tuple[BoundarySolution, np.ndarray]:
        """Solve for one boundary point; returns the solution and the raw iterate (warm start)."""
        m, N, n = self.model, self.N, self.model.n
        if guess is None:
            lo, hi = m.closing_speed_range(0.0)
            speed = max(0.5 * (lo + hi), 0.05)
            tf = min(self.T, max(0.2, -x0 / speed)) if self.semantics == "by" else self.T
            s = np.array([x0, 0.0, psi0, r0][:n])
            states = []
            for kk in range(N):
                s = np.asarray(self._F(s, 0.0, deviation, tf / N)).ravel()
                states.append(s)
            guess = np.concatenate([[0.0, tf], np.asarray(states).T.ravel(order="F"),
                                    np.zeros(N)])
        p = [x0, psi0, r0, float(side), deviation[0], deviation[1]]
        sol = self._solver(x0=guess, p=p, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg,
                           ubg=self._ubg)
        ok = bool(self._solver.stats()["success"])
        wv = np.asarray(sol["x"]).ravel()
        y0, tf = float(wv[0]), float(wv[1])
        Xs = wv[2:2 + n * N].reshape((n, N), order="F").T
        Us = wv[2 + n * N:]
        start = np.array([x0, y0, psi0, r0][:n])
        states = np.vstack([start, Xs])
        times = np.linspace(-tf, 0.0, N + 1)
        # an iterate that ends outside the target is not a boundary point
        dend = math.sqrt(Xs[-1, 0] ** 2 + Xs[-1, 1] ** 2 + m.k * Xs[-1, 2] ** 2)
        ok = ok and dend <= m.rho * (1 + 1e-6)
        return (BoundarySolution(side=side, deviation=tuple(deviation), success=ok, y0=y0, tf=tf,
                                 times=times, states=states, controls=Us), wv)


def boundary_sweep(model: DockingModel, horizon: float, semantics: str, intervals: int,
                   xs: np.ndarray, psi0: float, r0: float) -> list[dict]:
    """Outer-estimate boundary of the (x, y) slice at psi0, r0 for start positions xs.

    For each x0 and side, the extreme y0 is solved under each fixed deviation corner that
    pushes outward ((+-bx, side*by)); the tighter one is kept (intersection of outer sets).
    """
    ocp = BoundaryOCP(model, horizon, semantics, intervals)
    bx, by = model.bound
    out = []
    warm: dict = {}
    for x0 in xs:
        row = {"x0": float(x0)}
        for side in (+1, -1):
            best: BoundarySolution | None = None
            for dx in ((-bx, bx) if bx > 0 else (0.0,)):
                dev = (dx, side * by)
                sol, wv = ocp.solve(float(x0), psi0, r0, side, dev, warm.get((side, dx)))
                if sol.success:
                    warm[(side, dx)] = wv
                    if best is None or side * sol.y0 < side * best.y0:
                        best = sol
                else:
                    # a failed solve from the warm start: retry cold once
                    sol, wv = ocp.solve(float(x0), psi0, r0, side, dev, None)
                    if sol.success:
                        warm[(side, dx)] = wv
                        if best is None or side * sol.y0 < side * best.y0:
                            best = sol
                    else:
                        best = None if best is None else best
                        row.setdefault("failed", []).append([side, dx])
            row["upper" if side > 0 else "lower"] = best
        out.append(row)
    return out
