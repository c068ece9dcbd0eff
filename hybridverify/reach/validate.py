"""Falsification of the tube: worst-case current histories against the certified strategy.

Syntax:   report = adversarial_search(tube, states, t=-5.0); report.worst_distance, report.rho
Method:   for each state called inside, the strategy the certificate names (Tube.policy) is run
          in closed loop against piecewise-constant currents (nominal + deviation in the
          adversarial set).  The deviations that maximize the distance are found by
            (1) a CasADi/IPOPT single-shooting NLP (RK4 inside), maximizing the closest
                approach min_k d(t_k) ("by", epigraph form) or the final distance d(0) ("at"),
                from several starts (the constant corners, zero);
            (2) a seeded random search over corner-valued pieces.
          Every candidate is re-simulated in numpy with a fine RK4 step, and that distance is
          reported.  A worst distance above rho would be a counterexample to the claim.
Meaning:  this is evidence (an optimizer's worst case is a lower bound on the true worst case,
          notes/reach-soundness.md); the claim itself rests on certificate.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import math

import casadi as ca
import numpy as np

from hybridverify.reach.strategy import TrackingPolicy, tracking_law_casadi

_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes",
          "ipopt.max_iter": 200}


@dataclass(frozen=True)
class StateResult:
    state: tuple[float, ...]
    margin: float
    distance: float                      # worst distance found (closest approach, or final)
    deviation: tuple[tuple[float, float], ...]
    method: str


@dataclass(frozen=True)
class AdversarialReport:
    rho: float
    semantics: str
    horizon: float
    results: tuple[StateResult, ...] = field(default_factory=tuple)

    @property
    def worst_distance(self) -> float:
        return max((r.distance for r in self.results), default=float("nan"))

    @property
    def counterexamples(self) -> int:
        return sum(1 for r in self.results if r.distance > self.rho)

    def to_dict(self) -> dict:
        return {"rho": self.rho, "semantics": self.semantics, "horizon": self.horizon,
                "worst_distance": self.worst_distance, "counterexamples": self.counterexamples,
                "states": len(self.results)}


def simulate(policy: TrackingPolicy, start: np.ndarray, pieces: np.ndarray, duration: float,
             dt: float = 0.005, hold: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Closed loop under piecewise-constant deviations, vectorized over histories.

    start (n,), pieces (S, K, 2) -> times (T,), states (S, T, n).  RK4, policy evaluated at
    every stage (continuous-time feedback, as certified), or, with ``hold`` (s, a multiple of
    dt), at the samples k hold and held in between (the zero-order hold of the spec's [hold]).
    """
    m = policy.strategy.model
    pieces = np.atleast_3d(pieces) if pieces.ndim == 2 else pieces
    S, K, _ = pieces.shape
    steps = int(np.ceil(duration / dt - 1e-9))
    dt = duration / steps
    x = np.tile(np.asarray(start, dtype=float), (S, 1))
    out = np.empty((S, steps + 1, x.shape[1]))
    out[:, 0] = x
    piece_len = duration / K

    per = None if hold is None else int(round(hold / dt))
    if per is not None and abs(per * dt - hold) > 1e-9 * hold:
        raise ValueError("the hold period must be a multiple of dt")
    held = None
    # a prefixed policy (prefix.py): constant rudder before the step of t_p, then its tail,
    # whose references are fixed from the states at t_p (a multiple of dt)
    t_p = getattr(policy, "duration", None)
    i_h = None if t_p is None else int(round(t_p / dt))
    if i_h is not None and abs(i_h * dt - t_p) > 1e-9:
        raise ValueError("the prefix duration must be a multiple of dt")
    in_prefix = i_h is not None and i_h > 0

    def f(t, xx):
        k = min(int(t / piece_len + 1e-9), K - 1)
        if in_prefix:
            u = np.full(xx.shape[0], policy.delta)
        else:
            u = policy.control_many(xx, t) if held is None else held
        return m.rhs(xx, u, pieces[:, k])

    if i_h == 0:
        policy.handover_many(x)
    for i in range(steps):
        t = i * dt
        if i_h is not None and i == i_h and i > 0:
            in_prefix = False
            policy.handover_many(x)
        if per is not None and i % per == 0:
            held = (np.full(x.shape[0], policy.delta) if in_prefix
                    else policy.control_many(x, (i // per) * hold))
        # stages evaluated inside the current piece (pieces switch at step boundaries)
        k1 = f(t, x)
        k2 = f(t + 0.5 * dt - 1e-12, x + 0.5 * dt * k1)
        k3 = f(t + 0.5 * dt - 1e-12, x + 0.5 * dt * k2)
        k4 = f(t + dt - 1e-12, x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out[:, i + 1] = x
    return np.linspace(0.0, duration, steps + 1), out


def _distance_measure(model, states: np.ndarray, semantics: str) -> np.ndarray:
    d = model.distance(states)
    return d.min(axis=1) if semantics == "by" else d[:, -1]


class _NLP:
    """max over pieces of the closest approach (by) or final distance (at), one build."""

    def __init__(self, policy_template: TrackingPolicy, duration: float, pieces: int,
                 substeps: int):
        st = policy_template.strategy
        m = st.model
        n = m.n
        self.K, self.n = pieces, n
        x0 = ca.SX.sym("x0", n)
        coef = ca.SX.sym("c", 2 * st.order)
        sf = ca.SX.sym("sf")
        D = ca.SX.sym("D", 2, pieces)
        sepi = ca.SX.sym("s")
        dt = duration / (pieces * substeps)
        xs = ca.SX.sym("xs", n)
        ts = ca.SX.sym("ts")
        dv = ca.SX.sym("dv", 2)
        # the policy with symbolic reference parameters
        u = tracking_law_casadi(st, xs, ts, coef, sf)
        f = ca.Function("f", [xs, ts, dv, coef, sf], [m.rhs_casadi(xs, u, dv)])
        # a prefixed policy (prefix.py): constant rudder until the sub-step boundary nearest
        # t_p, then the tail with its reference from the state there (the numpy re-simulation
        # of every candidate history hands over exactly at t_p; this NLP only searches)
        t_p = getattr(policy_template, "duration", None)
        self.prefixed = t_p is not None
        if self.prefixed:
            ucon = ca.SX.sym("uc")
            fp = ca.Function("fp", [xs, dv, ucon], [m.rhs_casadi(xs, ucon, dv)])
            i_h = int(round(t_p / dt))
            delta = float(policy_template.delta)
            tail_sf = policy_template.sf
        self._coef_sym, self._sf_sym = coef, sf
        x = x0
        dists = []
        t = 0.0
        i = 0
        for k in range(pieces):
            for _ in range(substeps):
                if self.prefixed and i < i_h:
                    k1 = fp(x, D[:, k], delta)
                    k2 = fp(x + dt / 2 * k1, D[:, k], delta)
                    k3 = fp(x + dt / 2 * k2, D[:, k], delta)
                    k4 = fp(x + dt * k3, D[:, k], delta)
                    x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                    t += dt
                    i += 1
                    dists.append(x[0] ** 2 + x[1] ** 2 + m.k * x[2] ** 2)
                    continue
                if self.prefixed and i == i_h:
                    coef, sf, t0 = self._tail_reference(st, x, tail_sf), \
                        (0.0 if tail_sf is None else tail_sf), t
                    f_t = f
                    f = (lambda f_t, t0: (lambda xx, tt, dd, cc, ss: f_t(xx, tt - t0, dd, cc,
                                                                          ss)))(f_t, t0)
                i += 1
                k1 = f(x, t, D[:, k], coef, sf)
                k2 = f(x + dt / 2 * k1, t + dt / 2, D[:, k], coef, sf)
                k3 = f(x + dt / 2 * k2, t + dt / 2, D[:, k], coef, sf)
                k4 = f(x + dt * k3, t + dt, D[:, k], coef, sf)
                x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
                t += dt
                dists.append(x[0] ** 2 + x[1] ** 2 + m.k * x[2] ** 2)
        d0 = x0[0] ** 2 + x0[1] ** 2 + m.k * x0[2] ** 2
        p = ca.vertcat(x0, self._coef_sym, self._sf_sym) if self.prefixed else \
            ca.vertcat(x0, coef, sf)
        bx, by = m.bound
        g_by = [sepi - d for d in [d0] + dists]
        g_ball = [D[0, k] ** 2 + D[1, k] ** 2 for k in range(pieces)] if m.ball else []
        w = ca.vertcat(ca.vec(D), sepi)
        self.by = ca.nlpsol("adv_by", "ipopt", {"x": w, "p": p, "f": -sepi,
                                                "g": ca.vertcat(*g_by, *g_ball)}, _IPOPT)
        self.at = ca.nlpsol("adv_at", "ipopt", {"x": ca.vec(D), "p": p, "f": -dists[-1],
                                                "g": ca.vertcat(*g_ball)}, _IPOPT)
        self.nby, self.nball = len(g_by), len(g_ball)
        lo = np.tile([-bx, -by], pieces)
        self.lbD, self.ubD = lo, -lo
        self.radius2 = bx * bx

    @staticmethod
    def _tail_reference(st, x, sf):
        """The tail's reference coefficients from a (symbolic) handover state, as
        TrackingPolicy.transfer computes them (linear in the chain state), and its sf."""
        n = st.order
        m = st.model
        if sf is None:
            return ca.DM.zeros(2 * n)
        from hybridverify.reach.reference import RestToRest
        G = RestToRest(n, sf)._high_from_low
        xi = [x[1], m.U * ca.sin(x[2]) + m.nominal[1], m.U * ca.cos(x[2]) * x[3]][:n]
        low = [xi[i] / math.factorial(i) for i in range(n)]
        high = [sum(G[r, i] * low[i] for i in range(n)) for r in range(n)]
        return ca.vertcat(*low, *high)

    def solve(self, policy: TrackingPolicy, start: np.ndarray, semantics: str,
              D0: np.ndarray) -> np.ndarray:
        order = policy.strategy.order
        if getattr(policy, "duration", None) is not None:
            coef, sf = np.zeros(2 * order), 0.0      # unused: the tail's are symbolic
        else:
            coef = np.zeros(2 * order) if policy.sf is None else np.asarray(policy.coeffs)
            sf = 0.0 if policy.sf is None else policy.sf
        p = np.concatenate([start, coef, [sf]])
        ball_lb, ball_ub = [-np.inf] * self.nball, [self.radius2] * self.nball
        if semantics == "by":
            sol = self.by(x0=np.concatenate([D0.ravel(), [0.0]]), p=p,
                          lbx=np.concatenate([self.lbD, [-np.inf]]),
                          ubx=np.concatenate([self.ubD, [np.inf]]),
                          lbg=[-np.inf] * self.nby + ball_lb, ubg=[0.0] * self.nby + ball_ub)
            z = np.asarray(sol["x"]).ravel()[:-1]
        else:
            sol = self.at(x0=D0.ravel(), p=p, lbx=self.lbD, ubx=self.ubD, lbg=ball_lb,
                          ubg=ball_ub)
            z = np.asarray(sol["x"]).ravel()
        return np.clip(z.reshape(self.K, 2), self.lbD[:2], self.ubD[:2])


def _law_key(policy) -> tuple:
    """One NLP per law: the gains, and for a prefixed policy its rudder, duration and tail."""
    if getattr(policy, "duration", None) is None:
        return (policy.strategy.gains,)
    return (policy.strategy.gains, policy.delta, policy.duration, policy.sf)


def adversarial_search(tube, states, t: float | None = None, *, pieces: int = 10,
                       substeps: int = 5, random_histories: int = 64, seed: int = 0,
                       optimize: bool = True) -> AdversarialReport:
    """Worst current histories against the certified strategy, for states called inside.

    States the tube does not call inside are skipped (nothing is claimed for them).
    """
    s_all = np.atleast_2d(np.asarray(states, dtype=float))
    t = -tube.horizon if t is None else float(t)
    tau = -t
    m = tube.model
    sem = tube.semantics
    ins, mar = tube.inside_many(s_all, t)
    rng = np.random.default_rng(seed)
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    if m.ball:
        corners = corners / np.sqrt(2.0)
    nlps: dict[tuple[float, ...], _NLP] = {}   # one NLP per law (gains): library policies differ
    results = []
    for s0, ok, mg in zip(s_all, ins, mar):
        if not ok:
            continue
        policy = tube.policy(s0, t)
        cands = [np.tile(c, (pieces, 1)) for c in corners] + [np.zeros((pieces, 2))]
        rnd = corners[rng.integers(0, len(corners), size=(random_histories, pieces))]
        methods = ["corner"] * len(corners) + ["zero"] + ["random"] * random_histories
        hist = np.concatenate([np.asarray(cands), rnd], axis=0)
        if optimize:
            key = _law_key(policy)
            nlp = nlps.get(key)
            if nlp is None:
                nlp = nlps[key] = _NLP(policy, tau, pieces, substeps)
            opt = [nlp.solve(policy, s0, sem, D0) for D0 in cands]
            hist = np.concatenate([hist, np.asarray(opt)], axis=0)
            methods += ["ipopt"] * len(opt)
        _, traj = simulate(policy, s0, hist, tau)
        dist = _distance_measure(m, traj, sem)
        i = int(np.argmax(dist))
        results.append(StateResult(state=tuple(float(v) for v in s0), margin=float(mg),
                                   distance=float(dist[i]),
                                   deviation=tuple(tuple(float(a) for a in row)
                                                   for row in hist[i]),
                                   method=methods[i]))
    return AdversarialReport(rho=m.rho, semantics=sem, horizon=tau, results=tuple(results))
