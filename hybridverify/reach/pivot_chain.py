"""The pivot-chain steering law of the "lauv-sway" reach model [x, y, psi, v, r].

Syntax:   strat = PivotChainStrategy.from_poles(model, poles); delta = strat.control(states)
          policy = PivotTrackingPolicy.transfer(strat, start, sf); policy.control(state, s)
Output:   the pivot output y_p = y + l sin psi, l = -B1/B2 (vehicles.pivot_length): the lateral
          velocity v_p = v + l r of the point l ahead of the origin is free of the rudder
          (docs/reach.md, "Sway as a state").  With the rows of dynamics.py ("lauv-sway")
              v_p' = P = alpha v_p + beta_l r + Qv |v| v + Qr |r| r        (no delta)
              alpha = A11 + l A21, beta_l = A12 + l A22 - l alpha, Qv = Q11 + l Q21,
              Qr = Q12 + l Q22, v = v_p - l r,
          and the chain of y_p is
              xi1 = y_p,  xi1' = xi2 + dy                                   (current: channel 1)
              xi2 = U sin psi + v_p cos psi + vcy
              xi3 = phi(psi, v_p, r) = (U cos psi - v_p sin psi) r + cos psi P
              xi3' = L_f xi3 + L_g xi3 delta,  L_g xi3 = B2 phi_r,
              L_f xi3 = phi_psi r + phi_vp P + phi_r R0,  R0 = r' - B2 delta (the yaw row),
          with the partial derivatives of phi written out in :func:`pivot_terms` (one
          definition on numpy, CasADi and the certifier's intervals).
Law:      delta = (v_cmd - L_f xi3) / L_g xi3, v_cmd = v_ref(s) - K (xi - xi_ref(s)), the same
          companion A and rest-to-rest references (reference.py: y_p is flat) as the 4-state
          law (strategy.py).  Wherever |delta| <= rudder limit and |L_g xi3| >= LG_CLIP the
          lateral loop is exactly xi' = A xi + e1 w1 + e2 w2 + e3 w3 (disturbance.py has the
          channels).  The one clip: L_g xi3 is used as B2 max(phi_r, LG_CLIP / |B2|); the
          certifier (membership_sway.py) requires |B2| phi_r >= LG_CLIP on every box, so the
          clip never acts where it certifies (the rule of strategy.COS_PSI_CLIP).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.reach.dynamics import DockingModel, wrap_heading
from hybridverify.reach.strategy import TrackingPolicy, companion, gains_from_poles

#: The one lower clip of |L_g xi3| (m/s^3 per rad) in the law and its certifier: on a box with
#: |B2| phi_r below it the certifier calls the law invalid (membership_sway.py, step 3).
LG_CLIP = 0.05


class _NumpyOps:
    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    fabs = staticmethod(np.abs)

    @staticmethod
    def sq(x):
        return np.abs(x) * x


class _CasadiOps:
    cos = staticmethod(ca.cos)
    sin = staticmethod(ca.sin)
    fabs = staticmethod(ca.fabs)

    @staticmethod
    def sq(x):
        return ca.fabs(x) * x


NUMPY_OPS, CASADI_OPS = _NumpyOps(), _CasadiOps()


@dataclass(frozen=True)
class PivotCoefficients:
    """The constants of the pivot chain (module docstring) at the model's surge."""

    U: float
    l: float
    alpha: float
    beta_l: float
    Qv: float
    Qr: float
    a21: float
    a22: float
    q21: float
    q22: float
    b2: float
    b_vp: float      # B1 + l B2: the rudder on v_p, zero but for the rounding of l

    @property
    def U_e(self) -> float:
        """U + beta_l: phi_r at psi = v = r = 0 (the chain's input gain is B2 U_e)."""
        return self.U + self.beta_l

    @property
    def law_shift(self) -> float:
        """c1 = d(L_f xi3)/dr / (d xi3/dr) at the origin: the linear part of L_f xi3 in xi3,
        folded into the law's tracked linear form w = v_cmd - c1 xi3 (membership.py's
        law_direction), as the 4-state law folds a xi3."""
        c_r = self.alpha * self.beta_l + self.U_e * (self.a22 - self.l * self.a21)
        return c_r / self.U_e

    @staticmethod
    def of(model: DockingModel) -> "PivotCoefficients":
        if model.kind != "lauv-sway":
            raise ValueError("the pivot chain is for the lauv-sway model")
        (a11, a12), (a21, a22) = model.rows_A
        b1, b2 = model.rows_B
        (q11, q12), (q21, q22) = model.rows_Q
        l = model.pivot
        alpha = a11 + l * a21
        return PivotCoefficients(U=float(model.U), l=l, alpha=alpha,
                                 beta_l=a12 + l * a22 - l * alpha, Qv=q11 + l * q21,
                                 Qr=q12 + l * q22, a21=a21, a22=a22, q21=q21, q22=q22, b2=b2,
                                 b_vp=b1 + l * b2)


