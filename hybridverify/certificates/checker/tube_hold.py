"""The zero-order hold of a tube claim, re-derived by the checker: the rudder-rate bound on a box.

Syntax:   rate = rudder_rate_upper(box, law, W, gains)     # sup |d delta/dt| on the box (arb)
          slack = hold_slack(prev_rate, rate, law)          # 1 - h max(prev, rate) / Delta
Argument (docs/certificates.md, "The hold term"; the checker's own form of step 6 of
docs/reach.md): the vehicle applies delta_k = law(z(t_k)) on [t_k, t_k + h).  With psi' = r,
xi3 = U cos psi r, the law's input v = w + a xi3 (w the law's linear form, box row n), the rate
form rho = (w A) xi (box row n + 1), the channel inputs |w_j| <= W_j and
R = (v + U sin psi r^2) / (U cos psi) (the commanded r'), the rudder's time derivative is
    b delta' = rho / (U cos psi) + r^3 + R tan psi r + (2 tan psi r - 2 c |r|) R
               - a tan psi r^2 + (Dw1 w1 + Dw2 w2 + (2 tan psi r - a - 2 c |r| - k3) w3)
                 / (U cos psi),
Dw = (-k1, -k2, -(k3 + a)) (from b delta = R - a r - c |r| r, r' = R + w3 / (U cos psi) and
v' = rho + a v + Dw1 w1 + Dw2 w2 - k3 w3).  A sample interval (h <= node step) lies in
B_{j-1} u B_j, so |delta_k - delta(t)| <= h max(D_{j-1}, D_j) with D_j the bound of |delta'|
on B_j; the claim's Delta must exceed it on every box of the prefix (a validity slack > 0),
and then, by induction in time, the hold input stays within U |b| Delta on channel 3.
Every operation is outward rounded (arb_interval.py).
"""

from __future__ import annotations

from flint import arb

from hybridverify.certificates.checker.arb_interval import Iv, amax, lower, upper


def _abs(x: Iv) -> Iv:
    return Iv(x.mig(), x.mag())


def rudder_rate_upper(box: list[Iv], sn: Iv, cs: Iv, law, W: list[arb],
                      gains: list[float]) -> arb:
    """An upper bound of |d delta/dt| on a box (rows xi1..xi3, w, rho) with sin psi in sn and
    cos psi in cs (cs > 0), for every channel input |w_j| <= W_j (module docstring)."""
    U, a, c, b = arb(law.U), arb(law.a), arb(law.c), arb(law.b)
    k1, k2, k3 = (arb(g) for g in gains)
    Ucs = cs.scale(U)
    xi3, w, rho = box[2], box[3], box[4]
    r = xi3.div_pos(Ucs)
    tn = sn.div_pos(cs)
    r2 = r.square()
    v = w + xi3.scale(a)
    R = (v + (sn * r2).scale(U)).div_pos(Ucs)
    tr = tn * r
    absr = _abs(r)
    g0 = tr.scale(arb(2)) + absr.scale(-2 * c)
    nominal = (rho.div_pos(Ucs) + r2 * r + R * tr + g0 * R - (tn * r2).scale(a))
    coef3 = (g0 - Iv.point(a + k3)).mag()
    dist = upper(abs(k1) * W[0] + abs(k2) * W[1] + coef3 * W[2])
    dist_iv = Iv(-dist, dist).div_pos(Ucs)
    return upper((nominal + dist_iv).mag() / abs(b))


def hold_slack(prev_rate: arb, rate: arb, law) -> arb:
    """1 - h max(prev, rate) / Delta, a lower bound (step 6c of docs/reach.md)."""
    change = upper(arb(law.hold_period) * amax(prev_rate, rate))
    return lower(1 - upper(change / arb(law.rudder_step)))
