"""Margins of a tube cell, re-derived by the checker in outward-rounded arb interval arithmetic.

Syntax:   law = ChainLaw(...); scores = cell_scores(law, maps, delta, X, Y, nodes)
          margin = select_margin(scores, tau, semantics, law)   # a lower bound (exact arb)
Argument (docs/certificates.md, "The tube checker"; the same five steps as docs/reach.md,
"Why inside is sound", derived again from the claim's numbers):
1. envelope: |D_i (xi(s) - nominal(s))| <= delta_i(s) for every admissible disturbance history
   while the law is valid (chain_envelope.py);
2. node boxes P_j +/- delta_j and interval boxes hull(P_j, P_j+1) +/- (h^2/8 sup|(D_i xi)''|
   + delta_j+1), for every start in the cell (the nominal is linear in xi0, and xi0 is affine
   in the cell's y at fixed psi and r, so an interval y gives the exact range);
3. validity: on every interval box |sin psi| < sin(heading limit) and |delta| <= limit, with
   b delta = w/(U cos psi) + tan psi r^2 - c |r| r, r = xi3/(U cos psi) ("lauv-yaw"), or the
   turn rate w/(U cos psi) ("kinematic");
4. along track: x(s_j+1) in x(s_j) + h [U cos psi_lo + ucx - u_rov - bx, U cos psi_hi + ... + bx];
5. claims: "at" the box at tau in d <= rho; "by" some node s_j <= tau with its box in d <= rho,
   or a certain crossing of x = 0 (x0 <= 0 <= xlo_m, m <= tau / h) with every interval box
   whose x-range holds 0 inside y^2 + k psi^2 <= rho^2.
Every number is a lower bound of the margin of (5.10): rho minus an upper bound of the distance,
or rho times a lower bound of the validity slack.
"""

from __future__ import annotations

from dataclasses import dataclass

from flint import arb, arb_mat

from hybridverify.certificates.checker.arb_interval import (Iv, ZERO, amax, amin, lower,
                                                            sqrt_upper, upper)
from hybridverify.certificates.checker.chain_envelope import CandidateMaps
from hybridverify.certificates.checker.tube_hold import hold_slack, rudder_rate_upper

NEG = arb(-1e300)   # "no certificate from here" (below every claimed margin)
#: The node step is a ball h = [step (1 - r), step (1 + r)]: every bound holds for each grid
#: step in it (the model is time-invariant), so a node j is at j h for the h a slice time
#: needs (budget_node), compared exactly; r covers the float rounding of decimal times.
STEP_RAD = 1e-15


def step_ball(step: float) -> arb:
    """The node step as a ball (STEP_RAD)."""
    return arb(step, step * STEP_RAD)


@dataclass(frozen=True)
class ChainLaw:
    """The model and law numbers a cell needs (all checked against the spec by tube_claims)."""

    order: int
    U: float
    u_rov: float
    a: float
    c: float
    b: float
    limit: float            # rudder (rad) or turn rate (rad/s)
    ucx: float
    vcy: float
    bx: float               # along-track disturbance bound (sum of the along channels)
    k: float
    rho: float
    heading_limit: float    # rad
    psi0: float             # the slice's heading and yaw rate
    r0: float
    step: float
    count: int              # nodes 0..count
    hold_period: float | None = None   # zero-order hold (s), None: continuous time
    rudder_step: float = 0.0           # the claim's Delta (rad), checked on every box

    def xi0_rest(self) -> tuple[arb, ...]:
        """xi0 but its first entry y, at the slice's psi0, r0: (U sin psi0 + vcy, U cos psi0 r0)
        for "lauv-yaw", (U sin psi0 + vcy,) for "kinematic"."""
        U, psi = arb(self.U), arb(self.psi0)
        rest = (U * psi.sin() + arb(self.vcy), U * psi.cos() * arb(self.r0))
        return rest[: self.order - 1]


def _psi_interval(box_xi2: Iv, law: ChainLaw, clip: bool) -> tuple[Iv, Iv]:
    """(sin psi, psi) on a box of xi2: sin psi = (xi2 - vcy)/U, psi = asin (clipped for nodes)."""
    inv_u = arb(1) / arb(law.U)
    sn = (box_xi2 - Iv.point(law.vcy)).scale(inv_u)
    if clip:
        one = arb(1)
        sn_c = Iv(amax(amin(sn.lo, one), -one), amin(amax(sn.hi, -one), one))
        return sn, sn_c.asin()
    return sn, sn.asin()