def pivot_terms(ops, k: PivotCoefficients, psi, vp, r) -> dict:
    """phi (= xi3 - 0), its partial derivatives, P (= v_p' without rudder and residual), R0 (=
    r' without rudder) and L_f xi3, from (psi, v_p, r) on numpy arrays, CasADi symbols or the
    certifier's intervals (``ops``: cos, sin, fabs, sq(x) = |x| x).  The one definition."""
    c, s = ops.cos(psi), ops.sin(psi)
    v = vp - k.l * r
    qv, qr = ops.sq(v), ops.sq(r)
    P = k.alpha * vp + k.beta_l * r + k.Qv * qv + k.Qr * qr
    R0 = k.a21 * v + k.a22 * r + k.q21 * qv + k.q22 * qr
    Ucs = k.U * c - vp * s
    phi = Ucs * r + c * P
    phi_psi = (-k.U * s - vp * c) * r - s * P
    phi_vp = c * (k.alpha + 2.0 * k.Qv * ops.fabs(v)) - s * r
    phi_r = Ucs + c * (k.beta_l - 2.0 * k.l * k.Qv * ops.fabs(v) + 2.0 * k.Qr * ops.fabs(r))
    Lf3 = phi_psi * r + phi_vp * P + phi_r * R0
    return {"phi": phi, "phi_psi": phi_psi, "phi_vp": phi_vp, "phi_r": phi_r, "P": P,
            "R0": R0, "Lf3": Lf3, "v": v}


def _rudder(ops, k: PivotCoefficients, psi, vp, r, v_cmd, fmax):
    """delta = (v_cmd - L_f xi3) / (B2 max(phi_r, LG_CLIP/|B2|)), unsaturated."""
    t = pivot_terms(ops, k, psi, vp, r)
    phi_r = fmax(t["phi_r"], LG_CLIP / abs(k.b2))
    return (v_cmd - t["Lf3"]) / (k.b2 * phi_r)


@dataclass(frozen=True)
class PivotChainStrategy:
    """The pivot-chain law for "lauv-sway" (module docstring); the interface of
    strategy.ChainStrategy (order, A, xi, control, control_casadi)."""

    model: DockingModel
    gains: tuple[float, ...]

    @staticmethod
    def from_poles(model: DockingModel, poles: tuple[float, ...]) -> "PivotChainStrategy":
        if len(poles) != 3:
            raise ValueError(f"the lauv-sway strategy needs 3 poles, got {len(poles)}")
        if any(not (p < 0) for p in poles):
            raise ValueError("strategy poles must be negative real numbers")
        return PivotChainStrategy(model, gains_from_poles(tuple(poles)))

    @property
    def order(self) -> int:
        return 3

    @property
    def A(self) -> np.ndarray:
        return companion(self.gains)

    @property
    def coefficients(self) -> PivotCoefficients:
        return PivotCoefficients.of(self.model)

    @property
    def law_shift(self) -> float:
        """The coefficient folded into the law's tracked form w = v_cmd - law_shift xi3."""
        return self.coefficients.law_shift

    def xi(self, states: np.ndarray) -> np.ndarray:
        """(y_p, xi2, xi3) of states (..., 5)."""
        s = np.asarray(states, dtype=float)
        k, m = self.coefficients, self.model
        psi = wrap_heading(s[..., 2])
        vp = s[..., 3] + k.l * s[..., 4]
        t = pivot_terms(NUMPY_OPS, k, psi, vp, s[..., 4])
        return np.stack([s[..., 1] + k.l * np.sin(psi),
                         k.U * np.sin(psi) + vp * np.cos(psi) + m.nominal[1], t["phi"]], axis=-1)

    def rudder(self, states: np.ndarray, v_cmd: np.ndarray, saturate: bool = True) -> np.ndarray:
        """The rudder realizing the commanded xi3' = v_cmd at states (..., 5)."""
        s = np.asarray(states, dtype=float)
        k, m = self.coefficients, self.model
        psi = wrap_heading(s[..., 2])
        u = _rudder(NUMPY_OPS, k, psi, s[..., 3] + k.l * s[..., 4], s[..., 4], v_cmd,
                    np.maximum)
        return np.clip(u, -m.control_limit, m.control_limit) if saturate else u

    def control(self, states: np.ndarray, saturate: bool = True) -> np.ndarray:
        """delta of the plain law (v_cmd = -K xi), (...,)."""
        return self.rudder(states, -(self.xi(states) @ np.asarray(self.gains)), saturate)

    def control_casadi(self, state):
        return pivot_law_casadi(self, state)


