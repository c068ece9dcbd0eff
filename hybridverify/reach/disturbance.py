"""The bounded additive disturbances of the certified closed loop, per channel, by named term.

Syntax:   dist = disturbance_terms(model, order); dist.chain_bound; dist.along_bound; dist.to_dict()
Channels: under the chain law of strategy.py the closed loop is (docs/reach.md, "Disturbance
          channels")
              xi' = A xi + sum_j e_j w_j,   |w_j| <= b_j          (lateral chain, j = 1..n)
              x'  = U cos psi + ucx - u_rov + w_x,   |w_x| <= b_x     (along-track, (5.5))
          and each bound is a sum of named terms, every one an additive bounded input on its
          channel:
          * ``current``:  the adversarial current deviation: dy on channel 1 ((5.6)), dx on x.
          * ``mismatch``: the declared residual of the vehicle against (5.5)-(5.8) (the spec's
            ``[mismatch]`` table): x on x, y on channel 1, yaw (the residual of (5.8), rad/s^2,
            or of (5.7) for the kinematic model, rad/s) on channel n with gain U, because
            xi_n = U cos psi r (or U sin psi + vcy) and |U cos psi| <= U.
          * ``hold``:     the zero-order hold of the law (the spec's ``[hold]`` table): the rudder
            held since the last sample differs from the law at the present state by at most
            ``rudder_step``, which enters (5.8) as b (delta_k - delta(t)) and channel n with
            gain U |b| (U for the kinematic turn-rate control).  The step itself is checked on
            the node boxes (membership.py, step 6 of its header).
          A spec with no ``[mismatch]`` or ``[hold]`` has those terms zero, and the bounds are
          then those of the current alone, to the bit (zero terms add +0.0).
"lauv-sway": the pivot chain of pivot_chain.py, xi = (y_p, xi2, xi3), and the internal state
          v_p = v + l r (docs/reach.md, "Sway as a state"):
          * ``current``:  dy on channel 1 (y and y_p alike), dx on x, as above.
          * ``mismatch``: x on x; y on channel 1 (y_p' = y' + l cos psi r); the sway and yaw
            residuals e_v, e_r enter v_p' as e_vp = e_v + l e_r (|e_vp| <= sway + l yaw), so
            channel 2 (xi2' = xi3 + cos psi e_vp) gets sway + l yaw, and channel 3
            (xi3' = ... + phi_vp e_vp + phi_r e_r) gets S_vp (sway + l yaw) + S_r yaw with
            S_vp >= |phi_vp|, S_r >= |phi_r| over the operating box |psi| <= pi/2, |v| <=
            sway_limit, |r| <= yaw_rate_limit (:func:`sway_operating_sups`; the certifier
            checks on every box that the state stays in it).
          * ``hold``:     the held rudder enters r' as B2 (delta_k - delta(t)) and so channel 3
            as L_g xi3 (delta_k - delta) = B2 phi_r (...): gain S_r |B2|; it does not enter v_p
            (the pivot cancels it; the rounding rest |B1 + l B2| rudder_limit is added to the
            internal bound, :func:`sway_internal_bound`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TERM_NAMES = ("current", "mismatch", "hold")


@dataclass(frozen=True)
class DisturbanceTerm:
    """One named term: |w_x| <= along, |w_j| <= chain[j] on the chain channels."""

    name: str
    along: float
    chain: tuple[float, ...]

    @property
    def zero(self) -> bool:
        return self.along == 0.0 and not any(self.chain)

    def to_dict(self) -> dict:
        return {"name": self.name, "along": self.along, "chain": list(self.chain)}


@dataclass(frozen=True)
class Disturbance:
    """The terms of one closed loop, in the order ``TERM_NAMES`` (summed in that order)."""

    terms: tuple[DisturbanceTerm, ...]

    @property
    def chain_bound(self) -> np.ndarray:
        """b_j, the summed bound per chain channel (order,)."""
        total = np.array(self.terms[0].chain, dtype=float)
        for t in self.terms[1:]:
            total = total + np.array(t.chain, dtype=float)
        return total

    @property
    def along_bound(self) -> float:
        """b_x, the summed bound on the along-track channel (m/s)."""
        total = float(self.terms[0].along)
        for t in self.terms[1:]:
            total = total + float(t.along)
        return total

    def term(self, name: str) -> DisturbanceTerm:
        return next(t for t in self.terms if t.name == name)

    def to_dict(self) -> dict:
        return {"channels": {"along": "x (5.5), m/s",
                             "chain": [f"xi{j + 1}'" for j in range(len(self.terms[0].chain))]},
                "terms": [t.to_dict() for t in self.terms],
                "chain_bound": self.chain_bound.tolist(), "along_bound": self.along_bound}


def yaw_channel_gain(model) -> float:
    """Gain of a residual of the last equation ((5.8) or (5.7)) on the last chain channel: U."""
    return float(model.U)


def hold_channel_gain(model) -> float:
    """Gain of a held-control error on the last chain channel: U |b| ("lauv-yaw", the rudder
    enters (5.8) as b delta) or U ("kinematic", the turn rate is the control)."""
    return float(model.U * abs(model.b)) if model.kind == "lauv-yaw" else float(model.U)


def sway_operating_sups(model) -> tuple[float, float]:
    """(S_vp, S_r): bounds of |phi_vp| and |phi_r| (pivot_chain.pivot_terms) over the operating
    box |psi| <= pi/2, |v| <= sway_limit, |r| <= yaw_rate_limit of a "lauv-sway" model:
        phi_vp = cos psi (alpha + 2 Qv |v|) - sin psi r,          alpha, Qv <= 0
        phi_r  = cos psi (U_e + 2 Qr |r| - 2 l Qv |v|) - v_p sin psi,   Qr <= 0,
    so |phi_vp| <= |alpha| + 2 |Qv| v_max + r_max and |phi_r| <= max(|U_e - 2 |Qr| r_max|,
    U_e + 2 l |Qv| v_max) + v_max + l r_max; rounded up by a relative 1e-12."""
    from hybridverify.reach.pivot_chain import PivotCoefficients
    k = PivotCoefficients.of(model)
    if not (k.alpha <= 0.0 and k.Qv <= 0.0 and k.Qr <= 0.0):
        raise ValueError("the operating-box sups assume alpha, Qv, Qr <= 0 (damped rows)")
    if not k.l > 0.0:
        raise ValueError(f"the operating-box sups assume a pivot length l = -B1/B2 > 0 "
                         f"(got {k.l}): the LAUV's rudder rows; another vehicle needs "
                         f"|phi_r| bounded with l < 0")
    vm, rm = float(model.sway_limit), float(model.yaw_rate_limit)
    s_vp = abs(k.alpha) + 2.0 * abs(k.Qv) * vm + rm
    s_r = max(abs(k.U_e - 2.0 * abs(k.Qr) * rm), k.U_e + 2.0 * k.l * abs(k.Qv) * vm) \
        + vm + k.l * rm
    return s_vp * (1.0 + 1e-12), s_r * (1.0 + 1e-12)


def sway_internal_bound(model) -> float:
    """Bound of the input e_vp of the internal state v_p of "lauv-sway" (m/s^2): the sway and
    yaw residuals e_v + l e_r plus the rudder's rounding rest |B1 + l B2| rudder_limit."""
    from hybridverify.reach.pivot_chain import PivotCoefficients
    k = PivotCoefficients.of(model)
    _, _, msway, myaw = model.mismatch
    return float(msway + k.l * myaw + abs(k.b_vp) * model.control_limit)


