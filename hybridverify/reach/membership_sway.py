"""Sound membership for the "lauv-sway" tube: the pivot chain, its internal state, the boxes.

Syntax:   cert = SwayCertifier(strategy, Enclosure.build(strategy, T, h, rate_direction=...),
                               heading_limit, transfer_steps); cert.evaluate(states, taus, "by")
Inputs:   states (N, 5) = [x, y, psi, v, r] in the ROV frame (v the sway velocity through the
          water), taus (N,) time left; the interface of membership.Certifier, whose candidates,
          nominal motions, selection and decision it shares (only the box steps differ).

Why the claim is sound (docs/reach.md, "Sway as a state" and "Why inside is sound"; the steps
of membership.py's header are cited as M1-M6):
1. The chain.  Under the law of pivot_chain.py, wherever |delta| <= limit and |B2| phi_r >=
   LG_CLIP (the clip does not act), the pivot chain xi = (y_p, xi2, xi3) obeys exactly
   xi' = A xi + e1 w1 + e2 w2 + e3 w3 (pivot_chain.py's module docstring gives L_f xi3 and
   L_g xi3; tests/reach/test_reach_sway.py checks them against CasADi's Jacobians), with
   |w_j| <= b_j of disturbance.py ("lauv-sway"): w1 = dy + e_y, w2 = cos psi e_vp, w3 =
   phi_vp e_vp + phi_r e_r + B2 phi_r (delta_k - delta).  b_2 and b_3 use the bounds S_vp,
   S_r of |phi_vp|, |phi_r| over the operating box |psi| < pi/2, |v| <= sway_limit, |r| <=
   yaw_rate_limit; they hold while the state is in that box (checked in step 3).  So the
   envelope of M1 (the same Enclosure, its law direction w = v_cmd - c1 xi3 with c1 =
   PivotCoefficients.law_shift in place of a) and the boxes of M2 hold unchanged: every
   state at s in [s_j, s_j+1] has (xi1, xi2, xi3, w[, w']) in the interval box B_j.
2. The internal state v_p = v + l r (rudder-free: l = -B1/B2), tracked as eta = v_p - gamma
   xi3 with gamma = beta_l / (-alpha U) (the quasi-static gain of v_p on xi3 at psi = 0: r
   then depends on xi3 and eta, which interval boxes keep apart, instead of on the strongly
   correlated pair (xi3, v_p)).  With D = U_e cos psi - v_p sin psi > 0 and r from xi3 (3a),
       v_p' = alpha v_p + beta_l r + Qv|v|v + Qr|r|r + e_vp = -mu v_p + beta_l xi3 / D
              + kappa (Qv|v|v + Qr|r|r) + e_vp,
       mu = -alpha kappa,  kappa = (U cos psi - v_p sin psi) / D,
   and xi3' = v_cmd + w3 = w + c1 xi3 + w3, so
       eta' = -mu eta + (nu - gamma c1) xi3 + kappa (Qv|v|v + Qr|r|r) - gamma w + e,
       nu = beta_l (1 - cos psi + v_p sin psi / U) / D,  |e| <= e_vp + |gamma| b_3,
   a scalar contraction (mu = 5.77 s^-1 at psi = 0).  On box B_j, given an a-priori interval H
   of eta over [s_j, s_j+1], interval arithmetic bounds mu and the input g there (v_p = eta +
   gamma xi3, psi and r by 3a, w from the enclosure's law direction); with mu_c the middle of
   [mu], eta' = -mu_c eta + g~, g~ in [g] - ([mu] - mu_c) H, so (the solution of a linear
   equation with an interval input)
       eta(s_j+1) in e^{-mu_c h} E_j + (1 - e^{-mu_c h}) [g~] / mu_c,
       eta(s) in th E_j + (1 - th) [g~] / mu_c, th = e^{-mu_c (s - s_j)} in [e^{-mu_c h}, 1],
       whose endpoints are affine in th, so eta(s) in hull(E_j, eta(s_j+1)) over the step,
   widened by a relative 1e-12 for the rounding of exp and the quotients.  If the hull lies
   strictly inside H, eta cannot leave H in the step (at a first exit it would be inside the
   hull), so H was a valid a-priori bound: the induction in time of M6d.  The certifier
   starts from the hull the step gives with eta frozen at E_j (a probe, not an enclosure),
   inflated, and inflates it by a quarter of its width up to _TRIES times; a step whose hull
   is not inside H is invalid (slack -1).  A valid step is refined once with H = its hull
   (sound: eta stays in the hull).  eta(0) = v0 + l r0 - gamma xi3(0).  The start itself
   must lie in the operating box (|psi0| < heading limit, |v0| < sway_limit, |r0| <
   yaw_rate_limit), where every first-exit argument begins.
3. Validity on each box B_j (interval arithmetic, hybridverify.intervals, through the
   one definition pivot_chain.pivot_terms evaluated on interval_forms.Box):
   a. psi = asin((xi2 - vcy) / sqrt(U^2 + v_p^2)) - atan(v_p / U) (xi2 solved for psi on the
      branch |psi + atan(v_p/U)| < pi/2, which holds in the operating box by the check of the
      constructor); r from xi3 = phi(psi, v_p, r): where phi_r > 0 on R_0 = [-yaw_rate_limit,
      yaw_rate_limit] phi is strictly increasing in r, so the solution in R_0 is unique and
      lies in every interval Newton image N(X) = r_c - (phi(r_c) - xi3) / phi_r(X) (mean
      value theorem); a guess X around -lin/D that passes the Newton test N(X) inside X holds
      it, else the Newton steps start from R_0.  The slack 1 - |R| / yaw_rate_limit > 0 keeps
      the true r inside R_0 (the first-exit argument of 2).
   b. slacks: heading |psi| < heading limit, sway |v_p - l r| < sway_limit, yaw rate (a),
      the clip |B2| phi_r >= LG_CLIP, the rudder |delta| <= limit with delta = (w - rem) /
      (B2 phi_r), rem = L_f xi3 - c1 xi3 in the centred (mean-value) form rem(z_c) +
      grad rem(B) (z - z_c), which keeps the cancelling linear part in r exact (the role of
      M3's w; interval_forms.py), and with a hold the rudder step (4).  If every slack is
      positive on B_0..B_{m-1} the description of 1 holds up to s_m (the law never
      saturates nor clips and the state stays in the operating box).
4. Zero-order hold (M6, with the rate of this law).  delta = (w - rem) / (B2 phi_r), so
       delta' = (w' - rem' - delta B2 phi_r') / (B2 phi_r),
   w' = (w A) xi + sum_j (w . e_j) w_j (the enclosure tracks the rate direction w A; each
   channel input enters once with |w . e_j| b_j), rem' = grad rem . z', phi_r' = grad phi_r .
   z' over B_j, with z' = (psi', v_p', r') = (r, P + e_vp, R0 + B2 delta_k + e_r) and delta_k
   in delta(B_j) +/- Delta (the held rudder: |delta_k - delta| <= Delta before the first
   violation, M6d).  So |d delta/dt| <= D_j on B_j, and the slack 1 - h max(D_j-1, D_j) /
   Delta of M6c gives |delta_k - delta(t)| <= Delta by the induction of M6d.
5. Along-track (M4): x' = U cos psi - v sin psi + ucx - u_rov + w_x with v = v_p - l r on
   the box; the claims (M5) use y = y_p - l sin psi (an interval) and psi on the nodes and
   boxes (the nodes' psi from the node's xi2 and v_p(s_j)): membership.Certifier._claims.
Rounding, exactly: the interval operations (hybridverify.intervals) round outward, but the
derived constants (PivotCoefficients: alpha, beta_l, Qv, Qr, U_e, l, B2; gamma, c1 and the
operating-box sups S_vp, S_r) are float values used as exact, i.e. the claim is about the
model with those float coefficients; the chain coordinates of the start (xi0, the nominal
motions) are plain float.  eta(0) is widened by a relative 1e-12 for the float xi3(0) and
gamma (step 2); the trusted checker (docs/reach.md, "What the trusted checker will need")
is to derive the constants in its own interval arithmetic.
Not offered: cells (cell_node_scores) and the [library]; the trusted checker does not yet
re-check this model (docs/reach.md, "Sway as a state: what the checker needs").
"""

