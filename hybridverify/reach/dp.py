"""Grid dynamic programming (semi-Lagrangian) of the docking game: the independent cross-check.

Syntax:   sol = solve_grid_dp(model, horizon, grid=GridSpec(...), semantics="by", times=(...))
          sol.value_at(states, tau);  sols = solve_grid_game(...)  (both semantics, one pass)
          err = halving_error(coarse, fine, states, tau);  compare(inside, value, err)
Problem:  either model of dynamics.py: the 4-state [x, y, psi, r] of (5.5)-(5.8) ("lauv-yaw",
          the rudder |delta| <= limit as the control) or the reduced 3-state [x, y, psi]
          ("kinematic", the turn rate as the control), the current deviation in its box.
          The Hamilton-Jacobi-Isaacs game of (2.49)-(2.50), the control minimising and the
          current maximising the distance l(s) = d(s) - rho of (5.10):
              V_0 = l,   V_{k+1}(s) = min_u max_dv V_k(S_h(s, u, dv))        "at"  (BRS_at)
                         V_{k+1}(s) = min( l(s), min_u max_dv V_k(S_h(...)) ) "by"  (BRS_by)
          S_h is the state after one step h under constant (u, dv) (midpoint rule, `substeps`
          sub-steps), V_k is multilinear between the nodes; min before max lets the current
          answer the control (the controller's upper value; the game is separable in u and dv,
          so in the limit it equals the lower one).  {V_k <= 0} approximates BRS(-k h).
          Leaving the grid loses (value max l + 10) or, with exit_value "target", is
          worth l at the successor.  The conventions are those of the level-set toolboxes
          (e.g. hj_reachability: control "min", disturbance "max", the tube as the running
          minimum with the target); the scheme here is semi-Lagrangian, not finite-difference.
Speed:    in (5.5)-(5.8) the planar velocity does not depend on the position and the current
          enters only x' and y', so S_h moves (x, y) by a shift that depends on the heading
          nodes (psi[, r]) and (u, dv) only, and the heading successor depends on (u) only.
          The multilinear interpolation is a tensor product, so it is done as a sparse
          interpolation over the heading nodes (once per u) followed by a per-heading shift
          of each (x, y) image (per (u, dv)): the same values as a 4-D map_coordinates
          (order 1, clamped), at a small fraction of its cost.
Independence: this module shares nothing with the certifier but the model's right-hand side
          and the target; it exists to measure, in tests and benchmarks, that states the
          certificate calls inside are inside the grid solution up to grid error
          (docs/reach.md, "4-state grid cross-check").
Grid error: ``GridSolution.grid_error`` is the a-priori cell diameter in the d-metric,
          sqrt(dx^2 + dy^2 + k dpsi^2) (l is 1-Lipschitz in it); the measured estimate is
          ``halving_error``: the solution on the grid with every spacing halved (x, y, psi, r,
          the time step and the control samples) against this one.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from scipy.ndimage import map_coordinates

from hybridverify.reach.dynamics import DockingModel

SEMANTICS = ("at", "by")
_EDGE = 1e-9          # index tolerance at the grid's ends (a successor on the edge is inside)


@dataclass(frozen=True)
class GridSpec:
    """Axis ranges and counts of the grid (x, y, psi[, r]), the step and the control samples.

    ``r`` is the yaw-rate axis of the 4-state model (None for the kinematic one); ``substeps``
    midpoint sub-steps make up one step of the successor map (the yaw rate of (5.8) relaxes in
    about 1/|a| = 0.2 s, shorter than the step); ``single`` keeps the values in float32
    (rounding 1e-7 relative, far below any grid error; the 4-state grids are large).
    ``exit_value`` is what a successor off the grid is worth: "lose" (max l + 10, the
    kinematic cross-check's rule) or "target", l at the successor.  "lose" has the right sign
    where the vehicle cannot come back (x' > 0 on the grid's headings, past x_hi), but its
    magnitude spreads into the cells next to the edge through the interpolation; "target"
    keeps the magnitude of the distance there.
    """

    x: tuple[float, float, int] = (-4.0, 1.0, 51)
    y: tuple[float, float, int] = (-1.5, 1.5, 41)
    psi: tuple[float, float, int] = (-0.6, 0.6, 17)
    step: float = 0.1
    controls: int = 5
    r: tuple[float, float, int] | None = None
    substeps: int = 1
    single: bool = False          # values in float32 (half the memory traffic of float64)
    exit_value: str = "lose"      # a successor off the grid: "lose" (max l + 10) or "target"

    def ranges(self) -> tuple[tuple[float, float, int], ...]:
        return (self.x, self.y, self.psi) + ((self.r,) if self.r is not None else ())

    def halved(self) -> "GridSpec":
        """The grid with every spacing halved: 2n - 1 nodes per axis (this grid's nodes are
        every other one), half the step, 2c - 1 control samples (these among them)."""
        half = [(lo, hi, 2 * n - 1) for lo, hi, n in self.ranges()]
        return dataclasses.replace(self, x=half[0], y=half[1], psi=half[2],
                                   r=half[3] if self.r is not None else None,
                                   step=self.step / 2, controls=2 * self.controls - 1)


# The 4-state grid of the docking cross-check (tests/reach/test_reach_dp4.py and
# benchmarks/bench_reach.py): it holds the tube's operating box (x in [-4.2, 0.5] m,
# |y| <= 2.5 m, |psi| <= 0.9 rad, |r| <= 0.12 rad/s) with room around it (|r| <= 0.16 rad/s
# is invariant, the full-rudder turn rate of (5.8) at 1 m/s being 0.11 rad/s).  A
# semi-Lagrangian step is stable at any length and its error is O(h + dx^2/h), so the step
# is long: in one step the straight closing motion (U - u_rov = 0.7 m/s) moves exactly one
# x cell (0.35 m in 0.5 s), and the heading cells are small (the heading's lever arm on the
# fixed-time set is U tau, 4 m at 4 s); the yaw rate, which relaxes within 0.2 s, needs few
# nodes.  At h = 0.1 s on 0.28 m cells the interpolation smeared the fixed-time set away.
# Halved once in the benchmark (33 x 41 x 65 x 9, h = 0.25 s, 5 rudder samples).
DOCKING_GRID4 = GridSpec(x=(-4.9, 0.7, 17), y=(-3.0, 3.0, 21), psi=(-1.1, 1.1, 33),
                         r=(-0.16, 0.16, 5), step=0.5, controls=3, substeps=20, single=True,
                         exit_value="target")


@dataclass(frozen=True)
class GridSolution:
    """The value on the grid at the time left ``horizon`` (``value``) and at ``snapshots``
    (time left tau -> value), for one semantics."""

    axes: tuple[np.ndarray, ...]
    value: np.ndarray        # V_N on the grid
    horizon: float
    grid_error: float
    semantics: str = "by"
    snapshots: dict[float, np.ndarray] = field(default_factory=dict)
    seconds: float = 0.0     # solve time (the whole pass, shared by the semantics solved)

    def values(self, tau: float | None = None) -> np.ndarray:
        """The value on the grid at time left tau (a snapshot, or the horizon)."""
        if tau is None or abs(tau - self.horizon) < 1e-9:
            return self.value
        for t, v in self.snapshots.items():
            if abs(t - tau) < 1e-9:
                return v
        raise ValueError(f"no grid value at time left {tau:g} (have "
                         f"{sorted(self.snapshots) + [self.horizon]})")

    def value_at(self, states: np.ndarray, tau: float | None = None) -> np.ndarray:
        """Interpolated V at states (N, n) at time left tau (default: the horizon); +inf
        outside the grid."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        idx, outside = _index(self.axes, s)
        v = map_coordinates(self.values(tau), idx, order=1, mode="nearest")
        return np.where(outside, np.inf, v.astype(float))


def _index(axes, s):
    idx, outside = [], np.zeros(s.shape[0], dtype=bool)
    for a, col in zip(axes, s.T):
        step = a[1] - a[0]
        i = (col - a[0]) / step
        outside |= (i < -_EDGE) | (i > len(a) - 1 + _EDGE)
        idx.append(i)
    return np.asarray(idx), outside


def _linear(i: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lower node, weight of the upper node, outside) of fractional indices i on n nodes,
    clamped as map_coordinates(order=1, mode="nearest") does."""
    outside = (i < -_EDGE) | (i > n - 1 + _EDGE)
    c = np.clip(i, 0.0, n - 1)
    i0 = np.minimum(np.floor(c).astype(np.intp), n - 2)
    return i0, c - i0, outside


def _step(model: DockingModel, s: np.ndarray, u: float, dv: np.ndarray, h: float,
          substeps: int) -> np.ndarray:
    """S_h: midpoint rule over `substeps` sub-steps under constant control u and deviation dv."""
    uu = np.full(s.shape[0], u)
    dd = np.broadcast_to(dv, (s.shape[0], 2))
    q = h / substeps
    for _ in range(substeps):
        k1 = model.rhs(s, uu, dd)
        s = s + q * model.rhs(s + 0.5 * q * k1, uu, dd)
    return s


@dataclass(frozen=True)
class _Moves:
    """The successor map of one control u on the grid: the heading interpolation (sparse,
    heading nodes x heading nodes) and, per deviation, the (x, y) shift per heading node."""

    heading: sp.csr_matrix           # (nz, nz) multilinear weights of the heading successors
    shifts: list[tuple]              # per deviation: y gather (flat) and weight, x gather
    #                                  (rows of ny) and weight, the nodes off the grid (flat)
    row_starts: np.ndarray           # flat offset of each x row within a heading image


def _moves(model: DockingModel, axes, u: float, devs: np.ndarray, h: float,
           substeps: int, exit_value: str, big: float, dtype=np.float64) -> _Moves:
    za = axes[2:]
    Z = np.stack([g.ravel() for g in np.meshgrid(*za, indexing="ij")], axis=1)
    nz = Z.shape[0]
    zshape = tuple(len(a) for a in za)
    start = np.concatenate([np.zeros((nz, 2)), Z], axis=1)
    nexts = [_step(model, start, u, dv, h, substeps) for dv in devs]
    for nxt in nexts[1:]:
        if not np.array_equal(nxt[:, 2:], nexts[0][:, 2:]):
            raise ValueError("the current must not move the heading states (5.7)-(5.8)")
    # heading successors -> sparse multilinear weights over the heading nodes
    rows, cols, vals = [], [], []
    out = np.zeros(nz, dtype=bool)
    corner = [(np.zeros(nz, dtype=np.intp), np.ones(nz))]
    for j, a in enumerate(za):
        i0, w, o = _linear((nexts[0][:, 2 + j] - a[0]) / (a[1] - a[0]), len(a))
        out |= o
        stride = int(np.prod(zshape[j + 1:]))
        corner = [(flat + (i0 + bit) * stride, wt * (w if bit else 1.0 - w))
                  for flat, wt in corner for bit in (0, 1)]
    for flat, wt in corner:
        rows.append(np.arange(nz))
        cols.append(flat)
        vals.append(wt)
    heading = sp.csr_matrix((np.concatenate(vals).astype(dtype),
                             (np.concatenate(rows), np.concatenate(cols))), shape=(nz, nz))
    shifts = []
    for nxt in nexts:
        per_axis = []
        for j in (0, 1):
            a = axes[j]
            step = a[1] - a[0]
            per_axis.append(_linear((a[None, :] - a[0] + nxt[:, j][:, None]) / step, len(a)))
        (ix0, wx, outx), (iy0, wy, outy) = per_axis
        off = np.flatnonzero(outx[:, :, None] | outy[:, None, :] | out[:, None, None])
        nx, ny = len(axes[0]), len(axes[1])
        iy = (np.arange(nz)[:, None] * (nx * ny) + iy0)[:, None, :]           # (nz, 1, ny)
        rows = (np.arange(nz)[:, None] * nx + ix0).reshape(-1)               # (nz nx,)
        if exit_value == "lose":
            exits = np.asarray(big, dtype=dtype)
        else:                   # the target's l at the successor off the grid
            p, rest = np.divmod(off, nx * ny)
            ix, iyy = np.divmod(rest, ny)
            exits = (np.sqrt((axes[0][ix] + nxt[p, 0]) ** 2 + (axes[1][iyy] + nxt[p, 1]) ** 2
                             + model.k * nxt[p, 2] ** 2) - model.rho).astype(dtype)
        shifts.append((iy, wy[:, None, :].astype(dtype), rows, wx.reshape(-1, 1).astype(dtype),
                       off, exits))
    row_starts = (np.arange(len(axes[0])) * len(axes[1]))[None, :, None]   # (1, nx, 1)
    return _Moves(heading=heading, shifts=shifts, row_starts=row_starts)


def _heading_values(V2: np.ndarray, mv: _Moves) -> np.ndarray:
    """V (nz, nx, ny) interpolated at the heading successors of every heading node."""
    nz, nx, ny = V2.shape
    return (mv.heading @ V2.reshape(nz, nx * ny)).reshape(nz, nx, ny)


def _shifted_values(G: np.ndarray, mv: _Moves, k: int, work: dict[str, np.ndarray]
                    ) -> np.ndarray:
    """The heading-interpolated values G shifted in (x, y) to the successors of deviation k:
    linear in y by a flat gather, then linear in x by a gather of whole rows (in place in
    the buffers of ``work``; the result is a fresh array)."""
    nz, nx, ny = G.shape
    iy, wy, rows, wx, out, exits = mv.shifts[k]
    flat = G.reshape(-1)
    idx = np.add(iy, mv.row_starts, out=work.setdefault("idx", np.empty(G.shape, np.intp)))
    Gy = np.take(flat, idx, out=work.setdefault("gy", np.empty_like(G)))
    idx += 1
    T = np.take(flat, idx, out=work.setdefault("t", np.empty_like(G)))
    T -= Gy
    T *= wy
    Gy += T
    Gy2 = Gy.reshape(nz * nx, ny)
    H = np.take(Gy2, rows, axis=0)
    T2 = np.take(Gy2, rows + 1, axis=0, out=T.reshape(nz * nx, ny))
    T2 -= H
    T2 *= wx
    H += T2
    H = H.reshape(nz, nx, ny)
    H.reshape(-1)[out] = exits
    return H


def _deviations(model: DockingModel) -> np.ndarray:
    if model.ball:
        raise ValueError("the grid cross-check takes a box of current deviations")
    if any(model.mismatch):
        raise ValueError("the grid cross-check is of the pure reduced model (no [mismatch])")
    bx, by = model.bound
    corners = {(sx * bx, sy * by) for sx in (-1, 1) for sy in (-1, 1)}
    return np.array(sorted(corners), dtype=float)


def solve_grid_game(model: DockingModel, horizon: float, grid: GridSpec | None = None,
                    semantics: tuple[str, ...] = ("by",), times: tuple[float, ...] = ()
                    ) -> dict[str, GridSolution]:
    """Solve the game for each of ``semantics`` in one pass (module docstring), keeping the
    value at the times left ``times`` (multiples of the step) besides the horizon."""
    t0 = time.perf_counter()
    grid = grid or (DOCKING_GRID4 if model.kind == "lauv-yaw" else GridSpec())
    if (grid.r is not None) != (model.n == 4):
        raise ValueError(f"the grid of the {model.kind!r} model needs "
                         f"{'an' if model.n == 4 else 'no'} r axis")
    for sem in semantics:
        if sem not in SEMANTICS:
            raise ValueError(f"unknown semantics {sem!r}")
    if grid.exit_value not in ("lose", "target"):
        raise ValueError(f"unknown exit_value {grid.exit_value!r}")
    ranges = grid.ranges()
    if any(n < 2 for _, _, n in ranges):
        raise ValueError("every grid axis needs at least 2 nodes")
    axes = tuple(np.linspace(lo, hi, n) for lo, hi, n in ranges)
    nx, ny = len(axes[0]), len(axes[1])
    zshape = tuple(len(a) for a in axes[2:])
    h = grid.step
    steps = int(round(horizon / h))
    keep = {int(round(t / h)): float(t) for t in times}
    if any(abs(k * h - t) > 1e-9 or not 0 <= k <= steps for k, t in keep.items()):
        raise ValueError(f"times {times} must be multiples of the step {h:g} within the horizon")
    # the target's l on the grid, in the solver's layout (heading nodes, x, y)
    mesh = np.meshgrid(*axes, indexing="ij")
    S = np.stack([m.ravel() for m in mesh], axis=1)
    ell = (np.sqrt(S[:, 0] ** 2 + S[:, 1] ** 2 + model.k * S[:, 2] ** 2) - model.rho)
    big = float(ell.max() + 10.0)
    full = tuple(len(a) for a in axes)
    nz = int(np.prod(zshape))
    to_solver = lambda A: np.moveaxis(A.reshape(full), (0, 1), (-2, -1)).reshape(nz, nx, ny)
    to_grid = lambda A: np.moveaxis(A.reshape(zshape + (nx, ny)), (-2, -1), (0, 1)).copy()
    dtype = np.float32 if grid.single else np.float64
    L = to_solver(ell).astype(dtype)
    us = np.linspace(-model.control_limit, model.control_limit, grid.controls)
    devs = _deviations(model)
    moves = [_moves(model, axes, float(u), devs, h, grid.substeps, grid.exit_value, big, dtype)
             for u in us]
    V = {sem: L.copy() for sem in semantics}
    shots: dict[str, dict[float, np.ndarray]] = {sem: {} for sem in semantics}
    work: dict[str, np.ndarray] = {}
    for k in range(steps + 1):
        if k in keep:
            for sem in semantics:
                shots[sem][keep[k]] = to_grid(V[sem])
        if k == steps:
            break
        for sem in semantics:
            best = None
            for mv in moves:
                worst = None
                G = _heading_values(V[sem], mv)
                for j in range(len(devs)):
                    H = _shifted_values(G, mv, j, work)
                    worst = H if worst is None else np.maximum(worst, H, out=worst)
                best = worst if best is None else np.minimum(best, worst, out=best)
            V[sem] = np.minimum(L, best) if sem == "by" else best
    dx = [a[1] - a[0] for a in axes]
    err = float(np.sqrt(dx[0] ** 2 + dx[1] ** 2 + model.k * dx[2] ** 2))
    seconds = time.perf_counter() - t0
    return {sem: GridSolution(axes=axes, value=to_grid(V[sem]), horizon=steps * h,
                              grid_error=err, semantics=sem, snapshots=shots[sem],
                              seconds=seconds)
            for sem in semantics}


def solve_grid_dp(model: DockingModel, horizon: float, grid: GridSpec | None = None,
                  semantics: str = "by", times: tuple[float, ...] = ()) -> GridSolution:
    """Solve the game for one semantics (see the module docstring and solve_grid_game)."""
    return solve_grid_game(model, horizon, grid, (semantics,), times)[semantics]


def halving_error(coarse: GridSolution, fine: GridSolution, states: np.ndarray,
                  tau: float | None = None, band: float = 1.0) -> np.ndarray:
    """The grid error of ``fine`` at each of ``states`` (N, n), estimated by halving: ``fine``
    is solved on ``coarse``'s grid halved (GridSpec.halved), and the error at a state is the
    largest |V_coarse - V_fine| over the shared nodes of the coarse cell holding it and the
    state itself (time left tau).

    For a first-order scheme the error of the fine solution is about that difference
    (Richardson with order 1: the semi-Lagrangian error is O(h + dx^2/h), and halving dx and h
    together halves both terms).  A difference counts where either value is within ``band``
    of zero: far from the zero level set it changes no inside/outside call.  States off
    either grid get inf.
    """
    s = np.atleast_2d(np.asarray(states, dtype=float))
    vc, vf = coarse.value_at(s, tau), fine.value_at(s, tau)
    off = ~(np.isfinite(vc) & np.isfinite(vf))
    def diff(c, f):             # |c - f| where either is within the band of the zero level
        return np.where(np.minimum(np.abs(c), np.abs(f)) <= band, np.abs(c - f), 0.0)
    err = diff(vc, vf)
    shared = fine.values(tau)[tuple(slice(None, None, 2) for _ in fine.axes)]
    if shared.shape != coarse.value.shape:
        raise ValueError("the fine solution is not on the coarse grid halved")
    D = diff(coarse.values(tau).astype(float), shared.astype(float))
    idx, _ = _index(coarse.axes, s)
    lower = [np.minimum(np.floor(np.clip(i, 0, len(a) - 1)).astype(np.intp), len(a) - 2)
             for i, a in zip(idx, coarse.axes)]
    for bits in np.ndindex(*(2,) * len(lower)):
        err = np.maximum(err, D[tuple(lo + b for lo, b in zip(lower, bits))])
    return np.where(off, np.inf, err)


def grid_nodes(sol: GridSolution, box: np.ndarray | None = None) -> np.ndarray:
    """The nodes (N, n) of a solution's grid, those within box (n, 2) rows (lo, hi) if given."""
    mesh = np.meshgrid(*sol.axes, indexing="ij")
    S = np.stack([m.ravel() for m in mesh], axis=1)
    if box is not None:
        b = np.asarray(box, dtype=float)
        S = S[np.all((S >= b[:, 0] - 1e-12) & (S <= b[:, 1] + 1e-12), axis=1)]
    return S


@dataclass(frozen=True)
class CrossCheck:
    """The tube's inside calls against the grid solution with its error (docs/reach.md,
    "4-state grid cross-check"): DP-inside is value < -error, DP-outside value > error."""

    samples: int
    error: np.ndarray            # the grid error at each sample (m)
    dp_inside: int               # samples the grid solution puts inside beyond its error
    tube_inside: int             # samples the tube certifies inside
    covered: int                 # of dp_inside, certified inside by the tube
    violations: np.ndarray       # indices of tube-inside samples the grid puts outside

    @property
    def coverage(self) -> float:
        return self.covered / self.dp_inside if self.dp_inside else float("nan")


def compare(tube_inside: np.ndarray, value: np.ndarray, error: np.ndarray | float
            ) -> CrossCheck:
    """Coverage of the grid's inside set by the tube, and the tube-inside samples the grid
    puts outside beyond its error (a soundness finding when there are any)."""
    ins = np.asarray(tube_inside, dtype=bool)
    v = np.asarray(value, dtype=float)
    error = np.broadcast_to(np.asarray(error, dtype=float), v.shape)
    dp_in = v < -error
    return CrossCheck(samples=int(v.size), error=error, dp_inside=int(dp_in.sum()),
                      tube_inside=int(ins.sum()), covered=int((ins & dp_in).sum()),
                      violations=np.flatnonzero(ins & (v > error)))
