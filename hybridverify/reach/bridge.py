"""Scalar and norm u-stable bridges from ODEs (2.47)-(2.51), section 2.3.2.4.

Syntax:   game = AffineScalarGame(f0, g, h, P, Q)       x' = f0(t,x) + g(t,x).u + h(t,x).v
          game = ScalarGame(f, P, Q)                    x' = f(t,x,u,v), CasADi-expressible f
          br = scalar_bridge(game, l1, l2, theta, t0); br.tau_star; br.contains(t, x)
          nb = norm_bridge(f0, G, H, P, Q, rho, theta, t0) for a ball target |x - c| <= rho
Method:   f1(t,x) = max_u min_v f (2.47),  f2(t,x) = min_u max_v f (2.48);
          w1' = f1(t, w1), w1(theta) = l1 (2.49);  w2' = f2(t, w2), w2(theta) = l2 (2.50),
          integrated backward with scipy (solve_ivp, dense output).  The bridge (2.51) is
          W0 = {(t, x): t in [tau*, theta], w1(t) <= x <= w2(t)}, where tau* is the time at which
          w1 and w2 meet going backward (the bridge "closes"; None if it stays open to t0).
Exactness: for the affine game the max-min and min-max are exact (support functions of P, Q).
          For a general f they come from CasADi/IPOPT solves (an exchange method for the
          max-min); those are local optima, so such a bridge is evidence, not a certificate.
Norm:     the MIMO extension through the norm: R(t) with {|x - c| <= R(t)} u-stable,
          R' = sup_{|e| = R} [e^.f0 - support_P(-G^T e^) + support_Q(H^T e^)], e^ = e/|e|,
          R(theta) = rho.  The sup over the sphere is exact when the caller supplies it
          (``hamiltonian``); otherwise it is sampled on directions (evidence).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import casadi as ca
import numpy as np
from scipy.integrate import solve_ivp

from hybridverify.errors import InputError
from hybridverify.reach.sets import Ball, Box

SetLike = Box | Ball


@dataclass(frozen=True)
class AffineScalarGame:
    """x' = f0(t, x) + g(t, x).u + h(t, x).v with u in P, v in Q: exact f1, f2."""

    f0: Callable[[float, float], float]
    g: Callable[[float, float], Sequence[float] | float]
    h: Callable[[float, float], Sequence[float] | float]
    P: SetLike
    Q: SetLike

    def f1(self, t: float, x: float) -> float:
        """max_u min_v f (2.47) = f0 + support_P(g) - support_Q(-h)."""
        g = np.atleast_1d(self.g(t, x))
        h = np.atleast_1d(self.h(t, x))
        return float(self.f0(t, x) + self.P.support(g) - self.Q.support(-h))

    def f2(self, t: float, x: float) -> float:
        """min_u max_v f (2.48) = f0 - support_P(-g) + support_Q(h)."""
        g = np.atleast_1d(self.g(t, x))
        h = np.atleast_1d(self.h(t, x))
        return float(self.f0(t, x) - self.P.support(-g) + self.Q.support(h))


_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-9}


def _set_constraints(S: SetLike, z):
    """(lbz, ubz, g, lbg, ubg) describing z in S for nlpsol."""
    n = S.dim
    if isinstance(S, Box):
        return list(S.lo), list(S.hi), [], [], []
    c = ca.DM(list(S.center))
    return [-ca.inf] * n, [ca.inf] * n, [ca.sumsqr(z - c)], [-ca.inf], [S.radius ** 2]


