"""Certified saturating prefixes: a constant rudder for t_p, then a certified funnel (issue 14).

Syntax:   pre = PrefixSet.build(model, levels, durations, node_step, heading_limit)
          land = pre.enclose(boxes, rows_prefix)            # PrefixEnclosure of start boxes
          by, at, atb, slack = pre.scores(family, boxes, p, g)   # prefixed candidate (p, g)
          PrefixedPolicy(pre.prefixes[p], family.candidates[g], family) # the strategy flown
Strategy: a prefixed candidate (p, g) holds the rudder at delta_p for t_p seconds (t_p a whole
          number of node steps, so a multiple of the control period of a [hold] table, and the
          handover falls on a sample), then flies candidate g of funnels.FunnelFamily from the
          state reached, with its reference (if any) computed from that state.  A funnel
          sequence in the sense of Majumdar and Tedrake: the prefix funnel ends in the inlet of
          a certified chain funnel.  Which (p, g) a state or cell uses is proposed by a search
          (library.py): evidence only; the argument below decides.
Why a prefixed candidate's margin is sound (docs/reach.md, "Saturating prefixes"), for every
start state in a box [x] x [y] x [psi] x [r] and every admissible disturbance:
  1. During the prefix the rudder is constant, so (5.7)-(5.8) read psi' = r,
     r' = g(r) + e_r with g(r) = a r + c |r| r + b delta_p and the yaw residual |e_r| <= b_r
     (the [mismatch] yaw bound; 0 without the table).  They do not involve the current, x or
     y.  A zero-order hold of a constant is exact (no hold term during the prefix).
  2. g is C^1 with g'(r) = a + 2 c |r| < 0 (a, c < 0): strictly decreasing.  By the comparison
     principle for the scalar ODE (Lipschitz in r, any measurable e_r), every r(t) lies
     between the solutions r_lo, r_hi of r' = g(r) -/+ b_r from r0_lo, r0_hi.
  3. Validated step for r_hi over a sub-step eta from an upper value B (r_lo is symmetric):
     the exact solution from B is monotone (scalar autonomous ODE), and since g decreases, it
     lies in H = hull(B, B + eta g(B)) (increasing: r(s) <= B + s g(B) as g(r(s)) <= g(B);
     decreasing: r(s) >= B + s g(B) likewise).  It is C^2 with r'' = g'(r) g(r), so Taylor's
     theorem with the Lagrange remainder gives r(s) <= B + s g(B) + s^2/2 S, S = sup over H of
     g'(r) g(r) (interval arithmetic), for s in [0, eta]: the next upper value, and by
     integrating, int_0^eta r <= eta B + eta^2/2 g(B) + eta^3/6 S.  The true r_hi is below the
     solution from B (monotone dependence on the start), so the bounds chain over sub-steps.
     The largest r on the sub-step is max(B_k, B_k+1) (monotone solution).  Every operation is
     outward-rounded (hybridverify.intervals), H is widened by a rounding margin.
  4. psi(t) = psi0 + int r: psi(t_k) in [Psi_lo_k, Psi_hi_k] from the integral bounds of 3,
     and on the sub-step psi lies in [Psi_lo_k + eta min(0, A_k, A_k+1), Psi_hi_k + eta
     max(0, B_k, B_k+1)].
  5. x' = U cos psi + ucx - u_rov + w_x, y' = U sin psi + vcy + w_y, with |w_x| <= b_x (the
     current's dx plus the mismatch x term, disturbance.py) and |w_y| <= b_1 (dy plus the
     mismatch y term): interval sums over the sub-steps with the psi interval of each.  On a
     sub-step x (and y) lies between the hulls of its end bounds.
  6. Safety of the prefix: |psi| < heading limit on every sub-step (the slack 1 - max|psi| /
     limit > 0), and x < 0 on every sub-step (the upper bound), so *during the prefix* the
     state neither leaves the model's validity region nor crosses the dock plane, and no "by"
     claim is made during it (after the handover the tail's claim is the one of "by" in
     docs/reach.md, which allows an entry into the target after x = 0).
  7. The state at t_p lies in the landing box (x, y, psi, r bounds at the last node).
     FunnelFamily.cell_scores(landing box, g) bounds the margin of every state of that box
     under candidate g with the time left tau - t_p (its own argument, funnels.py a-c, and
     membership.py steps 1-6, with the spec's current, mismatch and hold terms; the chain's
     hold samples start at the handover, a sample instant).  The prefixed margin is the
     minimum of that and the prefix slacks of 6, rho (1 - max|psi| / limit) and -max x:
     positive only when every step holds.  The union over candidates of sound inner sets is sound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from hybridverify import intervals as iv
from hybridverify.reach.disturbance import disturbance_terms
from hybridverify.reach.dynamics import DockingModel, wrap_heading
from hybridverify.reach.strategy import COS_PSI_CLIP, TrackingPolicy

SUBSTEPS = 4        # sub-steps eta = node step / SUBSTEPS of the validated prefix enclosure
_PAD = 1e-12        # absolute widening of the hull H of step 3 (the sign of g(B) in floats)


@dataclass(frozen=True)
class Prefix:
    """A constant rudder ``delta`` (rad) held for ``steps`` node steps of ``node_step`` s."""

    delta: float
    steps: int
    node_step: float

    @property
    def duration(self) -> float:
        return self.steps * self.node_step

    def to_dict(self) -> dict:
        return {"delta": self.delta, "steps": self.steps}


@dataclass(frozen=True)
class PrefixEnclosure:
    """Start boxes pushed through one prefix: the landing boxes (N, 8) as cell rows
    (x0, x1, y0, y1, psi0, psi1, r0, r1), the largest |psi| and the largest x upper bound
    over the whole prefix (N,)."""

    landing: np.ndarray
    psi_abs: np.ndarray
    x_hi: np.ndarray


def _g(model: DockingModel, r: iv.Interval, u: iv.Interval) -> iv.Interval:
    """g(r) = a r + c |r| r + u on intervals (step 2)."""
    return iv.add(iv.add(iv.scale(model.a, r), iv.scale(model.c, iv.signed_square(r))), u)


def _r_step(model: DockingModel, B: np.ndarray, u: np.ndarray, eta: float, upper: bool
            ) -> tuple[np.ndarray, np.ndarray]:
    """(the bound at eta, the bound of the integral over [0, eta]) of the solution of
    r' = g(r) + u from B: an upper bound when ``upper``, else a lower bound (step 3)."""
    pt = (B, B)
    g0 = _g(model, pt, (u, u))
    end = iv.add(pt, iv.scale(eta, g0))
    H = iv.hull(pt, end)
    pad = _PAD + 1e-9 * (np.abs(H[0]) + np.abs(H[1]))
    H = (H[0] - pad, H[1] + pad)
    gH = _g(model, H, (u, u))
    dg = iv.add((np.full_like(B, model.a), np.full_like(B, model.a)),
                iv.scale(2.0 * model.c, iv.absolute(H)))
    S = iv.mul(dg, gH)
    half, sixth = 0.5 * eta * eta, eta ** 3 / 6.0
    val = iv.add(iv.add(pt, iv.scale(eta, g0)), iv.scale(half, S))
    integ = iv.add(iv.add(iv.scale(eta, pt), iv.scale(half, g0)), iv.scale(sixth, S))
    k = 1 if upper else 0
    return val[k], integ[k]