def _box_slack(box: list[Iv], law: ChainLaw, sin_lim: arb
               ) -> tuple[arb, Iv | None, Iv | None, Iv | None]:
    """(lower bound of the validity slack, psi, cos psi, sin psi) on one interval box."""
    inv_u = arb(1) / arb(law.U)
    sn = (box[1] - Iv.point(law.vcy)).scale(inv_u)
    psi_slack = lower(1 - upper(sn.mag() / sin_lim))
    if not psi_slack > 0:
        return psi_slack, None, None, None
    psi = sn.asin()
    cs = psi.cos_half()
    Ucs = cs.scale(arb(law.U))
    w = box[law.order]
    if law.order == 3:
        r = box[2].div_pos(Ucs)
        t = sn.div_pos(cs) * r.square()
        q = r.signed_square().scale(arb(-law.c))
        u = (w.div_pos(Ucs) + t + q).scale(arb(1) / arb(law.b))
    else:
        u = w.div_pos(Ucs)
    u_slack = lower(1 - upper(u.mag() / arb(law.limit)))
    return amin(psi_slack, u_slack), psi, cs, sn


@dataclass(frozen=True)
class LateralTrack:
    """What a cell's lateral chain gives, per interval j (s_j to s_j+1) while the law is valid:
    the validity prefix (slack of B_0..B_j), cos psi on B_j, y^2 + k psi^2 on B_j and on the
    node box j+1 (upper bounds).  It depends on the cell's y-range and the candidate only."""

    prefix: list[arb]
    cos: list[Iv]
    lat_box: list[arb]
    lat_node: list[arb]


class Profile:
    """One candidate at the slice's (psi0, r0): the nominal projections and the curvature bound
    as functions of the start y (linear, and a weighted sum of |linear|), cached by (node, y)
    so that neighbouring cells share them."""

    def __init__(self, law: ChainLaw, maps: CandidateMaps):
        rest = law.xi0_rest()

        def split(M: arb_mat, i: int) -> tuple[arb, arb]:
            base = ZERO
            for kk, v in enumerate(rest, start=1):
                base = base + M[i, kk] * v
            return base, M[i, 0]

        p = maps.nominal[0].nrows()   # order + 1, + 1 with a hold (the rate row)
        self.p = p
        self._nom = [[split(M, i) for i in range(p)] for M in maps.nominal]
        self._curv = [[[(w, *split(M, i)) for w, M in terms] for i in range(p)]
                      for terms in maps.curvature]
        self._cache: dict[tuple[str, int, float], list[arb]] = {}

    def nominal(self, j: int, y: float) -> list[arb]:
        key = ("n", j, y)
        if key not in self._cache:
            yy = arb(y)
            self._cache[key] = [base + sens * yy for base, sens in self._nom[j]]
        return self._cache[key]

    def curvature(self, j: int, y: float) -> list[arb]:
        """Upper bounds of sum_m w_m |L_m xi0| per direction, at the start y."""
        key = ("c", j, y)
        if key not in self._cache:
            yy = arb(y)
            out = []
            for terms in self._curv[j]:
                acc = ZERO
                for w, base, sens in terms:
                    acc = acc + w * abs(base + sens * yy)
                out.append(upper(acc))
            self._cache[key] = out
        return self._cache[key]


def lateral_track(law: ChainLaw, prof: Profile, delta: list[list[arb]], y0: float, y1: float,
                  nodes: int, W: list[arb] | None = None, gains: list[float] | None = None
                  ) -> LateralTrack:
    """Steps 2-3 of the module docstring for the starts with y in [y0, y1] (at psi0, r0).  The
    nominal is linear in y and the curvature bound convex, so both ends bound them.  With a
    hold (law.hold_period) the boxes carry the rate row too, and the rudder step
    h max(D_j-1, D_j) must stay below Delta (tube_hold.py; W the per-channel input bounds)."""
    k, h = arb(law.k), step_ball(law.step)
    p = prof.p
    sin_lim = arb(law.heading_limit).sin()
    eighth = h * h / 8
    out = LateralTrack([], [], [], [])
    if not abs(arb(law.psi0)) < arb(law.heading_limit):
        return out

    def rng(vals: list[arb]) -> Iv:
        return Iv(amin(*[lower(v) for v in vals]), amax(*[upper(v) for v in vals]))

    prev = list(zip(prof.nominal(0, y0), prof.nominal(0, y1)))
    prefix = arb(1)
    prev_rate = None
    for j in range(nodes):
        nxt = list(zip(prof.nominal(j + 1, y0), prof.nominal(j + 1, y1)))
        c0, c1 = prof.curvature(j, y0), prof.curvature(j, y1)
        box = []
        for i in range(p):
            r = upper(eighth * amax(c0[i], c1[i]) + delta[j + 1][i])
            box.append(rng([*prev[i], *nxt[i]]).widen(r))
        slack, psi, cs, sn = _box_slack(box, law, sin_lim)
        if law.hold_period is not None and psi is not None:
            rate = rudder_rate_upper(box, sn, cs, law, W, gains)
            slack = amin(slack, hold_slack(rate if prev_rate is None else prev_rate, rate, law))
            prev_rate = rate
        prefix = amin(prefix, slack)
        if psi is None or not prefix > 0:
            break
        nb = [rng(list(nxt[i])).widen(delta[j + 1][i]) for i in range(p)]
        _, npsi = _psi_interval(nb[1], law, clip=True)
        out.prefix.append(prefix)
        out.cos.append(cs)
        out.lat_box.append(upper(box[0].mag() ** 2 + k * psi.mag() ** 2))
        out.lat_node.append(upper(nb[0].mag() ** 2 + k * npsi.mag() ** 2))
        prev = nxt
    return out