@dataclass
class ScalarGame:
    """x' = f(t, x, u, v) for a CasADi-expressible f: f1, f2 by IPOPT (local optima).

    f1 = max_u min_v f uses an exchange method: maximize s subject to s <= f(u, v_i) over a
    growing finite set {v_i} (seeded with the vertices and centre of Q), adding the inner
    minimizer v*(u) until the inner problem finds no v below the current level.
    """

    f: Callable
    P: SetLike
    Q: SetLike
    iterations: int = 12
    _cache: dict = field(default_factory=dict, repr=False)

    def _inner(self, sense: float):
        """min_v sense * f(t, x, u, v): a solver with parameters (t, x, u)."""
        key = ("inner", sense)
        if key not in self._cache:
            nu, nv = self.P.dim, self.Q.dim
            v = ca.SX.sym("v", nv)
            p = ca.SX.sym("p", 2 + nu)
            obj = sense * self.f(p[0], p[1], p[2:], v)
            lbz, ubz, g, lbg, ubg = _set_constraints(self.Q, v)
            nlp = {"x": v, "p": p, "f": obj, "g": ca.vertcat(*g)}
            self._cache[key] = (ca.nlpsol("inner", "ipopt", nlp, _IPOPT), lbz, ubz, lbg, ubg)
        return self._cache[key]

    def _outer(self, sense: float, k: int):
        """max_{u, s} s s.t. s <= sense*f(t, x, u, v_i), i < k (v_i are parameters)."""
        key = ("outer", sense, k)
        if key not in self._cache:
            nu, nv = self.P.dim, self.Q.dim
            u = ca.SX.sym("u", nu)
            s = ca.SX.sym("s")
            V = ca.SX.sym("V", nv, k)
            p = ca.SX.sym("p", 2)
            g = [s - sense * self.f(p[0], p[1], u, V[:, i]) for i in range(k)]
            lbu, ubu, gu, lbgu, ubgu = _set_constraints(self.P, u)
            nlp = {"x": ca.vertcat(u, s), "p": ca.vertcat(p, ca.vec(V)), "f": -s,
                   "g": ca.vertcat(*g, *gu)}
            self._cache[key] = (ca.nlpsol("outer", "ipopt", nlp, _IPOPT),
                                lbu + [-ca.inf], ubu + [ca.inf],
                                [-ca.inf] * k + lbgu, [0.0] * k + ubgu)
        return self._cache[key]

    def _maxmin(self, t: float, x: float, sense: float) -> float:
        """max_u min_v sense*f; sense=-1 gives -(min_u max_v f)."""
        Qpts = self.Q.vertices()
        pts = [np.asarray(p, dtype=float) for p in Qpts]
        ctr = self.P.center() if isinstance(self.P, Box) else self.P.center_point()
        u0 = np.asarray(ctr, dtype=float)
        level = -np.inf
        for _ in range(self.iterations):
            solver, lbx, ubx, lbg, ubg = self._outer(sense, len(pts))
            pv = np.concatenate([[t, x], np.concatenate(pts)])
            sol = solver(x0=np.concatenate([u0, [0.0]]), p=pv, lbx=lbx, ubx=ubx, lbg=lbg,
                         ubg=ubg)
            z = np.asarray(sol["x"]).ravel()
            u0, level = z[:-1], float(z[-1])
            inner, lbv, ubv, lbgv, ubgv = self._inner(sense)
            best_v, best = None, np.inf
            for v0 in Qpts:
                so = inner(x0=v0, p=np.concatenate([[t, x], u0]), lbx=lbv, ubx=ubv, lbg=lbgv,
                           ubg=ubgv)
                val = float(so["f"])
                if val < best:
                    best, best_v = val, np.asarray(so["x"]).ravel()
            if best >= level - 1e-9:
                return level
            pts.append(best_v)
            level = best
        return level

    def f1(self, t: float, x: float) -> float:
        """max_u min_v f (2.47), by CasADi solves."""
        return self._maxmin(t, x, 1.0)

    def f2(self, t: float, x: float) -> float:
        """min_u max_v f (2.48) = -max_u min_v (-f), by CasADi solves."""
        return -self._maxmin(t, x, -1.0)


@dataclass(frozen=True)
class Bridge:
    """The u-stable bridge (2.51) on [max(tau*, t0), theta]."""

    theta: float
    t0: float
    tau_star: float | None
    times: np.ndarray
    w1: np.ndarray
    w2: np.ndarray
    _sol: object = field(repr=False, default=None)

    @property
    def start(self) -> float:
        return self.t0 if self.tau_star is None else self.tau_star

    def bounds(self, t: float) -> tuple[float, float]:
        """(w1(t), w2(t)) from the dense solution."""
        if not (self.start - 1e-12 <= t <= self.theta + 1e-12):
            raise InputError(f"t = {t} is outside the bridge [{self.start}, {self.theta}]")
        w = self._sol.sol(t)
        return float(w[0]), float(w[1])

    def contains(self, t: float, x: float) -> bool:
        if not (self.start <= t <= self.theta):
            return False
        lo, hi = self.bounds(t)
        return lo <= x <= hi


