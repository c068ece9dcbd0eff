"""Sound membership for the docking tube: exact linear envelopes plus interval enclosures.

Syntax:   enc = Enclosure.build(strategy, horizon, step); cert = Certifier(strategy, enc, psi_lim)
          inside, margin = cert.evaluate(states, taus, semantics)
Inputs:   states (N, n) in the ROV frame, taus (N,) time left (tau = -t >= 0), "at" or "by"
Outputs:  inside (N,) bool and margin (N,) metres: inside <=> margin > 0

Why the claim is sound (docs/reach.md has the long form):
1. Under the fixed law of strategy.py, wherever the rudder stays inside its limit the lateral
   chain is exactly linear, xi' = A xi + sum_j e_j w_j, with every channel an additive bounded
   input |w_j| <= b_j (disturbance.py: b_j sums the named terms current, mismatch and hold;
   the current enters (5.6), so channel 1, additively).  Its solution is xi(s) = e^{As} xi0 +
   sum_j int_0^s e^{A(s-q)} e_j w_j(q) dq, so for every admissible history each tracked
   projection D_i xi lies in  D_i e^{As} xi0 +/- sum_j b_j int_0^s |D_i e^{Aq} e_j| dq.
   This is the scalar bridge (2.49)-(2.50) of the projection: max-min and min-max are exact
   because the game is affine in w and the channels are independent (a box).  Each integral
   is bounded from above by a Riemann sum with a Lipschitz correction; it is non-decreasing
   in s.  With only the current (b = (by, 0, ..)) this is the single-channel bound e1 dy.
2. Between the nodes s_j = j h the nominal part is bounded by its chord plus h^2/8 sup|xi''|,
   with sup |xi''| <= |A^2| e^{|A| h} |xi(s_j)|.  So every state at any s in [s_j, s_j+1] is in
   an interval box B_j.
3. On each B_j interval arithmetic (hybridverify.intervals, rounded outward) bounds cos psi, r
   and the rudder the law asks for (psi = asin((xi1 - vcy)/U) at the box ends in float64).  If
   |delta| <= limit on B_0..B_{m-1}, the linear description of step 1 is valid up to s_m (the
   law never saturates), and the boxes enclose the true closed loop.
4. The along-track position obeys x' = U cos psi + ucx - u_rov + w_x, |w_x| <= b_x (the
   current's dx plus the mismatch term): with cos psi bounded on each B_j, x(s_j) lies in
   [xlo_j, xhi_j] (a scalar bridge with cos psi as an interval input).
5. Claims.  "at" (BRS_at, fixed time): the box at time tau lies in d <= rho.  "by" (BRS_by):
   either some node s_j <= tau has its box in d <= rho (union of fixed-time sets), or the vehicle
   must cross x = 0 before s_m <= tau (x0 <= 0 <= xlo_m) and every box B_i whose x-range holds
   0 has y^2 + k psi^2 <= rho^2: at the crossing instant d^2 = y^2 + k psi^2.
6. Zero-order hold (the spec's [hold]: period h <= the node step, dividing it and every
   transfer time).  The vehicle applies delta_k = law(z(t_k), s_k) on [t_k, t_k + h),
   t_k = k h from the policy's start.  Then:
   a. (5.8) reads r' = a r + c|r|r + b delta(t) + b (delta_k - delta(t)), delta(t) the law at
      the present state, so xi3' = v + U cos psi b (delta_k - delta(t)): the held law is the
      continuous one plus an input on channel 3 of size <= U |b| Delta, whenever
      |delta_k - delta(t)| <= Delta (Delta = the declared rudder_step).  That is the "hold"
      term of disturbance.py, and steps 1-5 hold for it as for any channel input.
   b. |delta_k - delta(t)| <= (t - t_k) sup |d delta/dt| over [t_k, t].  Along the loop,
      d delta/dt is a function of (psi, r, v, the rate form rho = w A xi) and of the channel
      inputs (Certifier._rudder_rate gives it; each input enters once).  The enclosure also
      tracks rho (its nominal from the exact derivative of the reference), so an interval
      bound D_j of |d delta/dt| holds on each box B_j, for every input within its bounds.
   c. [t_k, t] (t - t_k < h <= node step) lies in [s_{j-1}, s_{j+1}], so the state there is in
      B_{j-1} u B_j, and |delta_k - delta(t)| <= h max(D_{j-1}, D_j).  The certificate
      requires h max(D_{j-1}, D_j) <= Delta on B_0..B_{m-1} (one more validity slack, with
      the rudder and heading slacks of step 3).  The reference ends at a sample (s_f = i h),
      where the law jumps, so no hold interval straddles a jump.
   d. Induction in time: let t* be the first instant where the true loop leaves the boxes or
      the step exceeds Delta.  Before t* the hold input is within U |b| Delta, so steps 1-2
      put the state in the boxes up to and past t* (they are closed and the bound is
      continuous in time), and c bounds the step there with slack > 0: no such t* exists
      before s_m.  The sampled state z(t_k) is in a box too, so |delta_k| <= limit: the held
      rudder never saturates.  The claim of 5 then holds for the held law.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from hybridverify import intervals as iv
from hybridverify.reach.reference import RestToRest
from hybridverify.reach.disturbance import disturbance_terms
from hybridverify.reach.dynamics import wrap_heading
from hybridverify.reach.strategy import COS_PSI_CLIP, MAX_HEADING_LIMIT_DEG, ChainStrategy

_FINE = 20  # fine quadrature steps per node step
_CHUNK = 256  # states per vectorized block


@dataclass(frozen=True)
class Enclosure:
    """Precomputed envelope data: e^{A s_j}, the disturbance half-widths and the chord bound."""

    step: float
    E: np.ndarray           # (M+1, order, order)
    directions: np.ndarray  # (p, order): the unit vectors, then the law's linear form
    delta: np.ndarray       # (M+1, p) disturbance half-widths of each direction at the nodes
    beta: float             # chord-error factor (h^2/8) |A^2| e^{|A| h}

    @property
    def count(self) -> int:
        return self.E.shape[0] - 1

    @property
    def horizon(self) -> float:
        return self.count * self.step

    @staticmethod
    def build(strategy: ChainStrategy, horizon: float, step: float,
              chain_bound: np.ndarray | None = None, rate_direction: bool = False
              ) -> "Enclosure":
        """Envelope of the chain under |w_j| <= chain_bound[j] on every channel j (default:
        the strategy's named terms, disturbance.py); ``rate_direction`` also tracks the law's
        rate form w A (the hold check of step 6)."""
        A = strategy.A
        n = A.shape[0]
        rows = [np.eye(n), law_direction(strategy)[None]]
        if rate_direction:
            rows.append((law_direction(strategy) @ A)[None])
        D = np.vstack(rows)
        if chain_bound is None:
            chain_bound = disturbance_terms(strategy.model, n).chain_bound
        chain_bound = np.asarray(chain_bound, dtype=float)
        M = max(1, int(math.ceil(horizon / step - 1e-9)))
        eta = step / _FINE
        grid, sup_exp, E, beta = _exponentials(A, float(step), M)
        delta = np.zeros((M + 1, D.shape[0]))
        for j in range(n):
            if not chain_bound[j] > 0.0:
                continue
            part = _channel_envelope(np.ascontiguousarray(grid[:, :, j]), D, A, eta, sup_exp, float(chain_bound[j]))
            delta = part[::_FINE][: M + 1].copy() if not delta.any() else \
                delta + part[::_FINE][: M + 1]
        return Enclosure(step=float(step), E=E.copy(), directions=D, delta=delta, beta=beta)

    def to_dict(self) -> dict:
        return {"step": self.step, "E": self.E.tolist(), "directions": self.directions.tolist(),
                "delta": self.delta.tolist(), "beta": self.beta}

    @staticmethod
    def from_dict(d: dict) -> "Enclosure":
        return Enclosure(step=float(d["step"]), E=np.asarray(d["E"], dtype=float),
                         directions=np.asarray(d["directions"], dtype=float),
                         delta=np.asarray(d["delta"], dtype=float), beta=float(d["beta"]))


#: the current-independent part of Enclosure.build by (A's bytes and shape, node step, steps M):
#: the fine grid of e^{A q}, its sup norm, the node matrices e^{A j step} and beta (the chain
#: matrix A is that of the poles, not of the current; docs/simulation.md, "Per-process memos")
_EXPONENTIALS: dict[tuple, tuple[np.ndarray, float, np.ndarray, float]] = {}
EXPONENTIALS_KEPT = 8


def _exponentials(A: np.ndarray, step: float, M: int
                  ) -> tuple[np.ndarray, float, np.ndarray, float]:
    """(fine grid of e^{A k eta}, sup_q |e^{Aq}| over [0, M step], E[j] = e^{A j step}, beta)
    for eta = step / _FINE, computed once per process per exact (A, step, M); the arrays are
    read-only (shared between the tubes of one process)."""
    A = np.ascontiguousarray(A, dtype=float)
    key = (A.shape, A.tobytes(), step, M, _FINE)
    hit = _EXPONENTIALS.pop(key, None)
    if hit is None:
        n = A.shape[0]
        eta = step / _FINE
        Ee = expm(A * eta)
        Es = expm(A * step)
        # fine grid of e^{A q} (all columns: one per disturbance channel)
        grid = np.empty((M * _FINE + 1, n, n))
        mats = np.eye(n)
        normA = np.linalg.norm(A, 2)
        for kk in range(M * _FINE + 1):
            grid[kk] = mats
            mats = mats @ Ee
        # the largest spectral norm of the grid matrices: one stacked SVD (the same LAPACK
        # call per matrix as np.linalg.norm(mats, 2) one by one, so the same floats)
        sup_exp = float(np.linalg.svd(grid, compute_uv=False)[:, 0].max())
        sup_exp *= math.exp(normA * eta)          # sup over the continuum of |e^{Aq}|
        E = np.empty((M + 1, n, n))
        E[0] = np.eye(n)
        for j in range(1, M + 1):
            E[j] = E[j - 1] @ Es
        beta = step * step / 8.0 * float(np.linalg.norm(A @ A, 2)) * math.exp(normA * step)
        grid.flags.writeable = False
        E.flags.writeable = False
        hit = (grid, sup_exp, E, float(beta))
    _EXPONENTIALS[key] = hit
    while len(_EXPONENTIALS) > EXPONENTIALS_KEPT:
        del _EXPONENTIALS[next(iter(_EXPONENTIALS))]
    return hit


def _channel_envelope(cols: np.ndarray, D: np.ndarray, A: np.ndarray, eta: float,
                      sup_exp: float, bound: float) -> np.ndarray:
    """bound * (upper bound of int_0^s |D_i e^{Aq} e_j| dq) on the fine grid (step 1), for the
    columns cols[k] = e^{A k eta} e_j of one channel j."""
    g = np.abs(cols @ D.T)                    # |D_i e^{Aq} e_j| on the fine grid
    # per-direction Lipschitz constant of g_i: sup |D_i A e^{Aq} e_j|, from the grid values
    # plus eta/2 times a bound on the next derivative |D_i A^2| sup|e^{Aq}|
    dg = np.abs(cols @ (D @ A).T).max(axis=0)
    lip = dg + 0.5 * eta * np.linalg.norm(D @ A @ A, axis=1) * sup_exp
    # an L-Lipschitz function on [a, a + eta] is at most (|g(a)| + |g(a+eta)|)/2 + L eta/2
    upper = 0.5 * (g[:-1] + g[1:]) + 0.5 * lip[None] * eta
    return np.vstack([np.zeros((1, D.shape[0])), np.cumsum(upper * eta, axis=0)]) * bound


def law_direction(strategy: ChainStrategy) -> np.ndarray:
    """The linear form w of the law: b delta = w / (U cos psi) + tan(psi) r^2 - c |r| r with
    w = -(k1 xi1 + k2 xi2 + (k3 + a) xi3) ("lauv-yaw"), or r = w / (U cos psi) with w = -K xi
    ("kinematic").  Its own support function keeps the rudder bound tight."""
    w = -np.asarray(strategy.gains, dtype=float)
    if strategy.order == 3:
        w[2] -= strategy.law_shift
    return w


def model_bound_lateral(strategy: ChainStrategy) -> float:
    """Bound on |dy| over the adversarial set (box half-width, or disk radius)."""
    m = strategy.model
    return float(m.bound[0] if m.ball else m.bound[1])


def model_bound_along(strategy: ChainStrategy) -> float:
    """Bound on |w_x|, the along-track channel: the current's dx plus the other named terms
    (disturbance.py)."""
    return disturbance_terms(strategy.model, strategy.order).along_bound


class Certifier:
    """Evaluates the claims of the module docstring for many states at once (vectorized).

    Candidates: the plain feedback law (reference xi_ref = 0, error e0 = xi0) and, for each
    transfer time sf in ``transfer_steps`` (in node steps), the rest-to-rest reference of
    reference.py tracked by the same feedback (e0 = 0).  A state is inside when any candidate
    certifies it; the union over strategies is sound, and ``evaluate`` says which one did.
    """

    _chunk = _CHUNK   # states per block of node_scores

    def __init__(self, strategy: ChainStrategy, enclosure: Enclosure, heading_limit: float,
                 transfer_steps: tuple[int, ...] = ()):
        self.strategy = strategy
        self.enc = enclosure
        self.heading_limit = float(heading_limit)
        if not math.cos(self.heading_limit) >= COS_PSI_CLIP:
            # the spec rejects this first (reach_spec.py); a direct caller gets the same rule
            raise ValueError(f"heading limit {math.degrees(self.heading_limit):g} deg is beyond "
                             f"{MAX_HEADING_LIMIT_DEG:.4f} deg, where the law clips cos psi")
        self._sin_lim = math.sin(self.heading_limit)
        m = strategy.model
        # step 6: the zero-order hold, checked on the boxes against the declared rudder step
        self._hold = m.hold_period if m.hold_period else None
        self._chain_bound = disturbance_terms(m, strategy.order).chain_bound
        if self._hold is not None:
            if strategy.order != 3:
                raise ValueError("the zero-order hold check is for the lauv-yaw model only")
            if enclosure.directions.shape[0] != strategy.order + 2:
                raise ValueError("a held law needs the enclosure's rate direction "
                                 "(Enclosure.build(..., rate_direction=True))")
            if self._hold > enclosure.step * (1 + 1e-12):
                raise ValueError("the hold period must not exceed the node step")
            self._law_abs = np.abs(law_direction(strategy))
        self._gains = np.asarray(strategy.gains)
        self._Et = np.ascontiguousarray(np.transpose(enclosure.E, (0, 2, 1)))
        self._dir_norms = np.linalg.norm(enclosure.directions, axis=1)
        n = strategy.order
        M, h = enclosure.count, enclosure.step
        self.transfer_steps = tuple(int(k) for k in transfer_steps if 1 <= int(k))
        self._a_eff = strategy.law_shift if n == 3 else 0.0
        nodes = np.arange(M + 1) * h
        C = len(self.transfer_steps)
        self._nref = C
        # the along-track reach of step 4 over the whole horizon, for surely_outside: every
        # term h (U cos + ucx - u_rov + b_x) of the upper bound xhi is at most h V (the cosine
        # bound is at most 1 + 4 ulps, intervals.cos_within_pi)
        V = m.U * (1.0 + 1e-12) + (m.nominal[0] - m.u_rov) + model_bound_along(strategy)
        self._x_reach = M * h * max(V, 0.0)
        if C:
            Rs = [RestToRest(n, kf * h) for kf in self.transfer_steps]
            Q = Rs[0].degree + 1
            # T[c, j, q, i]: d^q/ds^q s^i at node j;  G[c]: high coefficients from low ones
            self._T = np.stack([np.stack([R.derivative_matrix(nodes, q) for q in range(Q)],
                                         axis=1) for R in Rs])
            self._G = np.stack([R._high_from_low for R in Rs])
            self._fact_low = np.array([math.factorial(i) for i in range(n)], dtype=float)
            kf = np.array(self.transfer_steps)[:, None]
            self._poly_int = (np.arange(M)[None] + 1) <= kf         # (C, M)
            self._poly_node = np.arange(M + 1)[None] <= kf          # (C, M+1)
            fact = np.array([h ** m / math.factorial(m) for m in range(Q)])
            # Taylor weights: sup_[s_j, s_j+h] |f''| <= sum_m h^m/m! |f^(2+m)(s_j)|
            self._taylor = [fact[: Q - i - 2] for i in range(n)]
            # w^(2+m) = y^(n+2+m) - a y^(n+1+m): a linear map of the derivative vector
            a = self._a_eff
            Lw = np.zeros((Q, Q - n - 1))
            for mm in range(Q - n - 1):
                if n + 2 + mm < Q:
                    Lw[n + 2 + mm, mm] = 1.0
                Lw[n + 1 + mm, mm] = -a
            self._Lw = Lw
            self._taylor_w = fact[: Q - n - 1]
            # the rate form w' = y^(n+1) - a y^(n): (w')^(2+m) likewise, one order up
            Lr = np.zeros((Q, max(Q - n - 2, 0)))
            for mm in range(Q - n - 2):
                if n + 3 + mm < Q:
                    Lr[n + 3 + mm, mm] = 1.0
                Lr[n + 2 + mm, mm] = -a
            self._Lr = Lr
            self._taylor_r = fact[: max(Q - n - 2, 0)]
            self._Q = Q

    @property
    def candidate_names(self) -> tuple[str, ...]:
        h = self.enc.step
        return ("feedback",) + tuple(f"transfer {k * h:g} s" for k in self.transfer_steps)

    # -- nominal motions of the candidates -----------------------------------------------------
    def _nominal_feedback(self, xi0: np.ndarray):
        enc = self.enc
        nom = xi0 @ self._Et                                         # (M+1, N, n)
        nom = np.ascontiguousarray(nom.transpose(1, 0, 2))            # (N, M+1, n)
        dirs = enc.directions
        proj = nom @ dirs.T                                          # (N, M+1, p)
        nrm = np.sqrt(np.einsum("nja,nja->nj", nom[:, :-1], nom[:, :-1]))
        chord = (enc.beta * nrm)[..., None] * self._dir_norms
        return nom, proj[:, :-1], proj[:, 1:], chord

    def _nominal_references(self, xi0: np.ndarray, only: int | None = None):
        """All rest-to-rest candidates at once: arrays with C*N rows (candidate-major); with
        ``only``, that one (0-based among the references) alone, the same floats as its rows
        of the batch (the contractions are the same loops per row)."""
        n, h, a = self.strategy.order, self.enc.step, self._a_eff
        N = xi0.shape[0]
        C, M = self._nref, self.enc.count
        pick = slice(None) if only is None else slice(only, only + 1)
        G, T = self._G[pick], self._T[pick]
        poly_int, poly_node = self._poly_int[pick], self._poly_node[pick]
        if only is not None:
            C = 1
        low = xi0 / self._fact_low                                   # (N, n)
        high = np.einsum("cki,ni->cnk", G, low)                      # (C, N, n)
        coef = np.concatenate([np.broadcast_to(low, (C, N, n)), high], axis=2)
        D = np.einsum("cjqi,cni->cnjq", T, coef)                     # (C, N, M+1, Q)
        w = D[..., n] - a * D[..., n - 1]
        cols = [D[..., :n], w[..., None]]
        if self._hold is not None:
            cols.append((D[..., n + 1] - a * D[..., n])[..., None])   # w', the rate form
        vals = np.concatenate(cols, axis=3)                          # (C, N, M+1, p)
        mi = poly_int[:, None, :, None]
        left = np.where(mi, vals[:, :, :-1], 0.0)
        right = np.where(mi, vals[:, :, 1:], 0.0)
        Dl = np.abs(D[:, :, :-1])
        sup2 = [Dl[..., i + 2:] @ self._taylor[i] for i in range(n)]
        sup2.append(np.abs(D[:, :, :-1] @ self._Lw) @ self._taylor_w)
        if self._hold is not None:
            sup2.append(np.abs(D[:, :, :-1] @ self._Lr) @ self._taylor_r)
        chord = (h * h / 8.0) * np.stack(sup2, axis=3) * mi
        nom = np.where(poly_node[:, None, :, None], D[..., :n], 0.0)
        p = vals.shape[3]
        return (nom.reshape(C * N, M + 1, n), left.reshape(C * N, M, p),
                right.reshape(C * N, M, p), chord.reshape(C * N, M, p))

    # -- interval evaluation of the law on boxes ---------------------------------------------
    def _heading(self, lo: np.ndarray, hi: np.ndarray):
        """sin psi = (xi1 - vcy) / U and psi = asin(sin psi) at the ends of a box of xi1 (plain
        float64, as the envelope of steps 1-2; docs/reach.md)."""
        m = self.strategy.model
        sn = ((lo - m.nominal[1]) / m.U, (hi - m.nominal[1]) / m.U)
        lo_, hi_ = (np.minimum(np.maximum(x, -1.0), 1.0) for x in sn)   # np.clip, but faster
        return sn, (np.arcsin(lo_), np.arcsin(hi_))

    def _box_quantities(self, lo: np.ndarray, hi: np.ndarray):
        """psi interval, cos interval, slack (validity) on boxes (..., p), evaluated with the
        outward-rounded interval arithmetic of :mod:`hybridverify.intervals`."""
        m = self.strategy.model
        U = m.U
        sn, (plo, phi) = self._heading(lo[..., 1], hi[..., 1])
        psi_slack = 1.0 - iv.magnitude(sn) / self._sin_lim
        clo, chi = iv.cos_within_pi((plo, phi))
        # the law's own clip (strategy.COS_PSI_CLIP): on a valid box (psi slack > 0) cos psi >=
        # cos(heading limit) >= the clip, so the clip never acts there, in the law or here
        cs = (np.maximum(clo, COS_PSI_CLIP), chi)
        # w: the law's linear form, bounded by its own support function (tight)
        n = self.strategy.order
        w = (lo[..., n], hi[..., n])
        Ucs = iv.scale(U, cs)
        if self.strategy.order == 3:
            # b delta = w / (U cos psi) + tan(psi) r^2 - c |r| r,  r = xi3 / (U cos psi)
            r = iv.div_pos((lo[..., 2], hi[..., 2]), Ucs)
            t = iv.mul(iv.div_pos(sn, cs), iv.square(r))
            q = iv.scale(-m.c, iv.signed_square(r))
            f = iv.div_pos(w, Ucs)
            u = iv.div_const(iv.add(iv.add(f, t), q), m.b)
        else:
            u = iv.div_pos(w, Ucs)
        u_slack = 1.0 - iv.magnitude(u) / m.control_limit
        slack = np.minimum(psi_slack, u_slack)
        if self._hold is not None:
            rate = self._rudder_rate(lo, hi, sn, cs, Ucs, r, w)   # noqa: F821 (order 3)
            slack = np.minimum(slack, self._hold_slack(rate))
        slack = np.where(np.isfinite(slack), slack, -1.0)
        return plo, phi, cs[0], cs[1], slack

    def _rudder_rate(self, lo, hi, sn, cs, Ucs, r, w) -> np.ndarray:
        """sup |d delta/dt| on each box (step 6), outward-rounded intervals.

        With psi' = r, the channel inputs w_j (|w_j| <= b_j), v = w + a xi3 (the law's input),
        R = (v + U sin psi r^2) / (U cos psi) (the commanded r'), xi3' = v + w3,
        r' = (xi3' + U sin psi r^2) / (U cos psi) = R + w3 / (U cos psi), and
        v' = w' + a xi3' = rho + a v + D_w1 w1 + D_w2 w2 - k3 w3 (rho: the rate form w A xi,
        tracked by the enclosure; D_w3 = -(k3 + a) cancels a w3):
            b delta = R - a r - c |r| r,   b delta' = R' - (a + 2 c |r|) r',
            R' = v' / (U cos psi) + r^3 + 2 tan psi r r' + R tan psi r,
        so, with a v / (U cos psi) - a R = -a tan psi r^2 and g = 2 tan psi r - a - 2 c |r|,
            b delta' = rho / (U cos psi) + r^3 + R tan psi r + (2 tan psi r - 2 c |r|) R
                       - a tan psi r^2 + (D_w1 w1 + D_w2 w2 + (g - k3) w3) / (U cos psi).
        Each w_j and the large a v enter once (no dependency loss)."""
        m = self.strategy.model
        U, a, c = m.U, m.a, m.c
        W = self._chain_bound
        k3 = float(self.strategy.gains[2])
        Dw = law_direction(self.strategy)
        xi3 = (lo[..., 2], hi[..., 2])
        rate = (lo[..., -1], hi[..., -1])
        v = iv.add(w, iv.scale(a, xi3))
        tn = iv.div_pos(sn, cs)
        r2 = iv.square(r)
        R = iv.div_pos(iv.add(v, iv.scale(U, iv.mul(sn, r2))), Ucs)
        tr = iv.mul(tn, r)
        g = iv.add(iv.scale(2.0, tr), iv.add(iv.scale(-2.0 * c, iv.absolute(r)),
                                             (np.full_like(v[0], -a), np.full_like(v[1], -a))))
        g0 = iv.add(iv.scale(2.0, tr), iv.scale(-2.0 * c, iv.absolute(r)))
        nominal = iv.add(iv.add(iv.div_pos(rate, Ucs), iv.mul(r2, r)),
                         iv.add(iv.add(iv.mul(R, tr), iv.mul(g0, R)),
                                iv.scale(-a, iv.mul(tn, r2))))
        coef3 = iv.magnitude(iv.sub(g, (np.full_like(v[0], k3), np.full_like(v[1], k3))))
        dist = abs(Dw[0]) * W[0] + abs(Dw[1]) * W[1] + coef3 * W[2]
        dist = iv.div_pos((-dist, dist), Ucs)
        return iv.magnitude(iv.add(nominal, dist)) / abs(m.b)

    def _hold_slack(self, rate: np.ndarray) -> np.ndarray:
        """1 - h max(rate_{j-1}, rate_j) / step: a sample interval [t_k, t_k + h] (h <= the
        node step) lies in B_{j-1} u B_j (step 6)."""
        prev = np.concatenate([rate[..., :1], rate[..., :-1]], axis=-1)
        change = self._hold * np.maximum(prev, rate)
        return 1.0 - change / self.strategy.model.hold_rudder_step

    # -- main entry ----------------------------------------------------------------------------
    def node_scores(self, states: np.ndarray):
        """Per-node scores of every candidate strategy, best over the candidates.

        Returns (by, at, at_box, best): by[n, j] is the margin of BRS_by with time budget s_j
        (non-decreasing in j), at[n, j] the margin of BRS_at at exactly s_j, at_box[n, j] the
        margin of BRS_at anywhere inside (s_j, s_j+1), best the candidates behind the three.
        """
        s = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        N = s.shape[0]
        chunk = self._chunk
        if N > chunk:   # bounded working set: the arrays are (candidates * N, nodes, p)
            parts = [self.node_scores(s[i:i + chunk]) for i in range(0, N, chunk)]
            cat = [np.concatenate([p[k] for p in parts], axis=0) for k in range(3)]
            best = tuple(np.concatenate([p[3][k] for p in parts], axis=0) for k in range(3))
            return (*cat, best)
        xi0 = self.strategy.xi(s)
        parts = [self._nominal_feedback(xi0)]
        if self._nref:
            parts.append(self._nominal_references(xi0))
        C = 1 + self._nref
        stack = [np.concatenate([p[i] for p in parts], axis=0) for i in range(4)]
        by, at, atb = self._score(np.tile(s, (C, 1)), *stack)
        M1 = by.shape[1]
        by = by.reshape(C, N, M1)
        at = at.reshape(C, N, M1)
        atb = atb.reshape(C, N, M1 - 1)
        return (by.max(axis=0), at.max(axis=0), atb.max(axis=0),
                (by.argmax(axis=0), at.argmax(axis=0), atb.argmax(axis=0)))

    def _stacked_nominals(self, states: np.ndarray):
        """(nom, left, right, chord) of every candidate (candidate-major rows)."""
        xi0 = self.strategy.xi(states)
        parts = [self._nominal_feedback(xi0)]
        if self._nref:
            parts.append(self._nominal_references(xi0))
        return [np.concatenate([p[i] for p in parts], axis=0) for i in range(4)]

    def cell_node_scores(self, cells: np.ndarray):
        """``node_scores`` for whole cells: rows (x0, x1, y0, y1, psi, r) (r ignored by the
        kinematic model), each the set of states [x0, x1] x [y0, y1] at heading psi and yaw
        rate r.  Every score is a lower bound of the margin of every state of the cell.

        Why (docs/reach.md, "Why inside is sound"; docs/certificates.md, "Cells"): xi0 is
        affine in y alone at fixed (psi, r), so every candidate's nominal projections are
        affine in y (extremes at y0 and y1) and its chord bound is convex in y (a norm, or a
        sum of |affine|): the hull of the two end boxes, widened by the larger chord bound,
        holds the boxes of every y between.  On these hull boxes the law's validity (rudder,
        heading, and with a hold the rudder step) is checked by the same outward-rounded
        interval evaluation as for points (hybridverify.intervals); the along-track bounds
        start from x0 (lower) and x1 (upper), the crossing needs x1 <= 0, and the distance
        at the start is bounded at the farthest corner."""
        c = np.atleast_2d(np.asarray(cells, dtype=float))
        if c.shape[1] != 6:
            raise ValueError("cells are rows (x0, x1, y0, y1, psi, r)")
        if not (np.all(c[:, 1] >= c[:, 0]) and np.all(c[:, 3] >= c[:, 2])):
            raise ValueError("a cell needs x0 <= x1 and y0 <= y1")
        N = c.shape[0]
        if N > _CHUNK:
            parts = [self.cell_node_scores(c[i:i + _CHUNK]) for i in range(0, N, _CHUNK)]
            cat = [np.concatenate([p[k] for p in parts], axis=0) for k in range(3)]
            best = tuple(np.concatenate([p[3][k] for p in parts], axis=0) for k in range(3))
            return (*cat, best)
        psi = wrap_heading(c[:, 4])
        n_state = 4 if self.strategy.order == 3 else 3

        def ends(y):
            cols = [c[:, 0], y, psi] + ([c[:, 5]] if n_state == 4 else [])
            return np.stack(cols, axis=1)

        na, la, ra, ca = self._stacked_nominals(ends(c[:, 2]))
        nb, lb, rb, cb = self._stacked_nominals(ends(c[:, 3]))
        C = 1 + self._nref
        n = na.shape[2]
        dl = self.enc.delta[None]
        nlo = np.minimum(na, nb) - dl[..., :n]
        nhi = np.maximum(na, nb) + dl[..., :n]
        chord = np.maximum(ca, cb)
        blo = np.minimum(np.minimum(la, ra), np.minimum(lb, rb)) - chord - dl[:, 1:]
        bhi = np.maximum(np.maximum(la, ra), np.maximum(lb, rb)) + chord + dl[:, 1:]
        k = self.strategy.model.k
        x2 = np.maximum(c[:, 0] ** 2, c[:, 1] ** 2)
        y2 = np.maximum(c[:, 2] ** 2, c[:, 3] ** 2)
        d0 = np.sqrt(x2 + y2 + k * psi ** 2)
        # the farthest corner, rounded up: the start score must not exceed any corner's
        d0 = np.nextafter(d0, np.inf)
        tile = lambda v: np.tile(v, C)   # noqa: E731 (candidate-major rows)
        by, at, atb = self._score_boxes(tile(c[:, 0]), tile(c[:, 1]), tile(psi), tile(d0),
                                        nlo, nhi, blo, bhi)
        M1 = by.shape[1]
        by, at, atb = by.reshape(C, N, M1), at.reshape(C, N, M1), atb.reshape(C, N, M1 - 1)
        return (by.max(axis=0), at.max(axis=0), atb.max(axis=0),
                (by.argmax(axis=0), at.argmax(axis=0), atb.argmax(axis=0)))

    def evaluate_cells(self, cells: np.ndarray, taus: np.ndarray, semantics: str):
        """(margin, candidate) (N,) of cells (rows (x0, x1, y0, y1, psi, r), see
        ``cell_node_scores``) with time left taus: margin is a lower bound of the certified
        margin of every state of the cell, under that one candidate."""
        scores = self.cell_node_scores(cells)
        taus = np.broadcast_to(np.asarray(taus, dtype=float), (scores[0].shape[0],))
        return self.select(scores, taus, semantics)

    def evaluate(self, states: np.ndarray, taus: np.ndarray, semantics: str,
                 with_candidate: bool = False):
        """(inside, margin[, candidate index]) for states (N, n) and time left taus (N,).

        Budgets beyond the enclosure horizon: "by" uses the whole horizon (BRS_by only grows
        with the budget), "at" is not claimed (margin -rho).  Negative budgets: not inside.
        """
        scores = self.node_scores(states)
        taus = np.broadcast_to(np.asarray(taus, dtype=float), (scores[0].shape[0],))
        margin, cand = self.select(scores, taus, semantics)
        if with_candidate:
            return margin > 0, margin, cand
        return margin > 0, margin

    def surely_outside(self, states: np.ndarray) -> np.ndarray:
        """(N,) True for states that no candidate certifies, under either semantics and any
        time left: the upper bound of step 4 keeps x below -rho at every node and box.

        Why (the same floats as :meth:`evaluate` decide it): x0 + x_reach < -rho - 1e-6 (the
        slack covers the rounding of the cumulative sums, some 1e-14 m) makes every node's
        and box's |x| bound exceed rho, so every ``at`` and ``at_box`` score is negative (or
        NaN, which ``by`` turns into -rho), the start score rho - d0 too (d0 >= |x0|), and
        no lower bound xlo reaches 0, so no crossing is certified: every margin is < 0."""
        s = np.atleast_2d(np.asarray(states, dtype=float))
        return s[:, 0] + self._x_reach + 1e-6 < -self.strategy.model.rho

    def decide(self, state: np.ndarray, tau: float, semantics: str, first: int | None = None,
               use_kernel: bool = True) -> tuple[bool, int | None]:
        """(inside, the candidate that certifies it) for one state: exactly the decision
        ``margin > 0`` of :meth:`evaluate`, made with less work.

        :meth:`surely_outside` first; then, given ``first`` (the candidate that certified the
        previous sample of a run, usually this one's too), that candidate alone and then the
        others, else all of them at once.  Every step
        computes the same floats as :meth:`node_scores`: the nominal motions of all the
        candidates at once, then the scores (elementwise, and row-wise along the nodes) of a
        subset of their rows, which are the rows the batch would have.  The scores are
        computed by the compiled kernel when there is one (``use_kernel``; the same floats,
        reach/decide_kernel.py), else by :meth:`_score` and :meth:`select`."""
        if math.isnan(tau):
            raise ValueError("the time left must be a number, got NaN")
        s = np.atleast_2d(np.asarray(state, dtype=float)).copy()
        if not abs(s[0, 2]) <= math.pi:             # wrap_heading keeps [-pi, pi] as it is
            s[:, 2] = wrap_heading(s[:, 2])
        if s[0, 0] + self._x_reach + 1e-6 < -self.strategy.model.rho:   # surely_outside
            return False, None
        C = 1 + self._nref
        taus = np.array([float(tau)])
        kernel = self._decide_kernel() if use_kernel else None
        if kernel is not None:   # the same floats, compiled (reach/decide_kernel.py)
            return self._decide_compiled(kernel, s, float(tau), semantics, first)
        stack: list[np.ndarray] | None = None
        groups = ([list(range(C))] if first is None or not 0 <= first < C
                  else [[first], [c for c in range(C) if c != first]])
        for group in groups:
            if not group:
                continue
            if len(group) == 1 and stack is None:     # the first candidate's rows alone
                xi0 = self.strategy.xi(s)
                rows_of = (self._nominal_feedback(xi0) if group[0] == 0 else
                           self._nominal_references(xi0, only=group[0] - 1))
            else:
                stack = self._stacked_nominals(s) if stack is None else stack
                rows = np.array(group)
                rows_of = [a[rows] for a in stack]
            by, at, atb = self._score(np.repeat(s, len(group), axis=0), *rows_of)
            for k, c in enumerate(group):
                one = (by[k:k + 1], at[k:k + 1], atb[k:k + 1])
                margin, _ = self.select((*one, tuple(np.zeros(v.shape, int) for v in one)),
                                        taus, semantics)
                if margin[0] > 0:
                    return True, c
        return False, None

    def _decide_compiled(self, kernel, s: np.ndarray, tau: float, semantics: str,
                         first: int | None) -> tuple[bool, int | None]:
        """:meth:`decide` after its pre-test, the scores by the kernel: the same groups of
        candidates, each candidate's rows the floats of its rows in
        :meth:`_stacked_nominals` (the feedback's, then the references' batch, or one
        reference alone: the same floats, ``_nominal_references(only=...)``)."""
        C = 1 + self._nref
        xi0 = self.strategy.xi(s)
        if first is not None and 0 <= first < C:
            alone = (self._nominal_feedback(xi0) if first == 0 else
                     self._nominal_references(xi0, only=first - 1))
            if kernel.margins(s[0], [alone], tau, semantics)[0] > 0:
                return True, first
            others = [c for c in range(C) if c != first]
        else:
            first, others = None, list(range(C))
        if not others:
            return False, None
        parts = []
        if first != 0:
            parts.append(self._nominal_feedback(xi0))
        keep = [c - 1 for c in others if c > 0]      # the references among the others
        if keep:
            refs = self._nominal_references(xi0)
            if len(keep) < self._nref:
                rows = np.array(keep, dtype=int)
                refs = [a[rows] for a in refs]
            parts.append(refs)
        margins = kernel.margins(s[0], parts, tau, semantics)
        for k, c in enumerate(others):
            if margins[k] > 0:
                return True, c
        return False, None

    def _decide_kernel(self):
        """The compiled scores of :meth:`decide` (None: the numpy path), made once."""
        if not hasattr(self, "_kernel"):
            from hybridverify.reach.decide_kernel import decide_kernel
            self._kernel = decide_kernel(self)
        return self._kernel

    def __getstate__(self) -> dict:
        """Pickled (or deep-copied) without the kernel (ctypes handles): made again on use."""
        state = self.__dict__.copy()
        state.pop("_kernel", None)
        return state

    def select(self, scores, taus: np.ndarray, semantics: str):
        """Margins (N,) and candidates (N,) for budgets taus (N,) from ``node_scores``."""
        by, at, atb, (best_by, best_at, best_atb) = scores
        N, M1 = by.shape
        M, h, rho = M1 - 1, self.enc.step, self.strategy.model.rho
        rows = np.arange(N)
        if semantics == "by":
            j = np.clip(np.floor(np.minimum(taus, M * h) / h + 1e-9).astype(int), 0, M)
            margin = by[rows, j]
            cand = best_by[rows, j]
        else:
            q = taus / h
            on_node = np.abs(q - np.round(q)) < 1e-9
            jn = np.clip(np.round(q).astype(int), 0, M)
            jb = np.clip(np.floor(q + 1e-9).astype(int), 0, M - 1)
            margin = np.where(on_node, at[rows, jn], atb[rows, jb])
            margin = np.where(taus > M * h + 1e-9, -rho, margin)
            cand = np.where(on_node, best_at[rows, jn], best_atb[rows, jb])
        margin = np.where(taus < 0, -rho, margin)
        return margin, cand

    def _score(self, s, nom, left, right, chord):
        m = self.strategy.model
        enc = self.enc
        k = m.k
        d0 = np.sqrt(s[:, 0] ** 2 + s[:, 1] ** 2 + k * s[:, 2] ** 2)
        n = nom.shape[2]
        dl = enc.delta[None]                                         # (1, M+1, p)
        # node boxes (state components only)
        nlo, nhi = nom - dl[..., :n], nom + dl[..., :n]
        # interval boxes: chord +/- h^2/8 sup|(l.xi)''| +/- disturbance half-width at s_j+1
        blo = np.minimum(left, right) - chord - dl[:, 1:]
        bhi = np.maximum(left, right) + chord + dl[:, 1:]
        return self._score_boxes(s[:, 0], s[:, 0], s[:, 2], d0, nlo, nhi, blo, bhi)

    def _score_boxes(self, x0lo, x0hi, psi0, d0, nlo, nhi, blo, bhi):
        """Steps 3-5 on the node boxes (nlo, nhi) and interval boxes (blo, bhi) of starts with
        x in [x0lo, x0hi], heading psi0 and distance d0 (an upper bound) from the target."""
        m = self.strategy.model
        k = m.k
        plo, phi, clo, chi, slack = self._box_quantities(blo, bhi)   # (N, M)
        start_ok = np.abs(psi0) < self.heading_limit
        slack = np.where(start_ok[:, None], slack, -1.0)
        _, npsi = self._heading(nlo[..., 1], nhi[..., 1])
        lat_node = (iv.magnitude((nlo[..., 0], nhi[..., 0])) ** 2
                    + k * iv.magnitude(npsi) ** 2)
        lat_box = iv.magnitude((blo[..., 0], bhi[..., 0])) ** 2 + k * iv.magnitude((plo, phi)) ** 2
        return self._claims(x0lo, x0hi, d0, slack, m.U * clo, m.U * chi, lat_node, lat_box)

    def _claims(self, x0lo, x0hi, d0, slack, ulo, uhi, lat_node, lat_box):
        """Steps 4-5, shared by the model kinds: from the validity slack of the boxes
        (N, M), the bounds [ulo, uhi] (N, M) of the along-track speed through the water on
        each box (U cos psi, or U cos psi - v sin psi for "lauv-sway"), and upper bounds of
        y^2 + k psi^2 at the nodes (N, M+1) and on the boxes (N, M), the scores by, at,
        at_box of starts with x in [x0lo, x0hi] and distance <= d0 from the target."""
        m = self.strategy.model
        enc = self.enc
        h, M = enc.step, enc.count
        rho = m.rho
        N = x0lo.shape[0]
        prefix = np.minimum.accumulate(slack, axis=1)                # slack of B_0..B_j
        prefix_nodes = np.concatenate([np.ones((N, 1)), prefix], axis=1)  # node j: B_0..B_j-1
        # along-track bounds at the nodes (4)
        bx = model_bound_along(self.strategy)
        base = m.nominal[0] - m.u_rov
        xlo = x0lo[:, None] + np.concatenate(
            [np.zeros((N, 1)), np.cumsum(h * (ulo + base - bx), axis=1)], axis=1)
        xhi = x0hi[:, None] + np.concatenate(
            [np.zeros((N, 1)), np.cumsum(h * (uhi + base + bx), axis=1)], axis=1)
        x2_node = iv.magnitude((xlo, xhi)) ** 2
        xr_lo = np.minimum(xlo[:, :-1], xlo[:, 1:])
        xr_hi = np.maximum(xhi[:, :-1], xhi[:, 1:])
        x2_box = iv.magnitude((xr_lo, xr_hi)) ** 2
        # BRS_at: the box at the time in d <= rho, law valid up to then
        at = np.minimum(rho - np.sqrt(x2_node + lat_node), rho * prefix_nodes)
        at[:, 0] = rho - d0
        at_box = np.minimum(rho - np.sqrt(x2_box + lat_box), rho * prefix)
        # BRS_by: union of the fixed-time sets up to the budget ...
        by = np.maximum.accumulate(at, axis=1)
        # ... or a certified crossing of x = 0 before s_m (budgets s_j >= s_m)
        crossed = xlo >= 0.0
        has = crossed.any(axis=1) & (x0hi <= 0.0)
        mcross = np.where(has, np.argmax(crossed, axis=1), M + 1)
        ok = has & (mcross >= 1)
        if ok.any():
            rows = np.arange(N)
            cand = (np.arange(M)[None] < mcross[:, None]) & (xr_lo <= 0.0) & (xr_hi >= 0.0)
            dcross = np.where(cand, lat_box, -np.inf).max(axis=1)
            dcross = np.where(np.isfinite(dcross), dcross, np.inf)
            pslack = prefix[rows, np.clip(mcross - 1, 0, M - 1)]
            sc = np.where(ok, np.minimum(rho - np.sqrt(dcross), rho * pslack), -np.inf)
            after = np.arange(M + 1)[None] >= mcross[:, None]
            by = np.where(after, np.maximum(by, sc[:, None]), by)
        by = np.where(np.isfinite(by), by, -rho)
        return by, at, at_box
