"""The docking reach model (5.5)-(5.8) in continuous time, in the ROV body frame.

Syntax:   model = DockingModel.from_spec(spec); model.rhs(state, control, deviation)
State:    [x, y, psi, r] ("lauv-yaw", (5.5)-(5.8)), [x, y, psi] ("kinematic", the reduced
          3-state problem with the turn rate as the control) or [x, y, psi, v, r] ("lauv-sway",
          the sway velocity v through the water as a state, below)
Dynamics: x'   = U cos(psi) + ucx + dx - u_rov                                     (5.5)
          y'   = U sin(psi) + vcy + dy                                             (5.6)
          psi' = r                                                                 (5.7)
          r'   = a r + c |r| r + b delta,   |delta| <= rudder limit                (5.8)
          U is the surge relative to the water (held constant, section 5.4.2; sway neglected),
          u_rov the ROV's speed over ground along its own x axis, (ucx, vcy) the nominal current
          and (dx, dy) the adversarial deviation, both in the ROV frame.  The thesis' (5.5)-(5.6)
          are the Euler steps of these equations with the ROV at rest.
"lauv-sway": x'   = U cos(psi) - v sin(psi) + ucx + dx - u_rov
          y'   = U sin(psi) + v cos(psi) + vcy + dy
          psi' = r
          v'   = A11 v + A12 r + B1 delta + Q11 |v| v + Q12 |r| r                  (5.37)-(5.38)
          r'   = A21 v + A22 r + B2 delta + Q21 |v| v + Q22 |r| r
          the sway and yaw rows of the steering subsystem with their quadratic damping
          (vehicles.sway_yaw_rows; with v = 0 the yaw row is (5.8)); docs/reach.md, "Sway as
          a state".
Target:   d = sqrt(x^2 + y^2 + k psi^2) <= rho                                     (5.10)
The coefficients (a, c, b) come from :func:`hybridverify.vehicles.steering_rate_model`, never
from a second set of constants.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from hybridverify.vehicles import LAUV, pivot_length, steering_rate_model, sway_yaw_rows

KINDS = ("lauv-yaw", "kinematic", "lauv-sway")
#: the state of each kind
STATE_NAMES = {"lauv-yaw": ("x", "y", "psi", "r"), "kinematic": ("x", "y", "psi"),
               "lauv-sway": ("x", "y", "psi", "v", "r")}
#: the residual channels of each kind's [mismatch] table (docs/reach.md, "Model mismatch")
MISMATCH_CHANNELS = {"lauv-yaw": ("x", "y", "yaw"), "kinematic": ("x", "y", "yaw"),
                     "lauv-sway": ("x", "y", "sway", "yaw")}
#: the operating box of "lauv-sway" when the spec gives none: |v| (m/s) and |r| (rad/s)
SWAY_LIMIT, YAW_RATE_LIMIT = 0.1, 0.3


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
    mismatch: tuple[float, ...] = (0.0, 0.0, 0.0)  # declared residual bounds, MISMATCH_CHANNELS
    #                                                 order: (x, y, yaw), or (x, y, sway, yaw)
    hold_period: float | None = None   # zero-order hold of the law (s); None: continuous time
    hold_rudder_step: float = 0.0      # declared bound of |delta_k - delta(t)| under the hold
    # "lauv-sway" only: the (5.37)-(5.38) rows (A 2x2, B 2, Q 2x2 as nested tuples), the pivot
    # length l = -B1/B2 and the operating box |v| <= sway_limit, |r| <= yaw_rate_limit
    rows_A: tuple[tuple[float, float], tuple[float, float]] | None = None
    rows_B: tuple[float, float] | None = None
    rows_Q: tuple[tuple[float, float], tuple[float, float]] | None = None
    pivot: float = 0.0
    sway_limit: float = 0.0
    yaw_rate_limit: float = 0.0

    @property
    def n(self) -> int:
        return len(STATE_NAMES[self.kind])

    @property
    def state_names(self) -> tuple[str, ...]:
        return STATE_NAMES[self.kind]

    @staticmethod
    def from_spec(spec, lauv: LAUV | None = None) -> "DockingModel":
        """Build the model of a :class:`ReachSpec` from the vehicle parameters."""
        lauv = lauv or LAUV()
        m = spec.model
        a, c, b = steering_rate_model(lauv, m.surge)
        rudder = lauv.fin_limit if m.rudder_limit is None else m.rudder_limit
        if m.dynamics != "kinematic":
            limit = rudder
        else:
            limit = (m.turn_rate_limit if m.turn_rate_limit is not None
                     else steady_turn_rate(a, c, b, rudder))
        mis = spec.mismatch
        hold = spec.hold
        sway = {}
        if m.dynamics == "lauv-sway":
            rows = sway_yaw_rows(lauv, m.surge)
            sway = dict(rows_A=tuple(tuple(float(q) for q in row) for row in rows.A),
                        rows_B=tuple(float(q) for q in rows.B),
                        rows_Q=tuple(tuple(float(q) for q in row) for row in rows.Q),
                        pivot=pivot_length(lauv),
                        sway_limit=SWAY_LIMIT if m.sway_limit is None else m.sway_limit,
                        yaw_rate_limit=(YAW_RATE_LIMIT if m.yaw_rate_limit is None
                                        else m.yaw_rate_limit))
        zero = (0.0,) * len(MISMATCH_CHANNELS[m.dynamics])
        return DockingModel(kind=m.dynamics, U=m.surge, u_rov=m.rov_surge, a=a, c=c, b=b,
                            control_limit=float(limit), nominal=spec.current.nominal,
                            bound=spec.current.bound, k=spec.target.k, rho=spec.target.radius,
                            ball=spec.current.shape == "ball",
                            mismatch=zero if mis is None else mis.bounds(m.dynamics),
                            hold_period=None if hold is None else hold.period,
                            hold_rudder_step=0.0 if hold is None else hold.control_step, **sway)

    # -- dynamics --------------------------------------------------------------------------
    def _sway_rhs(self, ops, state, control, deviation) -> list:
        """The "lauv-sway" right-hand side (module docstring), one definition on any ``ops``
        (numpy or CasADi: cos, sin, fabs) for the numpy and CasADi forms."""
        psi, v, r = state[2], state[3], state[4]
        (a11, a12), (a21, a22) = self.rows_A
        b1, b2 = self.rows_B
        (q11, q12), (q21, q22) = self.rows_Q
        qv, qr = ops.fabs(v) * v, ops.fabs(r) * r
        c, s = ops.cos(psi), ops.sin(psi)
        return [self.U * c - v * s + self.nominal[0] + deviation[0] - self.u_rov,
                self.U * s + v * c + self.nominal[1] + deviation[1],
                r,
                a11 * v + a12 * r + b1 * control + q11 * qv + q12 * qr,
                a21 * v + a22 * r + b2 * control + q21 * qv + q22 * qr]

    def rhs(self, state: np.ndarray, control: np.ndarray, deviation: np.ndarray) -> np.ndarray:
        """(5.5)-(5.8) for arrays of states (..., n), controls (...,) and deviations (..., 2)."""
        s = np.asarray(state, dtype=float)
        u = np.asarray(control, dtype=float)
        d = np.asarray(deviation, dtype=float)
        if self.kind == "lauv-sway":
            parts = self._sway_rhs(_NUMPY_OPS, [s[..., i] for i in range(5)], u,
                                   [d[..., 0], d[..., 1]])
            return np.stack(np.broadcast_arrays(*parts), axis=-1)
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
        if self.kind == "lauv-sway":
            return ca.vertcat(*self._sway_rhs(ca, [state[i] for i in range(5)], control,
                                              [deviation[0], deviation[1]]))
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
        """Bounds of x' over |psi| <= heading_limit and the adversarial box (and, for
        "lauv-sway", the operating box |v| <= sway_limit)."""
        bx = self.bound[0] + self.mismatch[0]
        sway = self.sway_limit * math.sin(min(abs(heading_limit), math.pi / 2))
        lo = self.U * math.cos(heading_limit) + self.nominal[0] - self.u_rov - bx - sway
        hi = self.U + self.nominal[0] - self.u_rov + bx + sway
        return lo, hi

    def coefficients(self) -> dict[str, float]:
        """The yaw-rate model coefficients (5.8) used, for summaries."""
        out = {"a": self.a, "c": self.c, "b": self.b}
        if self.kind == "lauv-sway":
            out.update({"A": [list(r) for r in self.rows_A], "B": list(self.rows_B),
                        "Q": [list(r) for r in self.rows_Q], "pivot": self.pivot})
        return out


class _NumpyOps:
    """numpy under the CasADi names the one-definition right-hand sides use."""

    cos = staticmethod(np.cos)
    sin = staticmethod(np.sin)
    fabs = staticmethod(np.abs)


_NUMPY_OPS = _NumpyOps()
