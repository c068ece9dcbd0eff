"""Covering a state box by cells on which a sliding condition is proved (grid + mean-value bound).

The sliding condition (2.69) outside the boundary layer reads, for a surface s(x):

    sign(s) ds/dt <= -eta_c     wherever |s(x)| >= phi,

i.e. (1/2) d/dt s^2 <= -eta_c |s| there.  On a cell C with centre c and half-widths h, the
mean-value inequality gives, for the side sigma = +-1,

    sigma sdot(x) + eta_c <= sigma sdot(c) + eta_c + sum_i G_i h_i      for all x in C,

with G_i >= |d sdot / d x_i| over C (an interval enclosure of the Clarke gradient,
:mod:`hybridverify.certificates.sx_interval_eval`).  A cell is

* ``vacuous`` when the range of s over C lies inside the open layer (-phi, phi);
* ``certified`` when every side that s can take on C (``+1`` if s may reach +phi, ``-1`` if it may
  reach -phi) has the bound above <= -tol;
* otherwise it is bisected along the dimension with the largest contribution G_i h_i (or, when
  s spans both sides, the largest variation of s), down to ``max_depth`` splits;
  a cell still undecided then is ``uncovered``.
A centre where s is surely outside the layer and the condition surely fails is a counterexample.

Cell geometry (shared by the issuer and, in separate code, the checker; part of the certificate
format): base grid points ``L`` if i = 0, ``U`` if i = n, else ``L + (U - L) i / n``; a split code
``2 j + b`` halves dimension j at ``mid = 0.5 (lo + hi)``, keeping the lower half (b = 0) or the
upper half (b = 1); the centre is ``0.5 (lo + hi)``, the half-width ``max(hi - c, c - lo)``
rounded up by one ulp.  Adjacent cells share bit-identical boundaries, so the cells tile the box.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np


def grid_point(lower: float, upper: float, i: int, n: int) -> float:
    """The i-th of n+1 base grid points on [lower, upper] (end points exact)."""
    if i == 0:
        return float(lower)
    if i == n:
        return float(upper)
    return float(lower + (upper - lower) * i / n)


def cell_bounds(lower: Sequence[float], upper: Sequence[float], grid: Sequence[int],
                base: Sequence[int], path: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corner of the cell (base index, split path)."""
    lo = np.array([grid_point(lower[j], upper[j], base[j], grid[j]) for j in range(len(grid))])
    hi = np.array([grid_point(lower[j], upper[j], base[j] + 1, grid[j])
                   for j in range(len(grid))])
    for code in path:
        j, b = divmod(int(code), 2)
        mid = 0.5 * (lo[j] + hi[j])
        if b == 0:
            hi[j] = mid
        else:
            lo[j] = mid
    return lo, hi