@dataclass(frozen=True)
class CellScores:
    """by[j], at[j] (nodes 0..J) and at_box[j] (intervals 0..J-1): margin lower bounds."""

    by: list[arb]
    at: list[arb]
    at_box: list[arb]


def cell_scores(law: ChainLaw, track: LateralTrack, X: Iv, Y: Iv, nodes: int) -> CellScores:
    """Steps 4-5 for the cell X x Y, from the lateral track of its y-range and candidate."""
    rho, k, h = arb(law.rho), arb(law.k), step_ball(law.step)
    psi0 = arb(law.psi0)
    d0 = sqrt_upper(upper(X.mag() ** 2 + Y.mag() ** 2 + k * abs(psi0) ** 2))
    at = [lower(rho - d0)]
    at_box: list[arb] = []
    base_x = arb(law.ucx) - arb(law.u_rov)
    U, bx = arb(law.U), arb(law.bx)
    xlo, xhi = [X.lo], [X.hi]
    ranges: list[Iv] = []
    for j in range(min(nodes, len(track.prefix))):
        cs = track.cos[j]
        xlo.append(lower(xlo[j] + h * (U * cs.lo + base_x - bx)))
        xhi.append(upper(xhi[j] + h * (U * cs.hi + base_x + bx)))
        xr = Iv(amin(xlo[j], xlo[j + 1]), amax(xhi[j], xhi[j + 1]))
        ranges.append(xr)
        rp = lower(rho * track.prefix[j])
        at_box.append(amin(lower(rho - sqrt_upper(upper(xr.mag() ** 2 + track.lat_box[j]))), rp))
        xn = Iv(xlo[j + 1], xhi[j + 1])
        at.append(amin(lower(rho - sqrt_upper(upper(xn.mag() ** 2 + track.lat_node[j]))), rp))
    at += [NEG] * (nodes + 1 - len(at))
    at_box += [NEG] * (nodes - len(at_box))
    by, best = [], NEG
    for v in at:
        best = amax(best, v)
        by.append(best)
    # the crossing of x = 0 (step 5): first node m >= 1 with xlo_m >= 0, from x0 <= 0
    if X.hi <= 0 and not X.lo >= 0:
        for m in range(1, len(xlo)):
            if xlo[m] >= 0:
                held = [track.lat_box[i] for i in range(m) if ranges[i].contains_zero()]
                if held:
                    sc = amin(lower(rho - sqrt_upper(amax(*held))),
                              lower(rho * track.prefix[m - 1]))
                    by = by[:m] + [amax(v, sc) for v in by[m:]]
                break
    return CellScores(by, at, at_box)


def budget_node(tau: float, step: float, count: int, semantics: str
                ) -> tuple[int, bool] | None:
    """(index, on_node) for a time left tau >= 0, by exact comparison in arb with the grid
    steps h of step_ball(step) (module constant STEP_RAD): "by" the largest node j <= count
    with j h_lo <= tau (the grid h_lo has every node up to j by tau); "at" node j when tau / j
    lies in the ball (the grid tau / j has node j at tau), else the interval j with
    j h_lo <= tau < (j + 1) h_lo (j < count); None when "at" tau is past the horizon."""
    h = step_ball(step)
    h_lo = arb(h.lower())
    t = arb(tau)
    j = max(0, min(count, int(tau / step)))
    while j + 1 <= count and arb(j + 1) * h_lo <= t:
        j += 1
    while j > 0 and not arb(j) * h_lo <= t:
        j -= 1
    if semantics == "by":
        return j, True
    for q in (j, j + 1):
        if q == 0 and tau == 0:
            return 0, True
        if 1 <= q <= count and h.contains(t / arb(q)):
            return q, True
    if j < count and t < arb(j + 1) * h_lo:
        return j, False
    return None


def select_margin(scores: CellScores, tau: float, semantics: str, law: ChainLaw) -> arb:
    """The cell's margin lower bound for a time left tau under the semantics."""
    if tau < 0:
        return NEG
    node = budget_node(tau, law.step, law.count, semantics)
    if node is None:
        return NEG
    j, on = node
    if semantics == "by":
        return scores.by[j]
    return scores.at[j] if on else scores.at_box[j]
