"""Checker of ``sliding_condition`` and ``crosstrack_sliding`` claims.

Sound parts (exact re-derivation):

* the cells tile the box: every base cell of the grid is present; within each, the split
  paths form a complete binary tree (prefix-free, sum of 2^-depth = 1, one split dimension per
  internal node), so the leaves partition the box; the geometry (grid points, halving,
  centre, upward-rounded half-width) is recomputed here;
* the range of s over each cell is recomputed here (linear surface: exact coefficients;
  cross-track surface: analytic Lipschitz bounds), so which sides of the boundary layer a cell
  needs is the checker's own decision; a "vacuous" cell must lie strictly inside the layer;
* ds/dt at every certified cell's centre is recomputed through the vehicle model with the
  checker's own implementation of the control laws, and must match the stored value;
* the mean-value bound sigma ds/dt(c) + sum_i G_i h_i + eta_c <= 0 is recomputed with the
  stored gradient bounds G; the verdict, covered fraction and certified rate are re-derived.

Evidence, not proof: that the stored G_i bound |d(ds/dt)/dx_i| over each cell comes from the
issuer's interval arithmetic; the checker cannot re-derive it cheaply and instead tests it at
random points of a random subset of cells (a G that is too small is caught where the function
varies faster).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hybridverify.certificates.checker.models import (VARIABLES, Laws, clip, design_problems,
                                                      full_assignment, matrices, split_state,
                                                      vec, wrap)
from hybridverify.certificates.checker.claim_kinds import Context, as_float, register_checker
from hybridverify.certificates.checker.report import Derived
from hybridverify.vehicles.lauv import LAUV

EVIDENCE_CELLS = 48
EVIDENCE_POINTS = 3


# -- geometry ----------------------------------------------------------------------------------

def _grid_point(lo: float, hi: float, i: int, n: int) -> float:
    if i == 0:
        return lo
    if i == n:
        return hi
    return lo + (hi - lo) * i / n


def _cell(lower, upper, grid, base, path) -> tuple[np.ndarray, np.ndarray]:
    d = len(grid)
    lo = np.array([_grid_point(lower[j], upper[j], base[j], grid[j]) for j in range(d)])
    hi = np.array([_grid_point(lower[j], upper[j], base[j] + 1, grid[j]) for j in range(d)])
    for code in path:
        j, b = divmod(code, 2)
        m = 0.5 * (lo[j] + hi[j])
        if b:
            lo[j] = m
        else:
            hi[j] = m
    return lo, hi


def _centre(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    c = 0.5 * (lo + hi)
    return c, np.nextafter(np.maximum(hi - c, c - lo), np.inf)


def tiling_problems(grid: Sequence[int], bases: list, paths: list, d: int) -> list[str]:
    """Do the leaves (base index, split path) partition the box?  Exact integer test."""
    groups: dict[tuple, list[tuple]] = {}
    for b, p in zip(bases, paths):
        b = tuple(int(x) for x in b)
        p = tuple(int(x) for x in p)
        if len(b) != d or any(not 0 <= b[j] < grid[j] for j in range(d)):
            return [f"base index {b} outside the grid"]
        if any(not 0 <= c < 2 * d for c in p):
            return [f"split code outside 0..{2 * d - 1}"]
        groups.setdefault(b, []).append(p)
    expected = int(np.prod(grid))
    if len(groups) != expected:
        return [f"{expected - len(groups)} base cells missing from the tiling"]
    for b, ps in groups.items():
        leaves = set(ps)
        if len(leaves) != len(ps):
            return [f"duplicate cells in base cell {b}"]
        depth = max(len(p) for p in ps)
        if sum(2 ** (depth - len(p)) for p in ps) != 2 ** depth:
            return [f"the cells of base cell {b} do not add up to its volume"]
        split_dim: dict[tuple, int] = {}
        for p in ps:
            for i in range(len(p)):
                pre = p[:i]
                if pre in leaves:
                    return [f"overlapping cells in base cell {b}"]
                dim = p[i] // 2
                if split_dim.setdefault(pre, dim) != dim:
                    return [f"inconsistent split dimensions in base cell {b}"]
    return []


# -- surfaces ----------------------------------------------------------------------------------

class AutopilotSurface:
    """s = k^T (x - x_ref) of the steering or diving law and ds/dt through the 6-DOF model."""

    ROWS = {"steering": ("v", "r", "psi"), "diving": ("w", "q", "theta", "z")}

    def __init__(self, lauv: LAUV, data: dict) -> None:
        self.lauv = lauv
        self.surface = data["surface"]
        if self.surface not in self.ROWS:
            raise ValueError(f"unknown surface {self.surface!r}")
        self.laws = Laws(lauv, data["gains"])
        self.refs = data["references"]
        g = data["gains"][self.surface]
        self.k = vec(g["k"], len(self.ROWS[self.surface]), "k")

    def state(self, names: Sequence[str], x: Sequence[float], pinned: dict) -> dict:
        return full_assignment(names, x, pinned)

    def s(self, point: dict) -> float:
        eta, nu, _ = split_state(point)
        if self.surface == "steering":
            return self.laws.steering(eta, nu, float(self.refs["psi"]),
                                      float(self.refs.get("psi_rate", 0.0)))[1]
        return self.laws.diving(eta, nu, float(self.refs["depth"]))[1]

    def sdot(self, point: dict) -> float:
        eta, nu, cur = split_state(point)
        inputs = self.laws.inputs(eta, nu, self.refs)
        ed, nd = self.lauv.derivatives(eta, nu, inputs, cur)
        if self.surface == "steering":
            rates = [nd[1], nd[5], ed[5]]
        else:
            rates = [nd[2], nd[4], ed[4], ed[2]]
        return float(self.k @ np.array(rates))

    def range_check(self, names: Sequence[str], lower: Sequence[float],
                    upper: Sequence[float]) -> list[str]:
        angle, ref = (("psi", float(self.refs["psi"])) if self.surface == "steering"
                      else ("theta", 0.0))
        if angle in names:
            j = list(names).index(angle)
            if not (ref - math.pi < lower[j] and upper[j] < ref + math.pi):
                return [f"{angle} error leaves (-pi, pi): the surface is not linear on the box"]
        return []

    def spread(self, names: Sequence[str], lo: np.ndarray, hi: np.ndarray, c: np.ndarray,
               h: np.ndarray, pinned: dict) -> np.ndarray:
        coef = dict(zip(self.ROWS[self.surface], self.k))
        return np.array([abs(coef.get(n, 0.0)) * h[j] for j, n in enumerate(names)])


class CrossTrackSurface:
    """sigma (5.29) of the cross-track law (5.28) on a track along +x, and sigma' (6-DOF).

    eps = -y (positive to port), U = |(u, v)|, psi_c = wrap(psi + atan2(v, u)),
    sigma = -U r cos psi_c - l1 U sin psi_c + l2 eps; the yaw row (a1, a2, b) of the steering
    model at the current surge u (a1, a2 affine in u, b = b(1) u |u|, from the vehicle model).
    sigma' = d sigma/dt by the chain rule through the vehicle model's derivatives.
    """

    def __init__(self, lauv: LAUV, data: dict) -> None:
        self.lauv = lauv
        gains = data["gains"]
        self.laws = Laws(lauv, gains)
        ct = gains["crosstrack"]
        self.l1, self.l2 = float(ct["lambda1"]), float(ct["lambda2"])
        self.eta, self.phi = float(ct["eta"]), float(ct["phi"])
        A0, _ = matrices(lauv, "steering", 0.0)
        A1, B1 = matrices(lauv, "steering", 1.0)
        self.yaw = (float(A0[1, 1]), float(A1[1, 1] - A0[1, 1]), float(A0[1, 0]),
                    float(A1[1, 0] - A0[1, 0]), float(B1[1, 0]))
        self.refs = data["references"]

    def _sigma(self, eta, nu) -> tuple[float, float, float]:
        u, v, r = nu[0], nu[1], nu[5]
        pc = wrap(eta[5] + math.atan2(v, u))
        U = math.sqrt(u * u + v * v)
        sig = -U * r * math.cos(pc) - self.l1 * U * math.sin(pc) + self.l2 * (-eta[1])
        return sig, pc, U

    def s(self, point: dict) -> float:
        eta, nu, _ = split_state(point)
        return self._sigma(eta, nu)[0]

    def sdot(self, point: dict) -> float:
        eta, nu, cur = split_state(point)
        sig, pc, U = self._sigma(eta, nu)
        cs, sn = math.cos(pc), math.sin(pc)
        u, v, r = nu[0], nu[1], nu[5]
        a10, a11, a20, a21, b1 = self.yaw
        a1, a2, b = a10 + a11 * u, a20 + a21 * u, b1 * u * abs(u)
        den = U * b * cs
        if abs(den) <= 1e-6 or abs(cs) <= 1e-6:
            dr = 0.0
        else:
            num = (-U * cs * (a1 * r + a2 * v) + U * r * r * sn + self.l1 * (-U * r * cs)
                   + self.l2 * (-U * sn) + self.eta * math.tanh(sig / self.phi))
            dr = num / den
        lim_f, lim_t = self.lauv.fin_limit, self.lauv.thrust_limit
        inputs = [clip(self.laws.thrust(nu, float(self.refs["surge"])), lim_t),
                  clip(dr, lim_f), clip(self.laws.diving(eta, nu, float(self.refs["depth"]))[0],
                                        lim_f)]
        ed, nd = self.lauv.derivatives(eta, nu, inputs, cur)
        U2 = u * u + v * v
        pc_dot = ed[5] + (u * nd[1] - v * nd[0]) / U2
        U_dot = (u * nd[0] + v * nd[1]) / U
        return float(-self.l2 * ed[1]
                     + (-r * cs - self.l1 * sn) * U_dot
                     + (U * r * sn - self.l1 * U * cs) * pc_dot
                     - U * cs * nd[5])

    def range_check(self, names: Sequence[str], lower: Sequence[float],
                    upper: Sequence[float]) -> list[str]:
        idx = {n: j for j, n in enumerate(names)}
        for n in ("sigma", "u", "v", "r"):
            if n not in idx:
                return [f"the cross-track box must bound {n}"]
        if not lower[idx["u"]] > 0:
            return ["the cross-track box needs u > 0"]
        psi_max = (max(abs(lower[idx["psi"]]), abs(upper[idx["psi"]])) if "psi" in idx
                   else None)
        vmax = max(abs(lower[idx["v"]]), abs(upper[idx["v"]]))
        if psi_max is not None and psi_max + math.atan(vmax / lower[idx["u"]]) >= math.pi:
            return ["psi_cte leaves (-pi, pi) on the box"]
        return []

    def state(self, names: Sequence[str], x: Sequence[float], pinned: dict) -> dict:
        """The state of box coordinates: sigma is a coordinate, y follows by inverting (5.29)."""
        vals = {n: float(pinned[n]) for n in pinned}
        for n, val in zip(names, x):
            vals[n] = float(val)
        sig = vals.pop("sigma")
        if "y" in vals or set(vals) | {"y"} != set(VARIABLES):
            raise ValueError("cross-track coordinates: sigma and every state but y, once")
        u, v, r = vals["u"], vals["v"], vals["r"]
        pc = wrap(vals["psi"] + math.atan2(v, u))
        U = math.sqrt(u * u + v * v)
        eps = (sig + U * r * math.cos(pc) + self.l1 * U * math.sin(pc)) / self.l2
        vals["y"] = -eps
        return vals

    def spread(self, names: Sequence[str], lo: np.ndarray, hi: np.ndarray, c: np.ndarray,
               h: np.ndarray, pinned: dict) -> np.ndarray:
        """sigma is a coordinate: its range over a cell is exactly the cell's sigma interval."""
        return np.array([h[j] if n == "sigma" else 0.0 for j, n in enumerate(names)])