def scalar_bridge(game: AffineScalarGame | ScalarGame, l1: float, l2: float, theta: float,
                  t0: float, *, rtol: float = 1e-8, atol: float = 1e-10,
                  max_step: float = np.inf) -> Bridge:
    """Integrate (2.49)-(2.50) backward from theta to t0 and find tau* (2.51)."""
    for v, name in ((l1, "l1"), (l2, "l2"), (theta, "theta"), (t0, "t0")):
        if not math.isfinite(v):
            raise InputError(f"{name} must be finite, got {v}")
    if l1 > l2:
        raise InputError(f"inverted target interval: l1 = {l1} > l2 = {l2}")
    if t0 >= theta:
        raise InputError(f"t0 must be before theta, got t0 = {t0}, theta = {theta}")

    def rhs(t, w):
        return [game.f1(t, w[0]), game.f2(t, w[1])]

    def closes(t, w):
        return w[1] - w[0]
    closes.terminal = True
    closes.direction = -1
    sol = solve_ivp(rhs, (theta, t0), [l1, l2], dense_output=True, events=closes, rtol=rtol,
                    atol=atol, max_step=max_step)
    tau = None
    if sol.t_events[0].size and sol.t_events[0][0] < theta:
        tau = float(sol.t_events[0][0])
    times = sol.t[::-1]
    return Bridge(theta=float(theta), t0=float(t0), tau_star=tau, times=times,
                  w1=sol.y[0][::-1], w2=sol.y[1][::-1], _sol=sol)


@dataclass(frozen=True)
class NormBridge:
    """{(t, x): |x - c| <= R(t)}, R from the norm construction of section 2.3.2.4."""

    theta: float
    t0: float
    tau_star: float | None
    times: np.ndarray
    radius: np.ndarray
    center: np.ndarray
    _sol: object = field(repr=False, default=None)

    def radius_at(self, t: float) -> float:
        return float(self._sol.sol(t)[0])

    def contains(self, t: float, x) -> bool:
        start = self.t0 if self.tau_star is None else self.tau_star
        if not (start <= t <= self.theta):
            return False
        return float(np.linalg.norm(np.asarray(x, float) - self.center)) <= self.radius_at(t)


def norm_bridge(f0: Callable, G: Callable, H: Callable, P: SetLike, Q: SetLike, rho: float,
                theta: float, t0: float, *, center=None, hamiltonian: Callable | None = None,
                directions: int = 256, rtol: float = 1e-8) -> NormBridge:
    """Radius bridge for x' = f0(t,x) + G(t,x) u + H(t,x) v and the target |x - c| <= rho.

    ``hamiltonian(t, R)`` may give the sup over the sphere exactly; otherwise it is taken
    over ``directions`` sampled unit vectors (2-D: a uniform circle; n-D: seeded Gaussian).
    """
    if not (math.isfinite(rho) and rho >= 0):
        raise InputError(f"target radius must be finite and >= 0, got {rho}")
    n = P.dim if center is None else len(center)
    c = np.zeros(H(theta, np.zeros(n)).shape[0]) if center is None else np.asarray(center, float)
    n = c.size
    if n == 2:
        ang = np.linspace(0.0, 2 * np.pi, directions, endpoint=False)
        dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    else:
        rng = np.random.default_rng(0)
        dirs = rng.normal(size=(directions, n))
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)

    def ham(t: float, R: float) -> float:
        if hamiltonian is not None:
            return float(hamiltonian(t, R))
        best = -np.inf
        for e in dirs:
            x = c + R * e
            Gm = np.atleast_2d(G(t, x))
            Hm = np.atleast_2d(H(t, x))
            val = float(e @ np.asarray(f0(t, x), float)) - P.support(-(Gm.T @ e)) \
                + Q.support(Hm.T @ e)
            best = max(best, val)
        return best

    def rhs(t, w):
        return [ham(t, max(w[0], 0.0))]

    def closes(t, w):
        return w[0]
    closes.terminal = True
    closes.direction = -1
    sol = solve_ivp(rhs, (theta, t0), [rho], dense_output=True, events=closes, rtol=rtol,
                    atol=1e-10)
    tau = float(sol.t_events[0][0]) if sol.t_events[0].size and sol.t_events[0][0] < theta \
        else None
    return NormBridge(theta=float(theta), t0=float(t0), tau_star=tau, times=sol.t[::-1],
                      radius=sol.y[0][::-1], center=c, _sol=sol)