def pivot_law_casadi(strategy: PivotChainStrategy, state, s=None, coeffs=None, sf=None):
    """The saturated pivot-chain law on CasADi symbols, tracking the rest-to-rest reference
    with polynomial ``coeffs`` until ``sf`` (the plain law when ``coeffs`` is None)."""
    k, m = strategy.coefficients, strategy.model
    psi, vp, r = state[2], state[3] + k.l * state[4], state[4]
    t = pivot_terms(CASADI_OPS, k, psi, vp, r)
    xi = [state[1] + k.l * ca.sin(psi), k.U * ca.sin(psi) + vp * ca.cos(psi) + m.nominal[1],
          t["phi"]]
    if coeffs is None:
        ref = [0.0] * 4
    else:
        ref = []
        for q in range(4):
            acc = 0
            for i in range(q, len(coeffs)):
                acc = acc + coeffs[i] * math.factorial(i) / math.factorial(i - q) * s ** (i - q)
            ref.append(ca.if_else(s < sf, acc, 0.0))
    v = ref[3] - sum(g * (z - zr) for g, z, zr in zip(strategy.gains, xi, ref[:3]))
    u = _rudder(CASADI_OPS, k, psi, vp, r, v, ca.fmax)
    return ca.fmin(ca.fmax(u, -m.control_limit), m.control_limit)


@dataclass(frozen=True)
class PivotTrackingPolicy(TrackingPolicy):
    """TrackingPolicy for the pivot chain: v_cmd = v_ref(s) - K (xi - xi_ref(s)) realized by
    the pivot law (the reference part is TrackingPolicy's)."""

    @staticmethod
    def plain(strategy) -> "PivotTrackingPolicy":
        return PivotTrackingPolicy(strategy)

    @staticmethod
    def transfer(strategy, start: np.ndarray, sf: float) -> "PivotTrackingPolicy":
        from hybridverify.reach.reference import RestToRest
        R = RestToRest(strategy.order, sf)
        c = R.coefficients(strategy.xi(np.asarray(start, dtype=float))[None])[0]
        return PivotTrackingPolicy(strategy, float(sf), tuple(float(v) for v in c))

    def control(self, state: np.ndarray, s: float, saturate: bool = True) -> float:
        return float(self.control_many(np.asarray(state, dtype=float)[None], s, saturate)[0])

    def control_many(self, states: np.ndarray, s: float, saturate: bool = True) -> np.ndarray:
        st = self.strategy
        states = np.asarray(states, dtype=float)
        xi_ref, v_ref = self._ref(float(s))
        v = v_ref - (st.xi(states) - xi_ref) @ np.asarray(st.gains)
        return st.rudder(states, v, saturate)

    def control_casadi(self, state, s):
        if self.sf is None:
            return pivot_law_casadi(self.strategy, state)
        return pivot_law_casadi(self.strategy, state, s, self.coeffs, self.sf)
