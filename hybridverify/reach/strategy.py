"""The fixed steering strategy whose closed loop the tube certifies.

Syntax:   strat = ChainStrategy.from_poles(model, poles); delta = strat.control(states)
Law:      with the lateral chain (the output y and its nominal derivatives)
              xi1 = y,  xi2 = U sin(psi) + vcy,  xi3 = U cos(psi) r          ("lauv-yaw")
          the law v = -(k1 xi1 + k2 xi2 + k3 xi3) is realized by
              r'_cmd = (v + U sin(psi) r^2) / (U cos(psi)),
              delta  = (r'_cmd - a r - c |r| r) / b                               (inverts (5.8))
          and, for the reduced "kinematic" model (turn rate control), xi = (y, U sin psi + vcy),
          r = v / (U cos psi).  Wherever |delta| <= rudder limit (checked by the certificate)
          the closed lateral loop is exactly linear,
              xi' = A xi + e1 dy,                                           A = companion(k)
          because the current enters (5.6) additively and psi, r are measured.  The along-track
          state x is not controlled: the surge is constant (section 5.4.2).
This is the "fixed feedback strategy" of notes/reach-soundness.md; the optimal-control boundary
controls of section 5.4.3 (ocp.py) are recorded for plots and planning, not used for the claim.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.reach.dynamics import DockingModel, wrap_heading

#: The one lower clip of cos psi in the law (r'_cmd and r divide by U cos psi) and in its
#: certifier (membership.py).  A heading limit whose cosine is below it would let the certifier
#: accept headings where the flown law is clipped, i.e. certify a law that is not the one flown,
#: so reach_spec.py rejects such limits: |heading limit| <= acos(COS_PSI_CLIP) = 89.94 deg.
COS_PSI_CLIP = 1e-3
MAX_HEADING_LIMIT_DEG = math.degrees(math.acos(COS_PSI_CLIP))


def gains_from_poles(poles: tuple[float, ...]) -> tuple[float, ...]:
    """(k1, ..., kn) with s^n + kn s^(n-1) + ... + k1 = prod (s - p_i); poles real negative."""
    coeffs = np.poly(np.asarray(poles, dtype=float))  # [1, c1, ..., cn]
    return tuple(float(c) for c in coeffs[::-1][:-1])


def companion(gains: tuple[float, ...]) -> np.ndarray:
    """The closed-loop chain matrix: xi_i' = xi_{i+1}, xi_n' = -sum k_i xi_i."""
    n = len(gains)
    A = np.zeros((n, n))
    A[np.arange(n - 1), np.arange(1, n)] = 1.0
    A[-1, :] = -np.asarray(gains)
    return A


@dataclass(frozen=True)
class ChainStrategy:
    """Feedback-linearizing lateral steering law for (5.6)-(5.8) (see the module docstring)."""

    model: DockingModel
    gains: tuple[float, ...]

    @staticmethod
    def from_poles(model: DockingModel, poles: tuple[float, ...]) -> "ChainStrategy":
        order = 3 if model.kind == "lauv-yaw" else 2
        if len(poles) != order:
            raise ValueError(f"the {model.kind} strategy needs {order} poles, got {len(poles)}")
        if any(not (p < 0) for p in poles):
            raise ValueError("strategy poles must be negative real numbers")
        return ChainStrategy(model, gains_from_poles(tuple(poles)))

    @property
    def order(self) -> int:
        return len(self.gains)

    @property
    def A(self) -> np.ndarray:
        return companion(self.gains)

    @property
    def law_shift(self) -> float:
        """The coefficient of xi3 folded into the law's tracked linear form w = v - a xi3
        (membership.law_direction): a of (5.8) for "lauv-yaw", 0 for "kinematic"."""
        return float(self.model.a) if self.order == 3 else 0.0

    def xi(self, states: np.ndarray) -> np.ndarray:
        """The chain coordinates of states (..., n) -> (..., order)."""
        s = np.asarray(states, dtype=float)
        m = self.model
        psi = wrap_heading(s[..., 2])
        parts = [s[..., 1], m.U * np.sin(psi) + m.nominal[1]]
        if self.order == 3:
            parts.append(m.U * np.cos(psi) * s[..., 3])
        return np.stack(parts, axis=-1)

    def control(self, states: np.ndarray, saturate: bool = True) -> np.ndarray:
        """delta (rudder, "lauv-yaw") or r (turn rate, "kinematic") of the law, (...,)."""
        s = np.asarray(states, dtype=float)
        m = self.model
        psi = wrap_heading(s[..., 2])
        cpsi = np.maximum(np.cos(psi), COS_PSI_CLIP)
        v = -(self.xi(s) @ np.asarray(self.gains))
        if self.order == 3:
            r = s[..., 3]
            rdot = (v + m.U * np.sin(psi) * r * r) / (m.U * cpsi)
            u = (rdot - m.a * r - m.c * np.abs(r) * r) / m.b
        else:
            u = v / (m.U * cpsi)
        if saturate:
            u = np.clip(u, -m.control_limit, m.control_limit)
        return u

    def control_casadi(self, state):
        """The saturated law on CasADi symbols (for the adversarial search)."""
        return tracking_law_casadi(self, state)


def tracking_law_casadi(strategy: "ChainStrategy", state, s=None, coeffs=None, sf=None):
    """The saturated chain law on CasADi symbols, tracking the rest-to-rest reference with
    polynomial ``coeffs`` until ``sf`` (numbers or symbols), or the plain law when ``coeffs``
    is None.  One definition for the strategy, its policies and the adversarial search."""
    m = strategy.model
    n = strategy.order
    psi = state[2]
    xi = [state[1], m.U * ca.sin(psi) + m.nominal[1]]
    if n == 3:
        xi.append(m.U * ca.cos(psi) * state[3])
    if coeffs is None:
        ref = [0.0] * (n + 1)
    else:
        deg = 2 * n - 1
        ref = []
        for q in range(n + 1):
            acc = 0
            for i in range(q, deg + 1):
                acc = acc + coeffs[i] * math.factorial(i) / math.factorial(i - q) * s ** (i - q)
            ref.append(ca.if_else(s < sf, acc, 0.0))
    v = ref[n] - sum(k * (z - zr) for k, z, zr in zip(strategy.gains, xi, ref[:n]))
    cpsi = ca.fmax(ca.cos(psi), COS_PSI_CLIP)
    if n == 3:
        r = state[3]
        rdot = (v + m.U * ca.sin(psi) * r * r) / (m.U * cpsi)
        u = (rdot - m.a * r - m.c * ca.fabs(r) * r) / m.b
    else:
        u = v / (m.U * cpsi)
    return ca.fmin(ca.fmax(u, -m.control_limit), m.control_limit)


def default_poles(kind: str) -> tuple[float, ...]:
    """Pole choice of the built-in specs (see docs/reach.md for how it was chosen)."""
    return (-0.5, -0.8, -1.2) if kind in ("lauv-yaw", "lauv-sway") else (-0.5, -0.8)


def heading_from_xi2(model: DockingModel, xi2: float) -> float:
    """psi = asin((xi2 - vcy) / U), the inverse of the chain coordinate xi2."""
    return math.asin(max(-1.0, min(1.0, (xi2 - model.nominal[1]) / model.U)))


@dataclass(frozen=True)
class TrackingPolicy:
    """The strategy a certificate names for one start state: the law of ChainStrategy tracking
    a rest-to-rest reference (reference.py), or the plain law when ``sf`` is None.

        v = v_ref(s) - K (xi - xi_ref(s)),   s = time since the start (reference fixed then)
    """

    strategy: ChainStrategy
    sf: float | None = None
    coeffs: tuple[float, ...] = ()

    @staticmethod
    def plain(strategy: ChainStrategy) -> "TrackingPolicy":
        return TrackingPolicy(strategy)

    @staticmethod
    def transfer(strategy: ChainStrategy, start: np.ndarray, sf: float) -> "TrackingPolicy":
        from hybridverify.reach.reference import RestToRest
        R = RestToRest(strategy.order, sf)
        c = R.coefficients(strategy.xi(np.asarray(start, dtype=float))[None])[0]
        return TrackingPolicy(strategy, float(sf), tuple(float(v) for v in c))

    def _ref(self, s: float) -> tuple[np.ndarray, float]:
        n = self.strategy.order
        if self.sf is None or s >= self.sf:
            return np.zeros(n), 0.0
        c = np.asarray(self.coeffs)
        deg = len(c) - 1
        vals = []
        for q in range(n + 1):
            acc = 0.0
            for i in range(q, deg + 1):
                acc += c[i] * math.factorial(i) / math.factorial(i - q) * s ** (i - q)
            vals.append(acc)
        return np.asarray(vals[:n]), float(vals[n])

    def control(self, state: np.ndarray, s: float, saturate: bool = True) -> float:
        """The rudder (or turn rate) at time s after the start, state (n,)."""
        st, m = self.strategy, self.strategy.model
        state = np.asarray(state, dtype=float)
        xi_ref, v_ref = self._ref(float(s))
        xi = st.xi(state)
        v = v_ref - float(np.dot(np.asarray(st.gains), xi - xi_ref))
        psi = wrap_heading(state[2])
        cpsi = max(math.cos(psi), COS_PSI_CLIP)
        if st.order == 3:
            r = state[3]
            rdot = (v + m.U * math.sin(psi) * r * r) / (m.U * cpsi)
            u = (rdot - m.a * r - m.c * abs(r) * r) / m.b
        else:
            u = v / (m.U * cpsi)
        if saturate:
            u = min(max(u, -m.control_limit), m.control_limit)
        return float(u)

    def control_casadi(self, state, s):
        """The saturated policy on CasADi symbols (state (n,), time s)."""
        if self.sf is None:
            return tracking_law_casadi(self.strategy, state)
        return tracking_law_casadi(self.strategy, state, s, self.coeffs, self.sf)

    def control_many(self, states: np.ndarray, s: float) -> np.ndarray:
        """Vectorized ``control`` for states (S, n) at one time s (saturated)."""
        st, m = self.strategy, self.strategy.model
        states = np.asarray(states, dtype=float)
        xi_ref, v_ref = self._ref(float(s))
        xi = st.xi(states)
        v = v_ref - (xi - xi_ref) @ np.asarray(st.gains)
        psi = wrap_heading(states[:, 2])
        cpsi = np.maximum(np.cos(psi), COS_PSI_CLIP)
        if st.order == 3:
            r = states[:, 3]
            rdot = (v + m.U * np.sin(psi) * r * r) / (m.U * cpsi)
            u = (rdot - m.a * r - m.c * np.abs(r) * r) / m.b
        else:
            u = v / (m.U * cpsi)
        return np.clip(u, -m.control_limit, m.control_limit)