def center_halfwidth(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Centre and an upward-rounded half-width such that [lo, hi] is inside [c - h, c + h]."""
    c = 0.5 * (lo + hi)
    h = np.nextafter(np.maximum(hi - c, c - lo), np.inf)
    return c, h


@dataclass(frozen=True)
class CellEvaluation:
    """What a sliding problem reports for a batch of cells (arrays over cells)."""

    s_center: np.ndarray        # s at the centre (float)
    s_lo: np.ndarray            # enclosure of s over the cell
    s_hi: np.ndarray
    s_spread: np.ndarray        # (N, d): per-dimension variation bound of s (G^s_i h_i)
    sdot_lo: np.ndarray         # enclosure of ds/dt at the centre
    sdot_hi: np.ndarray
    grad: np.ndarray            # (N, d): G_i >= |d sdot/dx_i| over the cell


Evaluator = Callable[[np.ndarray, np.ndarray], CellEvaluation]


@dataclass(frozen=True)
class CoverSettings:
    """How far the refinement may go."""

    max_depth: int = 32
    max_cells: int = 40000
    tol: float = 1e-9


@dataclass
class CoverResult:
    """Leaves of the refinement with their status, and what was found."""

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    grid: tuple[int, ...]
    rate: float
    layer: float
    bases: list[tuple[int, ...]] = field(default_factory=list)
    paths: list[tuple[int, ...]] = field(default_factory=list)
    status: list[str] = field(default_factory=list)       # certified | vacuous | uncovered
    sides: list[int] = field(default_factory=list)        # +1, -1, 0 (none) or 2 (both)
    sdot_center: list[float] = field(default_factory=list)
    grads: list[list[float]] = field(default_factory=list)
    bounds: list[float] = field(default_factory=list)     # sigma sdot(c) + G.h (rate excluded)
    counterexample: dict | None = None

    @property
    def volume_fraction(self) -> float:
        """Fraction of the box volume covered by certified or vacuous cells."""
        total = 0.0
        for base, path, st in zip(self.bases, self.paths, self.status):
            if st in ("certified", "vacuous"):
                total += 2.0 ** (-len(path))
        return total / float(np.prod(self.grid))

    @property
    def complete(self) -> bool:
        return self.counterexample is None and all(s != "uncovered" for s in self.status)

    @property
    def certified_rate(self) -> float | None:
        """Lower bound on -sign(s) ds/dt over the certified cells (None when there are none)."""
        vals = [-b for b, st in zip(self.bounds, self.status) if st == "certified"]
        return min(vals) if vals else None


def certify_box(evaluate: Evaluator, names: Sequence[str], lower: Sequence[float],
                upper: Sequence[float], grid: Sequence[int], *, rate: float, layer: float,
                settings: CoverSettings = CoverSettings()) -> CoverResult:
    """Refine the box until every cell is vacuous or certified for the sliding condition."""
    d = len(names)
    res = CoverResult(tuple(names), tuple(float(x) for x in lower),
                      tuple(float(x) for x in upper), tuple(int(n) for n in grid),
                      float(rate), float(layer))
    queue: list[tuple[tuple[int, ...], tuple[int, ...]]] = [
        (tuple(int(i) for i in idx), ()) for idx in np.ndindex(*res.grid)]
    tol = settings.tol
    while queue:
        bounds = [cell_bounds(res.lower, res.upper, res.grid, b, p) for b, p in queue]
        lo = np.array([b[0] for b in bounds]).reshape(len(queue), d)
        hi = np.array([b[1] for b in bounds]).reshape(len(queue), d)
        ev = evaluate(lo, hi)
        c, h = center_halfwidth(lo, hi)
        nxt: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
        budget_left = settings.max_cells - len(res.status) - len(queue)
        for n, (base, path) in enumerate(queue):
            need_pos = ev.s_hi[n] >= layer - tol
            need_neg = ev.s_lo[n] <= -layer + tol
            spread = h[n] * ev.grad[n]
            gh = float(np.sum(spread))
            if not np.isfinite(gh):
                gh = np.inf
            if not (need_pos or need_neg):
                self_status, side, bound = "vacuous", 0, 0.0
            elif need_pos and need_neg:
                self_status, side, bound = "split-s", 2, np.inf
            else:
                side = 1 if need_pos else -1
                val = ev.sdot_hi[n] if side == 1 else -ev.sdot_lo[n]
                bound = float(val + gh)
                self_status = "certified" if bound + rate <= -tol else "split"
            if self_status in ("split", "split-s"):
                # a counterexample: s surely outside the layer and the condition surely fails
                sc = ev.s_center[n]
                if abs(sc) >= layer + tol:
                    sg = 1 if sc > 0 else -1
                    worst = ev.sdot_lo[n] if sg == 1 else -ev.sdot_hi[n]
                    if worst + rate > tol:
                        res.counterexample = {
                            "state": dict(zip(names, [float(v) for v in c[n]])),
                            "s": float(sc), "sdot": float(0.5 * (ev.sdot_lo[n] + ev.sdot_hi[n])),
                            "rate": float(rate)}
                        _record(res, base, path, "uncovered", side, ev, n, bound)
                        for b2, p2 in queue[n + 1:]:
                            _record_blank(res, b2, p2, d)
                        for b2, p2 in nxt:
                            _record_blank(res, b2, p2, d)
                        return res
                if len(path) < settings.max_depth and budget_left > 0:
                    if self_status == "split-s":
                        j = int(np.argmax(ev.s_spread[n]))
                    else:
                        j = int(np.argmax(np.where(np.isfinite(spread), spread, np.inf)))
                    nxt.append((base, path + (2 * j,)))
                    nxt.append((base, path + (2 * j + 1,)))
                    budget_left -= 1
                    continue
                self_status = "uncovered"
            _record(res, base, path, self_status, side, ev, n, bound)
        queue = nxt
    return res


def _record(res: CoverResult, base, path, status, side, ev: CellEvaluation, n, bound) -> None:
    """A leaf; only certified cells carry data (side, ds/dt at the centre, gradient bound),
    the others store zeros so that every stored number means something to the checker."""
    if status != "certified":
        _record_blank(res, base, path, len(ev.grad[n]), status)
        return
    res.bases.append(tuple(base))
    res.paths.append(tuple(path))
    res.status.append(status)
    res.sides.append(int(side))
    res.sdot_center.append(float(0.5 * (ev.sdot_lo[n] + ev.sdot_hi[n])))
    res.grads.append([float(x) for x in ev.grad[n]])
    res.bounds.append(float(bound))


def _record_blank(res: CoverResult, base, path, d: int, status: str = "uncovered") -> None:
    res.bases.append(tuple(base))
    res.paths.append(tuple(path))
    res.status.append(status)
    res.sides.append(0)
    res.sdot_center.append(0.0)
    res.grads.append([0.0] * d)
    res.bounds.append(0.0)