from __future__ import annotations

import math

import numpy as np

from hybridverify import intervals as iv
from hybridverify.reach.disturbance import disturbance_terms, sway_internal_bound
from hybridverify.reach.dynamics import wrap_heading
from hybridverify.reach.interval_forms import BOX_OPS, Box
from hybridverify.reach.membership import Certifier, law_direction
from hybridverify.reach.pivot_chain import LG_CLIP, PivotChainStrategy, pivot_terms

#: a-priori enclosure tries per step (step 2)
_TRIES = 3
#: pieces of the yaw-rate range in the rudder and rate bounds (step 3b)
_PIECES = 4
#: Newton iterations of the yaw rate from xi3 (step 3a)
_R_ITER = 4


def _widen_abs(a, eps):
    return a[0] - eps, a[1] + eps


def _intersect(a, b):
    return np.maximum(a[0], b[0]), np.minimum(a[1], b[1])


class SwayCertifier(Certifier):
    """The certifier of the "lauv-sway" tube (module docstring)."""

    # the box steps are a loop over the nodes of many small interval operations: larger blocks
    # amortize their per-call cost
    _chunk = 2048

    def __init__(self, strategy: PivotChainStrategy, enclosure, heading_limit: float,
                 transfer_steps: tuple[int, ...] = ()):
        super().__init__(strategy, enclosure, heading_limit, transfer_steps)
        m = strategy.model
        self.k = strategy.coefficients
        self._evp = sway_internal_bound(m)
        self._myaw = float(m.mismatch[3])
        self._c1 = float(strategy.law_shift)
        self._law = law_direction(strategy)
        self._dist = disturbance_terms(m, 3).chain_bound
        # step 2: the internal state eta = v_p - gamma xi3, gamma = beta_l / (-alpha U) the
        # quasi-static gain of v_p on xi3 at psi = 0 (so r depends on xi3 and eta, not on the
        # pair (xi3, v_p) that interval boxes would decorrelate); its inputs: e_vp and, through
        # xi3' = v_cmd + w3, gamma |w3| <= gamma b3
        self._gamma = self.k.beta_l / (-self.k.alpha * self.k.U)
        self._eta_in = self._evp + abs(self._gamma) * float(self._dist[2])
        # step 4 of Certifier: |v sin psi| <= sway_limit adds to the along-track reach
        V = (m.U * (1.0 + 1e-12) + (m.nominal[0] - m.u_rov)
             + disturbance_terms(m, 3).along_bound + m.sway_limit)
        self._x_reach = enclosure.count * enclosure.step * max(V, 0.0)
        if not self.k.U_e > 0.0:
            raise ValueError("the pivot chain needs U + beta_l > 0")
        # step 3a: psi = asin(...) - atan(v_p/U) takes the branch |psi + atan(v_p/U)| < pi/2,
        # which every state of the operating box is on when this holds
        vp_max = m.sway_limit + self.k.l * m.yaw_rate_limit
        if not self.heading_limit + math.atan(vp_max / self.k.U) < 0.5 * math.pi:
            raise ValueError("heading limit plus atan(v_p max / U) must stay below 90 deg")

    def cell_node_scores(self, cells):
        raise ValueError("cells are not offered for the lauv-sway model (docs/reach.md)")

    # -- step 2-3a: heading, yaw rate and the internal state on one box -------------------------
    def _heading_of(self, X2, V):
        """psi over xi2 in X2 and v_p in V (step 3a), in outward-rounded interval operations."""
        m, U = self.strategy.model, self.k.U
        R = iv.sqrt(iv.add((np.full_like(V[0], U * U),) * 2, iv.square(V)))
        a = iv.div_pos(iv.sub(X2, (np.full_like(V[0], m.nominal[1]),) * 2), R)
        a = (np.clip(a[0], -1.0, 1.0), np.clip(a[1], -1.0, 1.0))   # the true value is in [-1, 1]
        return iv.sub(iv.asin(a), iv.atan(iv.div_const(V, U)))

    def _yaw_rate_of(self, X3, H, V, c, s, D):
        """(R, slack) the yaw rate from xi3 (step 3a) with eta in H, v_p in V, cos psi in c,
        sin psi in s and D = U_e cos psi - v_p sin psi.

        xi3 = phi(psi, v_p, r) with phi(r) - xi3 = D r + alpha cos psi eta + cos psi
        (Qv|v|v + Qr|r|r) - (1 - alpha gamma cos psi) xi3 (v_p = eta + gamma xi3 substituted,
        so xi3 enters once).  Where phi_r > 0 on R_0 = [-yaw_rate_limit, yaw_rate_limit], phi
        is strictly increasing in r there, so the equation has at most one solution in R_0;
        the interval Newton image N(X) = r_c - (phi(r_c) - xi3) / phi_r(X) holds every solution
        in X (mean value theorem), and N(X) inside X proves one there (the Newton test).  So:
        a guess X around -lin/D passes the test, or the Newton steps start from R_0 itself
        (X_i = N(X_{i-1}) n X_{i-1}); either way the solution in R_0, if the true r is in R_0,
        lies in the result, and the slack 1 - |result| / yaw_rate_limit > 0 keeps the true r
        inside R_0 by the first-exit argument of step 2."""
        k, rm = self.k, float(self.strategy.model.yaw_rate_limit)
        one = (np.ones_like(V[0]), np.ones_like(V[0]))
        lin = iv.sub(iv.scale(k.alpha, iv.mul(c, H)),
                     iv.mul(iv.sub(one, iv.scale(k.alpha * self._gamma, c)), X3))
        twoQv, twoQr = 2.0 * k.l * k.Qv, 2.0 * k.Qr
        base = iv.sub(iv.scale(k.U_e, c), iv.mul(V, s))

        def phi_r(R):
            v = iv.sub(V, iv.scale(k.l, R))
            return iv.add(base, iv.mul(c, iv.sub(iv.scale(twoQr, iv.absolute(R)),
                                                 iv.scale(twoQv, iv.absolute(v)))))

        def newton(R):
            rc = 0.5 * (R[0] + R[1])
            rcI = (rc, rc)
            v_c = iv.sub(V, iv.scale(k.l, rcI))
            q = iv.add(iv.scale(k.Qv, iv.signed_square(v_c)),
                       iv.scale(k.Qr, iv.signed_square(rcI)))
            f = iv.add(iv.add(iv.mul(D, rcI), lin), iv.mul(c, q))
            return iv.sub(rcI, iv.div_pos(f, phi_r(R)))

        R0 = (np.full_like(V[0], -rm), np.full_like(V[0], rm))
        monotone = phi_r(R0)[0] > 0.0
        g = iv.div_pos(iv.neg(lin), D)
        X = _intersect(_widen_abs(g, 0.25 * (g[1] - g[0]) + 5e-3), R0)
        NX = newton(X)
        passed = monotone & (NX[0] > X[0]) & (NX[1] < X[1])
        R = NX
        for _ in range(2):
            R = _intersect(newton(R), R)
        if not passed.all():
            Rf = R0
            for _ in range(_R_ITER):
                Fa = newton(Rf)
                Rf = _intersect(Fa, Rf)
            R = tuple(np.where(passed, a, b) for a, b in zip(R, Rf))
        R = tuple(np.where(monotone, a, b) for a, b in zip(R, R0))
        slack = np.where(monotone & (R[0] <= R[1]), 1.0 - iv.magnitude(R) / rm, -1.0)
        return R, slack

    def _vp_step(self, X2, X3, W, H, E0, h):
        """Step 2 on one box, in eta = v_p - gamma xi3: (hull of eta, eta at the next node,
        psi, r, r slack, valid) given the a-priori interval H of eta over the step."""
        k = self.k
        V = iv.add(H, iv.scale(self._gamma, X3))
        P_ = self._heading_of(X2, V)
        c, s = iv.cos(P_), iv.sin(P_)
        Vs = iv.mul(V, s)
        D = iv.sub(iv.scale(k.U_e, c), Vs)
        R, rslack = self._yaw_rate_of(X3, H, V, c, s, D)
        kappa = iv.div_pos(iv.sub(iv.scale(k.U, c), Vs), D)
        mu = iv.scale(-k.alpha, kappa)
        one = (np.ones_like(V[0]), np.ones_like(V[0]))
        nu = iv.div_pos(iv.scale(k.beta_l, iv.add(iv.sub(one, c), iv.scale(1.0 / k.U, Vs))), D)
        v = iv.sub(V, iv.scale(k.l, R))
        Qq = iv.add(iv.scale(k.Qv, iv.signed_square(v)), iv.scale(k.Qr, iv.signed_square(R)))
        g = iv.add(iv.mul(iv.sub(nu, (np.full_like(V[0], self._gamma * self._c1),) * 2), X3),
                   iv.mul(kappa, Qq))
        g = iv.sub(g, iv.scale(self._gamma, W))
        g = iv.add(g, (np.full_like(g[0], -self._eta_in), np.full_like(g[0], self._eta_in)))
        mu_c = 0.5 * (mu[0] + mu[1])
        ok = np.isfinite(mu_c) & (mu[0] > 0.0)
        mu_c = np.where(ok, mu_c, 1.0)
        dmu = iv.sub(mu, (mu_c, mu_c))
        gt = iv.sub(g, iv.mul(dmu, H))
        e = np.exp(-mu_c * h)
        q = (1.0 - e) / mu_c
        nxt = iv.add(_scale_arr(e, E0), _scale_arr(q, gt))
        # eta(s) in th E0 + (1 - th) [g~] / mu_c, th = e^{-mu_c (s - s_j)} in [e^{-mu_c h}, 1]:
        # its endpoints are affine in th, so the union over the step is hull(E0, eta(s_j+1))
        hull = iv.hull(E0, nxt)
        # exp and the quotients are rounded: widen by a relative 1e-12 of the magnitudes
        eps = 1e-12 * (iv.magnitude(E0) + iv.magnitude(gt) / mu_c) + 1e-15
        hull, nxt = _widen_abs(hull, eps), _widen_abs(nxt, eps)
        inside = ok & (hull[0] > H[0]) & (hull[1] < H[1])
        return hull, nxt, P_, R, rslack, inside

    def _internal(self, blo, bhi, E0):
        """The eta recursion over the nodes (step 2), vectorized over the rows: node intervals
        (N, M+1), box intervals, psi and r on the boxes (N, M), the step and r slacks."""
        N, M = blo.shape[0], blo.shape[1]
        h = self.enc.step
        out = {name: np.empty((N, M)) for name in ("Elo", "Ehi", "Plo", "Phi", "Rlo", "Rhi",
                                                   "rslack", "valid")}
        nlo, nhi = np.empty((N, M + 1)), np.empty((N, M + 1))
        nlo[:, 0], nhi[:, 0] = E0
        alive = np.ones(N, dtype=bool)
        for j in range(M):
            Ej = (nlo[:, j], nhi[:, j])
            X2 = (blo[:, j, 1], bhi[:, j, 1])
            X3 = (blo[:, j, 2], bhi[:, j, 2])
            W = (blo[:, j, 3], bhi[:, j, 3])
            # the first a-priori guess: the hull the step gives with eta frozen at the node
            # interval (a probe, not an enclosure), inflated
            probe = self._vp_step(X2, X3, W, Ej, Ej, h)[0]
            H = _widen_abs(iv.hull(Ej, probe), 0.2 * (probe[1] - probe[0]) + 2e-5)
            H = tuple(np.where(np.isfinite(a), a, b) for a, b in zip(H, _widen_abs(Ej, 1e-3)))
            done = np.zeros(N, dtype=bool)
            res = None
            for _ in range(_TRIES):
                cur = self._vp_step(X2, X3, W, H, Ej, h)
                take = cur[5] & ~done
                if res is None:
                    res = list(cur[:5])
                else:
                    res = [tuple(np.where(take, cb, rb) for cb, rb in zip(c_, r_))
                           if isinstance(c_, tuple) else np.where(take, c_, r_)
                           for c_, r_ in zip(cur[:5], res)]
                done |= cur[5]
                if done.all():
                    break
                # epsilon inflation: the last hull, widened by a quarter of its width
                Hn = iv.hull(H, cur[0])
                Hn = _widen_abs(Hn, 0.25 * (Hn[1] - Hn[0]) + 1e-5)
                H = tuple(np.where(done, a, b) for a, b in zip(H, Hn))
            # refine once with the valid hull as the a-priori interval
            ref = self._vp_step(X2, X3, W, res[0], Ej, h)
            keep = done & ref[5]
            pick = lambda a, b: tuple(np.where(keep, x, y)                # noqa: E731
                                      for x, y in zip(_intersect(a, b), b))
            hull, nxt, P_, R = (pick(ref[i], res[i]) for i in range(4))
            rs = np.where(keep, np.maximum(ref[4], res[4]), res[4])
            out["Elo"][:, j], out["Ehi"][:, j] = hull
            out["Plo"][:, j], out["Phi"][:, j] = P_
            out["Rlo"][:, j], out["Rhi"][:, j] = R
            out["rslack"][:, j] = rs
            out["valid"][:, j] = done
            nlo[:, j + 1] = np.where(done, nxt[0], -np.inf)
            nhi[:, j + 1] = np.where(done, nxt[1], np.inf)
            alive &= done & (rs > 0.0)
            if not alive.any():
                # every row has an invalid box: the later boxes cannot certify (the claims
                # take the prefix minimum of the slacks), so they are marked invalid unseen
                for name in ("Elo", "Plo", "Rlo"):
                    out[name][:, j + 1:] = -np.inf
                for name in ("Ehi", "Phi", "Rhi"):
                    out[name][:, j + 1:] = np.inf
                out["rslack"][:, j + 1:] = -1.0
                out["valid"][:, j + 1:] = 0.0
                nlo[:, j + 2:], nhi[:, j + 2:] = -np.inf, np.inf
                break
        return out, (nlo, nhi)

    # -- step 3b-4: the law on the boxes -----------------------------------------------------
    def _law_quantities(self, P_, V, R, W, rate):
        """(max |rudder|, clip slack, max |rudder rate| or None) on boxes (steps 3b, 4): the
        yaw-rate range R is cut into _PIECES pieces, each evaluated in the centred form, and
        the worst piece counts (the cut only tightens: every point is in some piece)."""
        edges = [R[0] + (R[1] - R[0]) * (i / _PIECES) for i in range(_PIECES + 1)]
        umax = np.zeros_like(V[0])
        rmax = None if rate is None else np.zeros_like(V[0])
        clip = np.full_like(V[0], np.inf)
        for i in range(_PIECES):
            Ri = (edges[i] if i == 0 else np.nextafter(edges[i], -np.inf),
                  edges[i + 1] if i == _PIECES - 1 else np.nextafter(edges[i + 1], np.inf))
            u, cs, dr = self._law_piece(P_, V, Ri, W, rate)
            umax = np.maximum(umax, iv.magnitude(u))
            clip = np.minimum(clip, cs)
            if dr is not None:
                rmax = np.maximum(rmax, dr)
        return umax, clip, rmax

    def _law_piece(self, P_, V, R, W, rate):
        """(rudder interval, clip slack, |rudder rate| bound or None) on one piece."""
        k, m = self.k, self.strategy.model
        z = [Box.variable(P_[0], P_[1], 0, 3), Box.variable(V[0], V[1], 1, 3),
             Box.variable(R[0], R[1], 2, 3)]
        t = pivot_terms(BOX_OPS, k, *z)
        rem = t["Lf3"] - self._c1 * t["phi"]
        mid = [0.5 * (a[0] + a[1]) for a in (P_, V, R)]
        tc = pivot_terms(BOX_OPS, k, *[Box.of(q, q) for q in mid])
        remc = iv.sub(tc["Lf3"].value, iv.scale(self._c1, tc["phi"].value))
        mv = remc
        for gi, a, q in zip(rem.grad, (P_, V, R), mid):
            mv = iv.add(mv, iv.mul(gi, (a[0] - q, a[1] - q)))
        # the offsets a - q are rounded; widen the centred form by a relative 1e-12
        eps = 1e-12 * (iv.magnitude(mv) + 1.0) * 4.0
        remv = _intersect(_widen_abs(mv, eps), rem.value)
        phi_r = t["phi_r"].value
        clip_slack = np.where(phi_r[0] > 0.0, 1.0 - LG_CLIP / (abs(k.b2) * phi_r[0]), -1.0)
        den = iv.scale(k.b2, phi_r)                     # B2 phi_r < 0 on valid boxes
        num = iv.sub(W, remv)
        u = iv.div_pos(iv.neg(num), iv.neg(den))
        if rate is None:
            return u, clip_slack, None
        Delta = float(m.hold_rudder_step)
        dk = _widen_abs(u, Delta)
        evp = (np.full_like(V[0], -self._evp), np.full_like(V[0], self._evp))
        er = (np.full_like(V[0], -self._myaw), np.full_like(V[0], self._myaw))
        zdot = (R, iv.add(t["P"].value, evp),
                iv.add(iv.add(t["R0"].value, iv.scale(k.b2, dk)), er))
        rem_rate = rem.dot(zdot)
        phir_rate = t["phi_r"].dot(zdot)
        wd = float(np.dot(np.abs(self._law), self._dist))
        w_rate = iv.add(rate, (np.full_like(V[0], -wd), np.full_like(V[0], wd)))
        top = iv.sub(iv.sub(w_rate, rem_rate), iv.mul(u, iv.scale(k.b2, phir_rate)))
        d_rate = iv.div_pos(iv.neg(top), iv.neg(den))
        return u, clip_slack, iv.magnitude(d_rate)

    def boxes(self, state) -> list[dict]:
        """Diagnostic (for the tests): the intervals the claims of one start state rest on, one
        dict per candidate (candidate c of ``evaluate(..., with_candidate=True)``).  Keys (lo,
        hi) pairs of arrays: ``eta_node`` (M+1), ``eta_box``, ``psi_box``, ``r_box``, ``v_box``,
        ``y_box``, ``y_node`` (M+1) and the arrays ``rudder_max``,
        ``rudder_rate_max`` (None without a hold) and ``slack`` (M), the validity slack of each
        box; step h = enclosure.step."""
        s = np.atleast_2d(np.asarray(state, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        stack = self._stacked_nominals(s)
        C = stack[0].shape[0]
        q = self._box_data(np.tile(s, (C, 1)), *stack)
        out = []
        for c in range(C):
            d = {}
            for name, val in q.items():
                if val is None:
                    d[name] = None
                elif isinstance(val, tuple):
                    d[name] = (val[0][c], val[1][c])
                else:
                    d[name] = val[c]
            out.append(d)
        return out

    def _score(self, s, nom, left, right, chord):
        q = self._box_data(s, nom, left, right, chord)
        return self._claims(s[:, 0], s[:, 0], q["d0"], q["slack"], q["ulo"], q["uhi"],
                            q["lat_node"], q["lat_box"])

    def _box_data(self, s, nom, left, right, chord):
        """Steps 2-5 on the boxes: every interval the claims use (dict; ``boxes``)."""
        m, k = self.strategy.model, self.k
        enc = self.enc
        n = 3
        dl = enc.delta[None]
        nlo, nhi = nom - dl[..., :n], nom + dl[..., :n]
        blo = np.minimum(left, right) - chord - dl[:, 1:]
        bhi = np.maximum(left, right) + chord + dl[:, 1:]
        psi0 = s[:, 2]
        vp0 = iv.add((s[:, 3], s[:, 3]), iv.scale(k.l, (s[:, 4], s[:, 4])))
        x30 = nom[:, 0, 2]
        eta0 = iv.sub(vp0, iv.scale(self._gamma, (x30, x30)))
        # xi3(0) and gamma are plain float: widen eta(0) by a relative 1e-12 (module header)
        eta0 = _widen_abs(eta0, 1e-12 * (iv.magnitude(vp0) + abs(self._gamma) * np.abs(x30))
                          + 1e-300)
        d0 = np.sqrt(s[:, 0] ** 2 + s[:, 1] ** 2 + m.k * psi0 ** 2)
        q, eta_n = self._internal(blo, bhi, eta0)
        P_ = (q["Plo"], q["Phi"])
        X3 = (blo[..., 2], bhi[..., 2])
        V = iv.add((q["Elo"], q["Ehi"]), iv.scale(self._gamma, X3))
        R = (q["Rlo"], q["Rhi"])
        W = (blo[..., 3], bhi[..., 3])
        rate = (blo[..., 4], bhi[..., 4]) if self._hold is not None else None
        with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
            umax, clip_slack, d_rate = self._law_quantities(P_, V, R, W, rate)
            v = iv.sub(V, iv.scale(k.l, R))
            slack = np.minimum.reduce([
                1.0 - iv.magnitude(P_) / self.heading_limit,
                1.0 - iv.magnitude(v) / m.sway_limit,
                q["rslack"], clip_slack,
                1.0 - umax / m.control_limit])
            if d_rate is not None:
                slack = np.minimum(slack, self._hold_slack(d_rate))
            slack = np.where(q["valid"] > 0, slack, -1.0)
            # the start must be in the operating box (the first-exit arguments start there)
            start_ok = ((np.abs(psi0) < self.heading_limit)
                        & (np.abs(s[:, 3]) < m.sway_limit)
                        & (np.abs(s[:, 4]) < m.yaw_rate_limit))
            slack = np.where(start_ok[:, None] & np.isfinite(slack), slack, -1.0)
            c, sn = iv.cos(P_), iv.sin(P_)
            ux = iv.sub(iv.scale(m.U, c), iv.mul(v, sn))
            yb = iv.sub((blo[..., 0], bhi[..., 0]), iv.scale(k.l, sn))
            lat_box = iv.magnitude(yb) ** 2 + m.k * iv.magnitude(P_) ** 2
            Vn = iv.add(eta_n, iv.scale(self._gamma, (nlo[..., 2], nhi[..., 2])))
            Pn = self._heading_of((nlo[..., 1], nhi[..., 1]), Vn)
            yn = iv.sub((nlo[..., 0], nhi[..., 0]), iv.scale(k.l, iv.sin(Pn)))
            lat_node = iv.magnitude(yn) ** 2 + m.k * iv.magnitude(Pn) ** 2
            lat_node = np.where(np.isfinite(lat_node), lat_node, np.inf)
            lat_box = np.where(np.isfinite(lat_box), lat_box, np.inf)
            ulo = np.where(np.isfinite(ux[0]), ux[0], -np.inf)
            uhi = np.where(np.isfinite(ux[1]), ux[1], np.inf)
        return dict(d0=d0, slack=slack, ulo=ulo, uhi=uhi, lat_node=lat_node, lat_box=lat_box,
                    eta_node=eta_n, eta_box=(q["Elo"], q["Ehi"]), psi_box=P_, r_box=R,
                    v_box=v, y_box=yb, y_node=yn, rudder_max=umax, rudder_rate_max=d_rate)


def _scale_arr(c: np.ndarray, a):
    """c * [a] for a positive array c, outward rounded."""
    lo, hi = c * a[0], c * a[1]
    return np.nextafter(lo, -np.inf), np.nextafter(hi, np.inf)
