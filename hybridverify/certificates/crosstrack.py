"""Cross-track sliding-mode law (5.16)-(5.29) as pure functions on floats *or CasADi symbols*.

The maneuver layer's ``hybridverify.control.cross_track`` owns the Follow Track maneuver; its
functions work on floats only (``math``), while the interval check of the sliding condition
needs the law as a CasADi expression.  This module is that law, written with the same
conventions so that the two agree (``tests/certificates/test_crosstrack.py`` compares them
point by point when the maneuver module is present) and can be swapped:

* psi_trk = atan2(dY, dX) (5.16); psi_cte = psi - psi_trk + beta, beta = atan2(v, u) (5.17),
  with (u, v) the velocity relative to the water (the thesis' literal reading);
* eps = d sin(delta_p) (5.20)-(5.21), positive to *port* of the track: on a track along +x,
  eps = -y;
* eps' = -U sin(psi_cte), eps'' = -U r cos(psi_cte) (beta' neglected), U = |(u, v)|; the
  printed signs of these derivatives do not follow from the printed definitions;
* sigma = eps'' + lambda1 eps' + lambda2 eps
        = -U r cos(psi_cte) - lambda1 U sin(psi_cte) + lambda2 eps                (5.22), (5.29)
* sigma' = -eta tanh(sigma/phi) (5.23) with r' = a1 r + a2 v + b delta (5.24) gives
  delta = [-U cos (a1 r + a2 v) + U r^2 sin + lambda1 eps'' + lambda2 eps'
           + eta tanh(sigma/phi)] / (U b cos)                                     (5.28)
  and delta = 0 where U b cos(psi_cte) vanishes (float inputs only).

(a1, a2, b) are the yaw row of the steering model (5.24)-(5.27) derived from the 6-DOF
parameters at the current surge u: a1, a2 are affine in u and b is proportional to u |u|
(:func:`yaw_coefficients` builds them from :func:`~hybridverify.vehicles.steering_subsystem`
at u = 0 and u = 1, which the tests check against other speeds).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hybridverify.control.cross_track import CrossTrackGains  # the maneuver layer's gains
from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.linear import steering_subsystem
from hybridverify.vehicles.scalar import Scalar


@dataclass(frozen=True)
class YawCoefficients:
    """a1(u) = a1_0 + a1_1 u, a2(u) = a2_0 + a2_1 u, b(u) = b_1 u |u| (5.24)-(5.27)."""

    a1_0: float
    a1_1: float
    a2_0: float
    a2_1: float
    b_1: float

    def at(self, u: Scalar) -> tuple[Scalar, Scalar, Scalar]:
        return (self.a1_0 + self.a1_1 * u, self.a2_0 + self.a2_1 * u, self.b_1 * u * S.fabs(u))

    def to_dict(self) -> dict:
        return {k: float(getattr(self, k)) for k in ("a1_0", "a1_1", "a2_0", "a2_1", "b_1")}


def yaw_coefficients(lauv: LAUV) -> YawCoefficients:
    """The yaw row of the 6-DOF-derived steering model as functions of the surge."""
    s0, s1 = steering_subsystem(lauv, 0.0), steering_subsystem(lauv, 1.0)
    return YawCoefficients(float(s0.A[1, 1]), float(s1.A[1, 1] - s0.A[1, 1]),
                           float(s0.A[1, 0]), float(s1.A[1, 0] - s0.A[1, 0]),
                           float(s1.B[1, 0]))


def track_angle(wp_prev: tuple[float, float], wp_next: tuple[float, float]) -> float:
    """psi_trk (5.16)."""
    return float(np.arctan2(wp_next[1] - wp_prev[1], wp_next[0] - wp_prev[0]))


def crosstrack_error(x: Scalar, y: Scalar, waypoint: tuple[float, float],
                     psi_trk: float) -> Scalar:
    """eps = d sin(delta_p) (5.20)-(5.21) = (Y_w - y) cos psi_trk - (X_w - x) sin psi_trk."""
    return ((waypoint[1] - y) * math.cos(psi_trk) - (waypoint[0] - x) * math.sin(psi_trk))


def heading_error(psi: Scalar, psi_trk: float, u: Scalar, v: Scalar) -> Scalar:
    """psi_cte = psi - psi_trk + atan2(v, u) (5.17), wrapped to [-pi, pi]."""
    return S.wrap(psi - psi_trk + S.atan2(v, u))


def speed(u: Scalar, v: Scalar) -> Scalar:
    """U = |(u, v)|, the speed in (5.22)-(5.29)."""
    return S.sqrt(u * u + v * v)


def surface(eps: Scalar, psi_cte: Scalar, r: Scalar, U: Scalar,
            gains: CrossTrackGains) -> Scalar:
    """sigma (5.29) = -U r cos(psi_cte) - lambda1 U sin(psi_cte) + lambda2 eps."""
    return -U * r * S.cos(psi_cte) - gains.lambda1 * U * S.sin(psi_cte) + gains.lambda2 * eps


def rudder(eps: Scalar, psi_cte: Scalar, r: Scalar, v: Scalar, U: Scalar,
           yaw: tuple[Scalar, Scalar, Scalar], gains: CrossTrackGains) -> Scalar:
    """The unsaturated cross-track rudder (5.28); zero when U b cos(psi_cte) ~ 0 (floats)."""
    a1, a2, b = yaw
    c, s = S.cos(psi_cte), S.sin(psi_cte)
    den = U * b * c
    if isinstance(den, float) and (abs(den) <= 1e-6 or abs(c) <= 1e-6):
        return 0.0
    sigma = surface(eps, psi_cte, r, U, gains)
    eps_d, eps_dd = -U * s, -U * r * c
    num = (-U * c * (a1 * r + a2 * v) + U * r * r * s + gains.lambda1 * eps_dd
           + gains.lambda2 * eps_d + gains.eta * S.tanh(sigma / gains.phi))
    return num / den
