"""Maneuver 2, follow track: the cross-track sliding-mode rudder law (section 5.7, (5.16)-(5.29)).

Definitions (as printed):

    psi_trk = atan2(Y_wpt(i) - Y_wpt(i-1), X_wpt(i) - X_wpt(i-1))               (5.16)
    psi_cte = psi - psi_trk + beta,   tan(beta) = v / U,  wrapped to +/-180 deg   (5.17)
    eps     = d sin(delta_p),  delta_p = -psi_trk + atan2(Y_wpt(i) - y, X_wpt(i) - x)  (5.20)-(5.21)

so eps = (Y_wpt - y) cos psi_trk - (X_wpt - x) sin psi_trk is the distance of the vehicle from
the track line, positive when the vehicle is to *port* of the track (the -y side when the
track runs along +x).

Signs settled by physics (the thesis' derivatives do not follow from its definitions).  With
psi_cte as in (5.17), psi_cte is the course relative to the track, psi_cte' = r (+ beta'), and
a course to starboard of the track (psi_cte > 0) moves the vehicle to starboard, so

    eps'   = -U sin(psi_cte)              (the thesis prints +U sin psi_cte)
    eps''  = -U r cos(psi_cte)            (beta' neglected, as in the thesis)
    eps''' = -U r' cos(psi_cte) + U r^2 sin(psi_cte).

The surface (5.22) sigma = eps'' + lambda1 eps' + lambda2 eps is then

    sigma = -U r cos(psi_cte) - lambda1 U sin(psi_cte) + lambda2 eps               (5.29)*

(the thesis prints +lambda1 U sin psi_cte: with (5.17) as printed that surface has
eps'' - lambda1 eps' + lambda2 eps = 0 on it, which is unstable), and imposing
sigma' = -eta tanh(sigma/phi) (5.23) with r' = a1 r + a2 v + b delta_r (5.24) gives

    delta_r = [ -U cos(psi_cte)(a1 r + a2 v) + U r^2 sin(psi_cte) + lambda1 eps''
                + lambda2 eps' + eta tanh(sigma/phi) ] / (U b cos(psi_cte))          (5.28)*

i.e. (5.28) with the signs of its U r^2 sin and lambda2 terms reversed.  b comes from the
vehicle (b < 0 for the LAUV: positive rudder turns to port), so no sign is hard-coded: the law
is correct for either rudder convention.  ``tests/control/test_cross_track.py`` checks
sigma' = -eta tanh(sigma/phi) on the linear model and convergence on the 6-DOF model.

a1, a2 and b are the yaw row of the steering model (5.38) derived from the LAUV's 6-DOF
parameters at the current surge (:func:`yaw_model`); they include the lift and Munk terms that
(5.25)-(5.27) omit.

Side slip.  ``sideslip = "rov_frame"`` (default) takes u, v as the body-axis components of the
LAUV's velocity *relative to the ROV frame* (water-relative velocity plus the drift of the water
past the ROV): then eps' = -U sin(psi_cte) holds exactly under a constant current and the
steady cross-track error is zero.  ``sideslip = "water"`` is the thesis' literal reading (the
sway relative to the water): under a cross current of speed V_c the vehicle then settles at
eps = -lambda1 V_c / lambda2 off the track (downstream), which is what the offset compensation
(5.11)/(6.12) cancels when k = lambda1 / lambda2.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from hybridverify.control.autopilot import References
from hybridverify.control.los import WaypointTracker, los_heading, resolve_waypoints
from hybridverify.control.maneuver import (ManeuverBase, ManeuverContext, ManeuverOutput,
                                           velocity_command)
from hybridverify.control.params import choice, number, validate_fields, waypoint_list
from hybridverify.vehicles.kinematics import wrap_angle
from hybridverify.vehicles.lauv import LAUV


@dataclass(frozen=True)
class CrossTrackGains:
    """lambda1, lambda2 (surface (5.22)), eta (reaching rate, m/s^3), phi (boundary layer,
    m/s^2) of the cross-track law (5.23), (5.28)."""

    lambda1: float = number(1.0, gt=0.0, doc="weight of eps' in the surface (5.22) (1/s)")
    lambda2: float = number(0.25, gt=0.0, doc="weight of eps in the surface (5.22) (1/s^2)")
    eta: float = number(0.3, gt=0.0, doc="reaching rate of (5.23) (m/s^3)")
    phi: float = number(0.05, gt=0.0, doc="boundary layer of (5.23) (m/s^2)")

    def __post_init__(self) -> None:
        validate_fields(self)

    def to_dict(self) -> dict:
        return {"lambda1": float(self.lambda1), "lambda2": float(self.lambda2),
                "eta": float(self.eta), "phi": float(self.phi)}


@dataclass(frozen=True)
class YawModel:
    """r' = a1 r + a2 v + b delta_r (5.24)."""

    a1: float
    a2: float
    b: float