def _sway_terms(model) -> Disturbance:
    s_vp, s_r = sway_operating_sups(model)
    from hybridverify.reach.pivot_chain import PivotCoefficients
    k = PivotCoefficients.of(model)
    lateral = float(model.bound[0] if model.ball else model.bound[1])
    cur = DisturbanceTerm("current", float(model.bound[0]), (lateral, 0.0, 0.0))
    mx, my, msway, myaw = model.mismatch
    evp = sway_internal_bound(model)
    mis = DisturbanceTerm("mismatch", float(mx), (float(my), evp, s_vp * evp + s_r * myaw))
    step = model.hold_rudder_step if model.hold_period else 0.0
    hold = DisturbanceTerm("hold", 0.0, (0.0, 0.0, s_r * abs(k.b2) * step))
    return Disturbance((cur, mis, hold))


def disturbance_terms(model, order: int) -> Disturbance:
    """The named terms of a :class:`~hybridverify.reach.dynamics.DockingModel` (module
    docstring).  The current's lateral bound is bound[1] for a box, the radius for a disk."""
    if model.kind == "lauv-sway":
        return _sway_terms(model)
    lateral = float(model.bound[0] if model.ball else model.bound[1])
    cur = DisturbanceTerm("current", float(model.bound[0]),
                          (lateral,) + (0.0,) * (order - 1))
    mx, my, myaw = model.mismatch
    mis = DisturbanceTerm("mismatch", float(mx),
                          (float(my),) + (0.0,) * (order - 2) + (yaw_channel_gain(model) * myaw,))
    step = model.hold_rudder_step if model.hold_period else 0.0
    hold = DisturbanceTerm("hold", 0.0,
                           (0.0,) * (order - 1) + (hold_channel_gain(model) * step,))
    return Disturbance((cur, mis, hold))