# -- the check ---------------------------------------------------------------------------------

def _check_cover(data: dict, ctx: Context, surf) -> Derived:
    problems: list[str] = []
    box = data["box"]
    names = [str(n) for n in box["names"]]
    d = len(names)
    lower = [as_float(x, "box lower") for x in box["lower"]]
    upper = [as_float(x, "box upper") for x in box["upper"]]
    grid = [int(n) for n in box["grid"]]
    if len(lower) != d or len(upper) != d or len(grid) != d or len(set(names)) != d:
        raise ValueError("box names, bounds and grid must have one entry per variable")
    order = ("sigma",) + VARIABLES
    if any(n not in order for n in names) or list(names) != [v for v in order if v in names]:
        raise ValueError("box names must be state variables in canonical order")
    if any(not lo < hi for lo, hi in zip(lower, upper)) or any(n < 1 for n in grid):
        raise ValueError("box bounds must satisfy low < high, grid >= 1")
    pinned = {str(k): as_float(v, "pinned value") for k, v in data["pinned"].items()}
    eta_c = as_float(data["eta_c"], "eta_c")
    phi = as_float(data["phi"], "phi")
    if not (eta_c > 0 and phi > 0):
        raise ValueError("eta_c and phi must be positive")
    cells = data["cells"]
    bases, paths = cells["base"], cells["path"]
    status, sides = cells["status"], cells["side"]
    sdots, grads = cells["sdot_center"], cells["grad"]
    n = len(status)
    if not all(len(x) == n for x in (bases, paths, sides, sdots, grads)):
        raise ValueError("cell columns have different lengths")
    problems += surf.range_check(names, lower, upper)
    problems += tiling_problems(grid, bases, paths, d)
    gains = data["gains"]
    for sub in ("steering", "diving"):
        problems += [f"{sub} gains: {p}" for p in
                     design_problems(ctx.vehicle, sub, gains[sub],
                                     as_float(gains["design_speed"], "design_speed"))]
    rates: list[float] = []
    covered = 0.0
    certified_idx: list[int] = []
    geometry: dict[int, tuple] = {}
    for i in range(n):
        st = status[i]
        if st not in ("certified", "vacuous", "uncovered"):
            raise ValueError(f"unknown cell status {st!r}")
        if st != "certified" and (int(sides[i]) != 0 or as_float(sdots[i], "sdot") != 0.0
                                  or any(as_float(x, "grad") != 0.0 for x in grads[i])):
            problems.append(f"cell {i} ({st}) must carry no side, rate or gradient data")
            continue
        if st == "uncovered":
            continue
        lo, hi = _cell(lower, upper, grid, [int(x) for x in bases[i]],
                       [int(x) for x in paths[i]])
        c, h = _centre(lo, hi)
        point = surf.state(names, c, pinned)
        s_c = surf.s(point)
        ds = float(np.sum(surf.spread(names, lo, hi, c, h, pinned)))
        need = set()
        if s_c + ds >= phi:
            need.add(1)
        if s_c - ds <= -phi:
            need.add(-1)
        covered += 2.0 ** (-len(paths[i]))
        if st == "vacuous":
            if need:
                problems.append(f"cell {i} is marked inside the boundary layer but s reaches "
                                f"{'+' if 1 in need else '-'}phi on it")
            continue
        side = int(sides[i])
        if side not in (1, -1) or not need <= {side}:
            problems.append(f"cell {i}: s can reach the side(s) {sorted(need)} of the layer, "
                            f"certified side {side}")
            continue
        g = vec(grads[i], d, "gradient bound")
        if np.any(g < 0):
            problems.append(f"cell {i}: negative gradient bound")
            continue
        sd = surf.sdot(point)
        stored = as_float(sdots[i], "sdot_center")
        if abs(sd - stored) > 1e-9 * (1.0 + abs(sd)):
            problems.append(f"cell {i}: stored ds/dt at the centre {stored:.12g} differs from "
                            f"the recomputed {sd:.12g}")
            continue
        bound = side * sd + float(g @ h)
        if not bound + eta_c <= 0.0:
            problems.append(f"cell {i}: the mean-value bound {bound + eta_c:.3g} > 0 does not "
                            "prove the sliding condition")
            continue
        rates.append(-bound)
        certified_idx.append(i)
        geometry[i] = (lo, hi, c, h, point, sd, g)
    # evidence: the stored gradient bounds at random points of random certified cells
    rng = np.random.default_rng(ctx.seed)
    pick = (rng.choice(certified_idx, size=min(EVIDENCE_CELLS, len(certified_idx)),
                       replace=False) if certified_idx else [])
    for i in pick:
        lo, hi, c, h, point, sd, g = geometry[int(i)]
        for _ in range(EVIDENCE_POINTS):
            x = lo + (hi - lo) * rng.random(d)
            sx = surf.sdot(surf.state(names, x, pinned))
            if abs(sx - sd) > float(g @ np.abs(x - c)) + 1e-9 * (1.0 + abs(sd)):
                problems.append(f"cell {int(i)}: the stored gradient bound is too small "
                                "(ds/dt varies faster at a sampled point)")
                break
    total = float(np.prod(grid))
    frac = covered / total
    if abs(frac - as_float(data["covered_fraction"], "covered_fraction")) > 1e-12:
        problems.append("stored covered fraction differs from the recomputed one")
    if not all(math.isfinite(r) for r in rates):   # min() would skip a NaN
        problems.append("a recomputed cell rate is not finite")
    cert_rate = min(rates) if rates else None
    stored_rate = data.get("certified_rate")
    if (cert_rate is None) != (stored_rate is None) or (
            cert_rate is not None and not abs(cert_rate - as_float(stored_rate, "rate"))
            <= 1e-9 * (1.0 + abs(cert_rate))):
        problems.append("stored certified rate differs from the recomputed one")
    ce = data.get("counterexample")
    if ce is not None:
        state = {str(k): as_float(v, "counterexample") for k, v in ce["state"].items()}
        if set(state) != set(names):
            raise ValueError("counterexample must assign the box variables")
        point = surf.state(names, [state[nm] for nm in names], pinned)
        s_c, sd = surf.s(point), surf.sdot(point)
        side = 1 if s_c > 0 else -1
        if not (abs(s_c) >= phi and side * sd + eta_c > 0):
            problems.append("the counterexample does not violate the sliding condition")
        return Derived("violated", -(side * sd + eta_c), tuple(problems))
    complete = (not problems) and all(st != "uncovered" for st in status)
    if complete:
        return Derived("holds", None if cert_rate is None else cert_rate - eta_c,
                       tuple(problems))
    return Derived("unknown", None, tuple(problems))


def check_sliding(data: dict, ctx: Context) -> Derived:
    return _check_cover(data, ctx, AutopilotSurface(ctx.vehicle, data))


def check_crosstrack(data: dict, ctx: Context) -> Derived:
    return _check_cover(data, ctx, CrossTrackSurface(ctx.vehicle, data))


register_checker("sliding_condition", check_sliding)
register_checker("crosstrack_sliding", check_crosstrack)