@dataclass(frozen=True)
class PrefixSet:
    """The prefixes of a library: rudder levels x durations (whole node steps)."""

    model: DockingModel
    prefixes: tuple[Prefix, ...]
    node_step: float
    heading_limit: float
    _tables: dict = field(default_factory=dict, compare=False, repr=False)   # _r_table's

    @staticmethod
    def build(model: DockingModel, levels: tuple[float, ...], durations: tuple[float, ...],
              node_step: float, heading_limit: float) -> "PrefixSet":
        """Levels are fractions of the rudder limit (+1: full rudder to port, -1: starboard),
        durations in seconds rounded to whole node steps (at least one)."""
        steps = sorted({max(1, int(round(d / node_step))) for d in durations})
        pre = tuple(Prefix(float(lv * model.control_limit), k, float(node_step))
                    for lv in levels for k in steps)
        return PrefixSet(model, pre, float(node_step), float(heading_limit))

    @property
    def size(self) -> int:
        return len(self.prefixes)

    def to_dict(self) -> dict:
        return {"prefixes": [p.to_dict() for p in self.prefixes], "node_step": self.node_step,
                "substeps": SUBSTEPS}

    # -- the enclosure (module docstring, steps 1-6) -------------------------------------------
    def _r_table(self, delta: float, steps: int):
        """The validated r-bounds of step 3 from every value of a fine r grid (a table per
        rudder level): (grid (G,), A, B (G, K+1) lower/upper values at the sub-step nodes,
        IA, IB (G, K) lower/upper integrals over each sub-step).  By monotone dependence on
        the start, the upper bound from the smallest grid value >= r0_hi bounds r_hi, the
        lower bound from the largest grid value <= r0_lo bounds r_lo."""
        K = steps * SUBSTEPS
        key = (float(delta), K)
        cache = self._tables
        for (d, k), tab in cache.items():
            if d == float(delta) and k >= K:
                return tab
        m = self.model
        eta = self.node_step / SUBSTEPS
        br = float(m.mismatch[2])
        ub = iv.scale(m.b, (np.array([delta]), np.array([delta])))
        u_lo, u_hi = iv.sub(ub, (br, br))[0][0], iv.add(ub, (br, br))[1][0]
        grid = np.round(np.arange(-_R_GRID_HALF, _R_GRID_HALF + 0.5 * _R_GRID_STEP,
                                  _R_GRID_STEP), 12)
        G = grid.size
        A = np.empty((G, K + 1))
        B = np.empty((G, K + 1))
        IA = np.empty((G, K))
        IB = np.empty((G, K))
        A[:, 0] = B[:, 0] = grid
        uh, ul = np.full(G, u_hi), np.full(G, u_lo)
        for k in range(K):
            B[:, k + 1], IB[:, k] = _r_step(m, B[:, k], uh, eta, True)
            A[:, k + 1], IA[:, k] = _r_step(m, A[:, k], ul, eta, False)
        tab = (grid, A, B, IA, IB)
        cache[key] = tab
        return tab

    def enclose(self, boxes: np.ndarray, delta, steps) -> PrefixEnclosure:
        """Start boxes (N, 8) through prefixes (delta, steps), one per row or one for all:
        vectorized over the boxes and the sub-steps (the r-bounds from the tables of
        ``_r_table``; the sums outward-padded)."""
        c = np.atleast_2d(np.asarray(boxes, dtype=float))
        N = c.shape[0]
        delta = np.broadcast_to(np.asarray(delta, dtype=float), (N,))
        steps = np.broadcast_to(np.asarray(steps, dtype=int), (N,))
        levels = np.unique(delta)
        if levels.size == 1:
            return self._enclose(c, float(levels[0]), steps)
        land, psi_abs, x_hi = np.empty((N, 8)), np.empty(N), np.empty(N)
        for d in levels:
            rows = np.nonzero(delta == d)[0]
            e = self._enclose(c[rows], float(d), steps[rows])
            land[rows], psi_abs[rows], x_hi[rows] = e.landing, e.psi_abs, e.x_hi
        return PrefixEnclosure(land, psi_abs, x_hi)

    def _enclose(self, c: np.ndarray, delta: float, steps: np.ndarray) -> PrefixEnclosure:
        m = self.model
        N = c.shape[0]
        kk = steps * SUBSTEPS                                       # sub-steps per row
        K = int(kk.max()) if N else 0
        eta = self.node_step / SUBSTEPS
        grid, At, Bt, IAt, IBt = self._r_table(delta, max(K // SUBSTEPS, 1))
        ih = np.searchsorted(grid, c[:, 7], side="left")          # smallest grid >= r0_hi
        il = np.searchsorted(grid, c[:, 6], side="right") - 1     # largest grid <= r0_lo
        out = (ih >= grid.size) | (il < 0)
        ih, il = np.clip(ih, 0, grid.size - 1), np.clip(il, 0, grid.size - 1)
        A, B = At[il, :K + 1], Bt[ih, :K + 1]
        IA, IB = IAt[il, :K], IBt[ih, :K]
        dist = disturbance_terms(m, 3)
        bx, by = dist.along_bound, float(dist.chain_bound[0])
        # psi at the sub-step nodes (step 4): psi0 + the cumulated integral bounds
        Plo = np.concatenate([c[:, 4:5], _sum_down(c[:, 4], IA)], axis=1)   # (N, K+1)
        Phi = np.concatenate([c[:, 5:6], _sum_up(c[:, 5], IB)], axis=1)
        seg = (_down(Plo[:, :-1] + eta * np.minimum(0.0, np.minimum(A[:, :-1], A[:, 1:]))),
               _up(Phi[:, :-1] + eta * np.maximum(0.0, np.maximum(B[:, :-1], B[:, 1:]))))
        cs = iv.cos_within_pi(seg)
        sn = iv.sin(seg)
        base = m.nominal[0] - m.u_rov
        xr = iv.scale(eta, iv.add(iv.scale(m.U, cs), (base - bx, base + bx)))
        yr = iv.scale(eta, iv.add(iv.scale(m.U, sn), (m.nominal[1] - by, m.nominal[1] + by)))
        Xlo = np.concatenate([c[:, 0:1], _sum_down(c[:, 0], xr[0])], axis=1)
        Xhi = np.concatenate([c[:, 1:2], _sum_up(c[:, 1], xr[1])], axis=1)
        Ylo = np.concatenate([c[:, 2:3], _sum_down(c[:, 2], yr[0])], axis=1)
        Yhi = np.concatenate([c[:, 3:4], _sum_up(c[:, 3], yr[1])], axis=1)
        live = np.arange(K)[None] < kk[:, None]                    # sub-steps of each row
        psi_abs = np.maximum(np.where(live, iv.magnitude(seg), 0.0).max(axis=1, initial=0.0),
                             iv.magnitude((c[:, 4], c[:, 5])))
        x_hi = np.maximum(np.where(live, Xhi[:, 1:], -np.inf).max(axis=1, initial=-np.inf),
                          c[:, 1])
        rows = np.arange(N)
        land = np.column_stack([Xlo[rows, kk], Xhi[rows, kk], Ylo[rows, kk], Yhi[rows, kk],
                                Plo[rows, kk], Phi[rows, kk], A[rows, kk], B[rows, kk]])
        psi_abs = np.where(out | ~np.isfinite(psi_abs), np.inf, psi_abs)
        return PrefixEnclosure(land, psi_abs, x_hi)

    def slack(self, enc: PrefixEnclosure) -> np.ndarray:
        """(N,) the prefix's margin term (step 6): min(rho (1 - max|psi| / limit), -max x)."""
        rho = self.model.rho
        s = np.minimum(rho * (1.0 - enc.psi_abs / self.heading_limit), -enc.x_hi)
        return np.where(np.isfinite(s), s, -rho)

    def scores(self, family, boxes: np.ndarray, p: int, g: int):
        """Chain scores (by, at, atb) of candidate g on the landing boxes of prefix p from the
        start boxes (N, 8), and the prefix slack (N,) (module docstring, step 7).  The scores
        are indexed by the chain's own budget tau - t_p; see ``margins``."""
        pre = self.prefixes[int(p)]
        enc = self.enclose(boxes, pre.delta, pre.steps)
        slack = self.slack(enc)
        land = enc.landing.copy()
        ok = slack > 0
        # rows whose prefix failed get a harmless box (their margin is the negative slack)
        safe = np.array([-1.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
        land[~ok] = safe
        land[:, 4:6] = np.clip(land[:, 4:6], -self.heading_limit, self.heading_limit)
        by, at, atb = family.cell_scores(land, int(g))
        return (by, at, atb), slack

    def margins(self, family, boxes: np.ndarray, p: int, g: int, taus: np.ndarray,
                semantics: str) -> np.ndarray:
        """(N,) margins of prefixed candidate (p, g) for start boxes with time left taus."""
        scores, slack = self.scores(family, boxes, p, g)
        t_p = self.prefixes[int(p)].duration
        tt = np.broadcast_to(np.asarray(taus, dtype=float), slack.shape) - t_p
        tt = np.where(tt > -1e-9, np.maximum(tt, 0.0), tt)       # a budget of exactly t_p
        chain = family.select(scores, tt, semantics)
        return np.minimum(chain, slack)


_R_GRID_STEP = 0.0005   # rad/s, the r grid of the prefix tables
_R_GRID_HALF = 0.5      # rad/s: |r0| beyond it is not certified (far beyond the turn rate)
_EPS = np.finfo(float).eps


def _sum_down(start: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """Lower bounds of start + the running sums of terms (N, K): the float cumsum minus the
    recursive-summation error bound (k + 1) eps sum |.| (a margin of 2x on gamma_k)."""
    total = start[:, None] + np.cumsum(terms, axis=1)
    mag = np.abs(start)[:, None] + np.cumsum(np.abs(terms), axis=1)
    k = np.arange(1, terms.shape[1] + 1)[None]
    return _down(total - 2.0 * (k + 1) * _EPS * mag - 1e-300)


def _sum_up(start: np.ndarray, terms: np.ndarray) -> np.ndarray:
    """Upper bounds of start + the running sums (see _sum_down)."""
    return -_sum_down(-start, -terms)


def _down(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, -np.inf)


def _up(x: np.ndarray) -> np.ndarray:
    return np.nextafter(x, np.inf)


def point_boxes(states: np.ndarray) -> np.ndarray:
    """Degenerate boxes (N, 8) of points (N, 4)."""
    s = np.atleast_2d(np.asarray(states, dtype=float))
    return np.repeat(s, 2, axis=1)


class PrefixedPolicy:
    """The strategy of a prefixed candidate: rudder ``delta`` until ``duration``, then the
    funnel candidate's law with its reference computed from the state at the handover.

    ``control`` (one run): the handover is the first state queried at s >= duration (under a
    hold, the sample at t_p, since t_p is a whole number of control periods).  Batches of runs
    (validate.simulate) call ``handover_many`` at t_p and then ``control_many``."""

    def __init__(self, prefix: Prefix, tail_candidate, family):
        self.prefix = prefix
        self.delta = float(prefix.delta)
        self.duration = float(prefix.duration)
        self.tail_candidate = tail_candidate
        self._family = family
        self.strategy = family.strategies[tail_candidate.pole_set]
        self.sf = tail_candidate.sf
        self._tail: TrackingPolicy | None = None
        self._coeffs: np.ndarray | None = None      # (S, 2n) per-run references

    def tail(self, state: np.ndarray) -> TrackingPolicy:
        """The chain policy of a handover state."""
        return self._family.policy(self.tail_candidate.index, np.asarray(state, dtype=float))

    def control(self, state, s: float, saturate: bool = True) -> float:
        if s < self.duration - 1e-9:
            return self.delta
        if self._tail is None:
            self._tail = self.tail(state)
        return self._tail.control(state, s - self.duration, saturate)

    def handover_many(self, states: np.ndarray) -> None:
        """Fix the references of a batch of runs from their states at t_p (rows)."""
        states = np.atleast_2d(np.asarray(states, dtype=float))
        if self.sf is None:
            self._coeffs = np.zeros((states.shape[0], 0))
            return
        from hybridverify.reach.reference import RestToRest
        self._coeffs = RestToRest(self.strategy.order, self.sf).coefficients(
            self.strategy.xi(states))

    def control_many(self, states: np.ndarray, s: float) -> np.ndarray:
        """The saturated rudder of a batch of runs at time s (after ``handover_many`` once s
        reaches the handover)."""
        states = np.asarray(states, dtype=float)
        if s < self.duration - 1e-9:
            return np.full(states.shape[0], self.delta)
        if self._coeffs is None or self._coeffs.shape[0] != states.shape[0]:
            raise RuntimeError("call handover_many at the handover before the tail")
        st, m = self.strategy, self.strategy.model
        n = st.order
        q = s - self.duration
        xi_ref = np.zeros((states.shape[0], n))
        v_ref = np.zeros(states.shape[0])
        if self.sf is not None and q < self.sf:
            C = self._coeffs
            deg = C.shape[1] - 1
            vals = []
            for k in range(n + 1):
                acc = np.zeros(states.shape[0])
                for i in range(k, deg + 1):
                    acc = acc + C[:, i] * (math.factorial(i) / math.factorial(i - k)
                                           * q ** (i - k))
                vals.append(acc)
            xi_ref, v_ref = np.stack(vals[:n], 1), vals[n]
        xi = st.xi(states)
        v = v_ref - (xi - xi_ref) @ np.asarray(st.gains)
        psi = wrap_heading(states[:, 2])
        cpsi = np.maximum(np.cos(psi), COS_PSI_CLIP)
        r = states[:, 3]
        rdot = (v + m.U * np.sin(psi) * r * r) / (m.U * cpsi)
        u = (rdot - m.a * r - m.c * np.abs(r) * r) / m.b
        return np.clip(u, -m.control_limit, m.control_limit)

    def reset(self) -> None:
        """Forget the handover (to fly the policy again from a new start)."""
        self._tail, self._coeffs = None, None

    @property
    def name(self) -> str:
        return (f"rudder {math.degrees(self.delta):+.1f} deg for {self.duration:g} s, then "
                f"{self.tail_candidate.name}")


__all__ = ["Prefix", "PrefixEnclosure", "PrefixSet", "PrefixedPolicy", "SUBSTEPS",
           "point_boxes"]
