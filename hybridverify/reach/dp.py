"""Grid dynamic programming (semi-Lagrangian) for the reduced docking game: the cross-check.

Syntax:   sol = solve_grid_dp(model, horizon, grid=GridSpec(...)); sol.value_at(states)
Problem:  the 3-state kinematic model [x, y, psi] of model.py ("kinematic"), the turn rate r
          as the control, |r| <= limit, the current deviation in its box.  The reach-by value
              V_0 = l,   V_{k+1}(s) = min( l(s), min_r max_dv V_k(s + h f(s, r, dv)) ),
          l(s) = d(s) - rho (5.10), with multilinear interpolation (scipy.ndimage) and a
          midpoint step.  {V_N <= 0} approximates BRS_by(-N h); min before max lets the
          current answer the control (the controller's upper value).
Independence: this module shares nothing with certificate.py but the model's right-hand side
          and the target; it exists to measure, in tests and benchmarks, that states the
          certificate calls inside are inside the grid solution up to grid error.
Grid error: one cell diameter in the d-metric, sqrt(dx^2 + dy^2 + k dpsi^2), since l is
          1-Lipschitz in that metric and interpolation moves values by at most that much.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import map_coordinates

from hybridverify.reach.dynamics import DockingModel


@dataclass(frozen=True)
class GridSpec:
    """Axis ranges and counts of the (x, y, psi) grid, the step and the control samples."""

    x: tuple[float, float, int] = (-4.0, 1.0, 51)
    y: tuple[float, float, int] = (-1.5, 1.5, 41)
    psi: tuple[float, float, int] = (-0.6, 0.6, 17)
    step: float = 0.1
    controls: int = 5


@dataclass(frozen=True)
class GridSolution:
    axes: tuple[np.ndarray, np.ndarray, np.ndarray]
    value: np.ndarray        # V_N on the grid
    horizon: float
    grid_error: float

    def value_at(self, states: np.ndarray) -> np.ndarray:
        """Interpolated V_N at states (N, 3); +inf outside the grid."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        idx, outside = _index(self.axes, s)
        v = map_coordinates(self.value, idx, order=1, mode="nearest")
        return np.where(outside, np.inf, v)


def _index(axes, s):
    idx, outside = [], np.zeros(s.shape[0], dtype=bool)
    for a, col in zip(axes, s.T):
        step = a[1] - a[0]
        i = (col - a[0]) / step
        outside |= (i < -1e-9) | (i > len(a) - 1 + 1e-9)
        idx.append(i)
    return np.asarray(idx), outside


def solve_grid_dp(model: DockingModel, horizon: float, grid: GridSpec = GridSpec()
                  ) -> GridSolution:
    """Solve the reach-by game on the grid (see the module docstring)."""
    if model.kind != "kinematic":
        raise ValueError("the grid cross-check is for the reduced kinematic model")
    axes = tuple(np.linspace(lo, hi, n) for lo, hi, n in (grid.x, grid.y, grid.psi))
    X, Y, P = np.meshgrid(*axes, indexing="ij")
    S = np.stack([X.ravel(), Y.ravel(), P.ravel()], axis=1)
    ell = (np.sqrt(S[:, 0] ** 2 + S[:, 1] ** 2 + model.k * S[:, 2] ** 2) - model.rho)
    big = float(ell.max() + 10.0)
    V = ell.reshape(X.shape).copy()
    h = grid.step
    steps = int(round(horizon / h))
    us = np.linspace(-model.control_limit, model.control_limit, grid.controls)
    bx, by = model.bound
    devs = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    # precompute the interpolation coordinates of every (control, deviation) successor
    coords = []
    for u in us:
        row = []
        for d in devs:
            uu = np.full(S.shape[0], u)
            dd = np.tile(d, (S.shape[0], 1))
            k1 = model.rhs(S, uu, dd)
            nxt = S + h * model.rhs(S + 0.5 * h * k1, uu, dd)
            idx, outside = _index(axes, nxt)
            row.append((idx, outside))
        coords.append(row)
    for _ in range(steps):
        best = np.full(S.shape[0], np.inf)
        for row in coords:
            worst = np.full(S.shape[0], -np.inf)
            for idx, outside in row:
                v = map_coordinates(V, idx, order=1, mode="nearest")
                worst = np.maximum(worst, np.where(outside, big, v))
            best = np.minimum(best, worst)
        V = np.minimum(ell, best).reshape(X.shape)
    dx = [a[1] - a[0] for a in axes]
    err = float(np.sqrt(dx[0] ** 2 + dx[1] ** 2 + model.k * dx[2] ** 2))
    return GridSolution(axes=axes, value=V, horizon=steps * h, grid_error=err)
