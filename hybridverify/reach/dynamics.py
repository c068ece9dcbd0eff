"""The docking reach model (5.5)-(5.8) in continuous time, in the ROV body frame.

Syntax:   model = DockingModel.from_spec(spec); model.rhs(state, control, deviation)
State:    [x, y, psi, r] ("lauv-yaw", (5.5)-(5.8)) or [x, y, psi] ("kinematic", the reduced
          3-state problem with the turn rate as the control)
Dynamics: x'   = U cos(psi) + ucx + dx - u_rov                                     (5.5)
          y'   = U sin(psi) + vcy + dy                                             (5.6)
          psi' = r                                                                 (5.7)
          r'   = a r + c |r| r + b delta,   |delta| <= rudder limit                (5.8)
          U is the surge relative to the water (held constant, section 5.4.2; sway neglected),
          u_rov the ROV's speed over ground along its own x axis, (ucx, vcy) the nominal current
          and (dx, dy) the adversarial deviation, both in the ROV frame.  The thesis' (5.5)-(5.6)
          are the Euler steps of these equations with the ROV at rest.
Target:   d = sqrt(x^2 + y^2 + k psi^2) <= rho                                     (5.10)
The coefficients (a, c, b) come from :func:`hybridverify.vehicles.steering_rate_model`, never
from a second set of constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.vehicles import LAUV, steering_rate_model

KINDS = ("lauv-yaw", "kinematic")


def wrap_heading(psi):
    """A heading (number or array, rad) wrapped to [-pi, pi] by atan2(sin psi, cos psi).

    Headings already in [-pi, pi] are returned unchanged (so wrapping is idempotent); the others
    go through sin and cos, whose argument reduction is exact for any finite float, where
    ``np.mod(psi + pi, 2 pi)`` loses the heading for |psi| above about 1e12
    (docs/reach.md, "Inputs at the edges").
    """
    p = np.asarray(psi, dtype=float)
    out = np.where(np.abs(p) <= np.pi, p, np.arctan2(np.sin(p), np.cos(p)))
    return float(out) if out.ndim == 0 else out


def steady_turn_rate(a: float, c: float, b: float, delta: float) -> float:
    """The steady yaw rate of (5.8) at a constant rudder |delta|: a r + c r|r| + b delta = 0."""
    g = abs(b * delta)
    if c == 0:
        return g / -a
    # c r^2 + a r + g = 0 for r > 0, with a, c < 0
    cc, aa = -c, -a
    return (-aa + math.sqrt(aa * aa + 4.0 * cc * g)) / (2.0 * cc)


@dataclass(frozen=True)
class DockingModel:
    """The planar relative model (5.5)-(5.8) with its bounds and target (5.10)."""

    kind: str
    U: float
    u_rov: float
    a: float
    c: float
    b: float
    control_limit: float          # rudder (rad) for "lauv-yaw", turn rate (rad/s) for "kinematic"
    nominal: tuple[float, float]  # (ucx, vcy), m/s, ROV frame
    bound: tuple[float, float]    # (bx, by) half-widths of the adversarial box, m/s
    k: float
    rho: float
    ball: bool = False            # adversarial set is the disk |d| <= bound[0] instead of the box
    mismatch: tuple[float, float, float] = (0.0, 0.0, 0.0)  # declared residual bounds (x, y, yaw)
    hold_period: float | None = None   # zero-order hold of the law (s); None: continuous time
    hold_rudder_step: float = 0.0      # declared bound of |delta_k - delta(t)| under the hold

    @property
    def n(self) -> int:
        return 4 if self.kind == "lauv-yaw" else 3

    @property
    def state_names(self) -> tuple[str, ...]:
        return ("x", "y", "psi", "r")[: self.n]

    @staticmethod
    def from_spec(spec, lauv: LAUV | None = None) -> "DockingModel":
        """Build the model of a :class:`ReachSpec` from the vehicle parameters."""
        lauv = lauv or LAUV()
        m = spec.model
        a, c, b = steering_rate_model(lauv, m.surge)
        rudder = lauv.fin_limit if m.rudder_limit is None else m.rudder_limit
        if m.dynamics == "lauv-yaw":
            limit = rudder
        else:
            limit = (m.turn_rate_limit if m.turn_rate_limit is not None
                     else steady_turn_rate(a, c, b, rudder))
        mis = spec.mismatch
        hold = spec.hold
        return DockingModel(kind=m.dynamics, U=m.surge, u_rov=m.rov_surge, a=a, c=c, b=b,
                            control_limit=float(limit), nominal=spec.current.nominal,
                            bound=spec.current.bound, k=spec.target.k, rho=spec.target.radius,
                            ball=spec.current.shape == "ball",
                            mismatch=(0.0, 0.0, 0.0) if mis is None else mis.bounds(),
                            hold_period=None if hold is None else hold.period,
                            hold_rudder_step=0.0 if hold is None else hold.control_step)

    # -- dynamics --------------------------------------------------------------------------
    def rhs(self, state: np.ndarray, control: np.ndarray, deviation: np.ndarray) -> np.ndarray:
        """(5.5)-(5.8) for arrays of states (..., n), controls (...,) and deviations (..., 2)."""
        s = np.asarray(state, dtype=float)
        u = np.asarray(control, dtype=float)
        d = np.asarray(deviation, dtype=float)
        psi = s[..., 2]
        out = np.empty_like(s)
        out[..., 0] = self.U * np.cos(psi) + self.nominal[0] + d[..., 0] - self.u_rov
        out[..., 1] = self.U * np.sin(psi) + self.nominal[1] + d[..., 1]
        if self.kind == "lauv-yaw":
            r = s[..., 3]
            out[..., 2] = r
            out[..., 3] = self.a * r + self.c * np.abs(r) * r + self.b * u
        else:
            out[..., 2] = u
        return out

    def rhs_casadi(self, state, control, deviation):
        """The same right-hand side on CasADi symbols (for the optimal-control solves)."""
        psi = state[2]
        parts = [self.U * ca.cos(psi) + self.nominal[0] + deviation[0] - self.u_rov,
                 self.U * ca.sin(psi) + self.nominal[1] + deviation[1]]
        if self.kind == "lauv-yaw":
            r = state[3]
            parts += [r, self.a * r + self.c * ca.fabs(r) * r + self.b * control]
        else:
            parts += [control]
        return ca.vertcat(*parts)

    def distance(self, state: np.ndarray) -> np.ndarray:
        """d = sqrt(x^2 + y^2 + k psi^2) (5.10), psi wrapped to [-pi, pi] (wrap_heading)."""
        s = np.asarray(state, dtype=float)
        psi = wrap_heading(s[..., 2])
        return np.sqrt(s[..., 0] ** 2 + s[..., 1] ** 2 + self.k * psi ** 2)

    def closing_speed_range(self, heading_limit: float) -> tuple[float, float]:
        """Bounds of x' over |psi| <= heading_limit and the adversarial box."""
        bx = self.bound[0] + self.mismatch[0]
        lo = self.U * math.cos(heading_limit) + self.nominal[0] - self.u_rov - bx
        hi = self.U + self.nominal[0] - self.u_rov + bx
        return lo, hi

    def coefficients(self) -> dict[str, float]:
        """The yaw-rate model coefficients (5.8) used, for summaries."""
        return {"a": self.a, "c": self.c, "b": self.b}