def yaw_model(lauv: LAUV, surge: float) -> YawModel:
    """a1, a2, b of (5.24)-(5.27): the yaw row of the steering model (5.38) at this surge,
    derived from the 6-DOF parameters (:func:`hybridverify.vehicles.steering_subsystem`).

    Evaluated at every control sample, so the yaw row is written out here: the inertia matrix
    of (5.38) is diagonal, so row 1 of M^-1 N is M^-1[1, 1] times row 1 of N, the same numbers
    (``tests/control/test_cross_track_speed.py`` checks it against the subsystem).
    """
    U0 = float(surge)
    inv = _yaw_inertia_inverse(lauv)
    return YawModel(a1=inv * (lauv.N_r + lauv.N_ur * U0),
                    a2=inv * (lauv.N_v + lauv.N_uv * U0 - (lauv.m22 - lauv.m11) * U0),
                    b=inv * (lauv.N_uudr * U0 * abs(U0)))


@lru_cache(maxsize=64)
def _yaw_inertia_inverse(lauv: LAUV) -> float:
    """M^-1[1, 1] of the steering model's inertia matrix, as steering_subsystem computes it."""
    Mv = np.array([[lauv.m22, 0.0], [0.0, lauv.m66]])
    inv = np.linalg.inv(Mv)
    if inv[1, 0] != 0.0:
        raise ValueError("the steering inertia matrix is not diagonal")
    return float(inv[1, 1])


def track_angle(previous: Sequence[float], waypoint: Sequence[float]) -> float:
    """psi_trk (5.16); ValueError for a zero-length track."""
    dx = float(waypoint[0]) - float(previous[0])
    dy = float(waypoint[1]) - float(previous[1])
    if math.hypot(dx, dy) < 1e-9:
        raise ValueError("a track needs two distinct waypoints")
    return math.atan2(dy, dx)


def sideslip(u: float, v: float) -> float:
    """beta with tan(beta) = v / u (5.17), as atan2 so that psi + beta is the course; 0 at rest."""
    if math.hypot(u, v) < 1e-9:
        return 0.0
    return math.atan2(float(v), float(u))


def cross_track_heading_error(psi: float, psi_trk: float, beta: float) -> float:
    """psi_cte = psi - psi_trk + beta (5.17), wrapped to [-pi, pi)."""
    return wrap_angle(float(psi) - float(psi_trk) + float(beta))


def cross_track_error(position: Sequence[float], waypoint: Sequence[float],
                      psi_trk: float) -> float:
    """eps = d sin(delta_p) (5.18)-(5.21); positive to port of the track; 0 on the waypoint."""
    dx = float(waypoint[0]) - float(position[0])
    dy = float(waypoint[1]) - float(position[1])
    d = math.hypot(dx, dy)
    if d < 1e-12:
        return 0.0
    delta_p = wrap_angle(-psi_trk + math.atan2(dy, dx))
    return d * math.sin(delta_p)


def cross_track_surface(eps: float, psi_cte: float, r: float, U: float, lambda1: float,
                        lambda2: float) -> float:
    """sigma = eps'' + lambda1 eps' + lambda2 eps (5.22), (5.29)* with the signs of the module
    docstring: -U r cos(psi_cte) - lambda1 U sin(psi_cte) + lambda2 eps."""
    return (-U * r * math.cos(psi_cte) - lambda1 * U * math.sin(psi_cte) + lambda2 * eps)


def cross_track_rudder(eps: float, psi_cte: float, r: float, v: float, U: float,
                       model: YawModel, gains: CrossTrackGains = CrossTrackGains(),
                       tolerance: float = 1e-6) -> tuple[float, float]:
    """(delta_r, sigma) from the cross-track sliding-mode law (5.28)* (unsaturated).

    The command is zero where (5.28) is undefined: cos(psi_cte) = 0 (vehicle square to the
    track, a transient condition, section 5.7), zero speed U = 0, or no rudder authority b = 0
    (zero surge through the water), all judged by |U b cos(psi_cte)| <= ``tolerance``.
    """
    c, s = math.cos(psi_cte), math.sin(psi_cte)
    sigma = cross_track_surface(eps, psi_cte, r, U, gains.lambda1, gains.lambda2)
    den = U * model.b * c
    if abs(c) <= tolerance or abs(den) <= tolerance:
        return 0.0, sigma
    eps_d = -U * s
    eps_dd = -U * r * c
    num = (-U * c * (model.a1 * r + model.a2 * v) + U * r * r * s + gains.lambda1 * eps_dd
           + gains.lambda2 * eps_d + gains.eta * math.tanh(sigma / gains.phi))
    return num / den, sigma


