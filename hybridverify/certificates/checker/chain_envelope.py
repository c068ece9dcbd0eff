"""The linear-chain envelope of a tube claim, in arb (rigorous ball arithmetic).

Syntax:   A = companion(gains); env = disturbance_envelope(A, D, channels, step, count)
          fb = feedback_maps(A, D, step, count); tr = transfer_maps(order, a, sf, D, step, kf)
Model:    the closed lateral chain of a tube claim, xi' = A xi + G w, |w_k| <= b_k per channel
          (A the companion matrix of the gains; the channels the checker derives from the
          spec: current and mismatch y on e1, mismatch yaw and the hold on e_n; the claim
          names every term).  For a direction d,
              d.xi(s) = d.e^{As} xi0 + int_0^s d.e^{A(s-q)} G w(q) dq,
          so |d.(xi - nominal)| <= sum_k b_k int_0^s |d e^{Aq} G_k| dq  (docs/certificates.md).
Integral: on each sub-interval [q_m, q_m + eta] the integrand g = |d e^{Aq} G_k| is Lipschitz
          with L_m = sup |d A e^{Aq} G_k| <= |d A e^{A q_m} e^{A [0, eta]} G_k|, an arb enclosure
          of the matrix exponential over the whole sub-interval.  An L-Lipschitz g >= 0 has
          int <= eta (g(a) + g(b))/2 + L eta^2/4 (the largest tent above the chord), so the sum
          is an upper bound; ``remainder=False`` drops the L eta^2/4 term (the trapezoid alone,
          which is not a bound: the reference test shows it falls below the exact integral).
Nominal:  the candidate strategies are linear in xi0: node j of the plain feedback is
          D e^{A s_j} xi0, of a rest-to-rest transfer the polynomial reference's derivatives
          (docs/reach.md, "The fixed strategy"); both come as (p x n) arb matrices per node, and
          a bound of sup |(D xi)''| between nodes as maps too.  Nothing here is from
          hybridverify.reach: the checker derives it from the claim's numbers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from flint import arb, arb_mat

FINE = 20  # sub-intervals of the disturbance integral per node step


def gains_from_poles(poles: list[float]) -> list[float]:
    """(k1..kn) with s^n + kn s^(n-1) + ... + k1 = prod (s - p_i), in float64 (the strategy's
    gains are float64 numbers; the claim's must be these to 1e-12 relative)."""
    coeffs = [1.0]
    for p in poles:
        nxt = coeffs + [0.0]
        for i in range(1, len(nxt)):
            nxt[i] -= p * coeffs[i - 1]
        coeffs = nxt
    return [float(c) for c in coeffs[::-1][:-1]]


def companion(gains: list[float]) -> arb_mat:
    """xi_i' = xi_{i+1}, xi_n' = -sum k_i xi_i (exact from the float gains)."""
    n = len(gains)
    rows = [[arb(0)] * n for _ in range(n)]
    for i in range(n - 1):
        rows[i][i + 1] = arb(1)
    rows[n - 1] = [arb(-g) for g in gains]
    return arb_mat(rows)


def unit_interval(t: arb) -> arb:
    """The ball holding [0, t]."""
    return arb(0).union(t)


def _abs_upper(x: arb) -> arb:
    return abs(x).upper()


def disturbance_envelope(A: arb_mat, D: arb_mat, channels: list[tuple[list[float], float]],
                         step: float, count: int, *, fine: int = FINE,
                         remainder: bool = True) -> list[list[arb]]:
    """delta[j][i] >= sum_k b_k int_0^{s_j} |D_i e^{Aq} G_k| dq, j = 0..count (exact arbs)."""
    p, n = D.nrows(), D.ncols()
    eta = arb(step) / fine
    Ee = (A * eta).exp()
    DA = D * A
    DAsub = DA * (A * unit_interval(eta)).exp()
    total = [[arb(0)] * p for _ in range(count + 1)]
    for G, b in channels:
        if b == 0:
            continue
        if b < 0 or len(G) != n:
            raise ValueError("a disturbance channel needs a bound >= 0 and an input of the "
                             "chain's order")
        bb = arb(b)
        v = arb_mat([[arb(g)] for g in G])
        ga = [_abs_upper(x) for x in (D * v).entries()]
        cum = [arb(0)] * p
        for m in range(count * fine):
            lip = [_abs_upper(x) for x in (DAsub * v).entries()]
            v = Ee * v
            gb = [_abs_upper(x) for x in (D * v).entries()]
            for i in range(p):
                piece = eta * (ga[i] + gb[i]) / 2
                if remainder:
                    piece = piece + lip[i] * eta * eta / 4
                cum[i] = (cum[i] + bb * piece).upper()
            ga = gb
            if (m + 1) % fine == 0:
                j = (m + 1) // fine
                total[j] = [(total[j][i] + cum[i]).upper() for i in range(p)]
    return total


@dataclass(frozen=True)
class CandidateMaps:
    """Per node j: ``nominal[j]`` (p x n) with D xi_nominal(s_j) = nominal[j] xi0; per
    interval j (s_j to s_j+1): ``curvature[j]``, a list of (weight, (p x n) map) with
    sup |(D_i xi_nominal)''| <= sum weight |map_i xi0| on the interval."""

    name: str
    nominal: list[arb_mat]
    curvature: list[list[tuple[arb, arb_mat]]]


def feedback_maps(A: arb_mat, D: arb_mat, step: float, count: int) -> CandidateMaps:
    """The plain law: nominal D e^{A s_j}; (D xi)'' = D A^2 e^{A s} xi0, enclosed for s in
    [s_j, s_j + h] by D A^2 e^{A s_j} e^{A [0, h]}."""
    h = arb(step)
    Es = (A * h).exp()
    Esub = (A * unit_interval(h)).exp()
    DA2 = D * A * A
    n = A.nrows()
    E = arb_mat([[arb(1) if i == k else arb(0) for k in range(n)] for i in range(n)])
    nominal, curv = [], []
    for j in range(count + 1):
        nominal.append(D * E)
        if j < count:
            curv.append([(arb(1), DA2 * E * Esub)])
        E = E * Es
    return CandidateMaps("feedback", nominal, curv)


def _falling(i: int, q: int) -> int:
    """i! / (i - q)!"""
    return math.factorial(i) // math.factorial(i - q)


def rest_to_rest_coefficients(order: int, sf: float) -> arb_mat:
    """C (2n x n): the monomial coefficients of the rest-to-rest polynomial from xi0
    (y^(i)(0) = xi0_i for i < n, y^(q)(sf) = 0 for q < n; docs/reach.md)."""
    n, Q = order, 2 * order
    s = arb(sf)
    high = arb_mat([[arb(_falling(i, q)) * s ** (i - q) for i in range(n, Q)] for q in range(n)])
    low = arb_mat([[arb(_falling(i, q)) * s ** (i - q) if i >= q else arb(0)
                    for i in range(n)] for q in range(n)])
    inv_fact = arb_mat([[arb(1) / math.factorial(i) if i == k else arb(0) for k in range(n)]
                        for i in range(n)])
    G = -(high.solve(low))
    top = inv_fact
    bottom = G * inv_fact
    return arb_mat([[top[i, k] for k in range(n)] for i in range(n)]
                   + [[bottom[i, k] for k in range(n)] for i in range(n)])


def transfer_maps(order: int, a: float, sf: float, step: float, count: int,
                  kf: int, rate: bool = False) -> CandidateMaps:
    """The rest-to-rest reference tracked by the law (e0 = 0): the nominal motion is the
    reference, xi_ref = (y, y', .., y^(n-1)) and w_ref = y^(n) - a y^(n-1) (a = 0 for the
    kinematic model), with ``rate`` also w_ref' (the rate form a hold needs), zero from node
    kf = sf / h on; curvature by the finite Taylor sum
    sup |f''| <= sum_m h^m/m! |f^(2+m)(s_j)| (the reference is a polynomial)."""
    n, Q = order, 2 * order
    C = rest_to_rest_coefficients(order, sf)
    aa, h = arb(a), arb(step)
    p = n + 2 if rate else n + 1   # rate: also the row w_ref' (the hold's rate form)
    zero = arb_mat(p, n)

    def deriv(s: arb, q: int) -> arb_mat:    # 1 x n: y^(q)(s) = deriv(s, q) xi0
        if q >= Q:
            return arb_mat(1, n)
        T = arb_mat([[arb(_falling(i, q)) * s ** (i - q) if i >= q else arb(0)
                      for i in range(Q)]])
        return T * C

    def w_row(s: arb, q: int) -> arb_mat:    # the q-th derivative of w_ref
        return deriv(s, n + q) - aa * deriv(s, n - 1 + q)

    nominal, curv = [], []
    for j in range(count + 1):
        s = arb(j) * h
        if j > kf:
            nominal.append(zero)
        else:
            rows = [deriv(s, q) for q in range(n)] + [w_row(s, 0)] + ([w_row(s, 1)] if rate
                                                                         else [])
            nominal.append(arb_mat([[r[0, k] for k in range(n)] for r in rows]))
        if j >= count:
            continue
        if j + 1 > kf:
            curv.append([])
            continue
        terms = []
        for m in range(Q - 2):
            wgt = h ** m / math.factorial(m)
            rows = [deriv(s, i + 2 + m) for i in range(n)] + [w_row(s, 2 + m)] + (
                [w_row(s, 3 + m)] if rate else [])
            terms.append((wgt, arb_mat([[r[0, k] for k in range(n)] for r in rows])))
        curv.append(terms)
    return CandidateMaps(f"transfer {float(arb(sf).mid()):g} s", nominal, curv)