@dataclass(frozen=True)
class FollowTrackParams:
    """Parameters of the follow-track maneuver (sections 5.7, 5.12.1)."""

    waypoints: str | tuple = waypoint_list("final", doc="track waypoints (ROV frame)")
    lambda1: float = number(1.0, gt=0.0, doc="lambda1 of (5.22) (1/s)")
    lambda2: float = number(0.25, gt=0.0, doc="lambda2 of (5.22) (1/s^2)")
    eta: float = number(0.3, gt=0.0, doc="eta of (5.23) (m/s^3)")
    phi: float = number(0.05, gt=0.0, doc="boundary layer phi of (5.23) (m/s^2)")
    sideslip: str = choice("rov_frame", ("rov_frame", "water"), doc="velocity used in (5.17)")
    capture_angle: float = number(1.2, gt=0.0, le=math.pi,
                                  doc="|psi_cte| above which LOS steers instead (rad)")
    watch_radius: float = number(2.0, ge=0.0, doc="R_w (m)")
    s_min: float = number(0.0, doc="S_min (m)")
    surge: float = number(1.5, ge=0.0, doc="speed for waypoints without their own (m/s)")
    surge_frame: str = choice("rov", ("rov", "water"), doc="surge relative to ROV or water")
    depth: float | None = number(None, optional=True, doc="ROV-frame depth; None: waypoint z")

    def __post_init__(self) -> None:
        validate_fields(self)

    @cached_property
    def gains(self) -> CrossTrackGains:
        """The law's gains (made once: they are read at every control sample)."""
        return CrossTrackGains(self.lambda1, self.lambda2, self.eta, self.phi)


class FollowTrackManeuver(ManeuverBase):
    """Maneuver 2 (section 5.7): track the line between consecutive waypoints.

    The tracks are waypoint 0 -> 1, 1 -> 2, ... ("a line between two prescribed points");
    with a single waypoint the track runs from where the vehicle starts.  Tracks switch by the
    rule of section 5.6.  While |psi_cte| exceeds ``capture_angle`` (the vehicle points
    away from the track) the heading autopilot steers at the active waypoint by LOS (5.12),
    the combination the thesis describes; inside it the rudder comes from (5.28)*.
    """

    name = "follow_track"
    signal_names = ("waypoint_index", "cross_track_error", "psi_cte", "sigma", "captured",
                    "rudder_cmd")

    params_type = FollowTrackParams

    def reset(self) -> None:
        self.tracker = None

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        xy, psi = ctx.xy, ctx.psi   # one copy of the position for the whole sample (read only)
        if self.tracker is None:
            wps = resolve_waypoints(p.waypoints, ctx, self.name)
            self.tracker = WaypointTracker(wps, xy, p.watch_radius, p.s_min,
                                           start_index=1 if len(wps) > 1 else 0)
        tr = self.tracker
        tr.update(xy)
        done = tr.finished
        index = min(tr.index, len(tr.waypoints) - 1)
        wp = tr.waypoints[index]
        prev = tr.previous_xy(index)
        try:
            psi_trk = track_angle(prev, wp.xy)
        except ValueError:
            psi_trk = los_heading(xy, wp.xy, fallback=psi)
        speed = p.surge if wp.surge is None else wp.surge
        depth = wp.z if p.depth is None else p.depth
        # velocity used for the side slip (5.17) and U
        if p.sideslip == "rov_frame":
            vx, vy = float(ctx.velocity[0]), float(ctx.velocity[1])
            cp, sp = math.cos(psi), math.sin(psi)
            u_b, v_b = cp * vx + sp * vy, -sp * vx + cp * vy
        else:
            u_b, v_b = float(ctx.nu_auv[0]), float(ctx.nu_auv[1])
        U = math.hypot(u_b, v_b)
        beta = sideslip(u_b, v_b)
        psi_cte = cross_track_heading_error(psi, psi_trk, beta)
        eps = cross_track_error(xy, wp.xy, psi_trk)
        r = float(ctx.nu_auv[5])
        model = yaw_model(self.vehicle, float(ctx.nu_auv[0]))
        direction = np.array([math.cos(psi_trk), math.sin(psi_trk)])
        _, surge = velocity_command(direction, speed, ctx.drift, frame=p.surge_frame,
                                    compensate_drift=False, max_surge=self.vehicle.max_speed)
        captured = abs(psi_cte) <= p.capture_angle
        if captured:
            rudder, sigma = cross_track_rudder(eps, psi_cte, r, float(ctx.nu_auv[1]), U,
                                               model, p.gains)
            refs = References(psi=ctx.earth_heading(psi_trk), depth=ctx.earth_depth(depth),
                              surge=surge, rudder=rudder)
        else:
            sigma = math.nan
            rudder = math.nan
            psi_los = los_heading(xy, wp.xy, fallback=psi_trk)
            refs = References(psi=ctx.earth_heading(psi_los), depth=ctx.earth_depth(depth),
                              surge=surge)
        signals = {
            "waypoint_index": float(tr.index),
            "cross_track_error": eps,
            "psi_cte": psi_cte,
            "sigma": sigma,
            "captured": 1.0 if captured else 0.0,
            "rudder_cmd": rudder,
        }
        return ManeuverOutput(refs, done, signals)


__all__ = ["CrossTrackGains", "YawModel", "yaw_model", "track_angle", "sideslip",
           "cross_track_heading_error", "cross_track_error", "cross_track_surface",
           "cross_track_rudder", "FollowTrackParams", "FollowTrackManeuver"]
