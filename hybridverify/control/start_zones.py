"""Start zones by the turning circle: where the LAUV can go from its pose without entering D.

The zones of figure 5.10 (:mod:`hybridverify.control.roundabout`) look at the position only:
the line-of-sight zone is where the straight segment to the goal (the plan's first waypoint)
clears the safety zone D.  The LAUV is not a point that turns on the spot: at full rudder it
turns with a radius of about 4.6 m at 1.5 m/s through the water and 8.7 m at 0.7 m/s
(docs/maneuvers.md, "Where physics disagrees with the thesis"), after an advance of about
0.9 m, and in the ROV frame the water drifts past it.  A start 9 m from the ROV heading across
its bow is in the line-of-sight zone, but the turn towards the goal sweeps through D.

This module gives the supervisor what it needs to classify a start by the path the LAUV will
actually fly (docs/maneuvers.md, "Start zones"); the guards are data in the problem files:

* :func:`turning_circle_clearance`: the clearance to D (distance from the ROV-frame origin
  minus the safety radius; negative inside D) of one full-rudder turn on one side, with the
  water's drift (a trochoid);
* :func:`los_path_clearance`: the clearance to D of the path the line-of-sight maneuver
  (section 5.6, pure pursuit with the surge of :func:`~hybridverify.control.maneuver.
  velocity_command`) flies from the pose to the goal, predicted on a kinematic model: turn
  rate limited by the turning radius :class:`TurnModel`, water drift added;
* :func:`clear_turn_heading`: a heading command that makes a turn on the side whose turning
  circle clears D, when the shorter way's does not (the first turn of the roundabout, move
  away and the abort escape, with ``clear_turns``).

Everything is in the ROV frame (x forward, y to starboard; headings from +x towards +y, so a
positive heading change is a turn to starboard).  Plain floats, no numpy: the supervisor reads
these at control samples.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from hybridverify.schema import number, validate_fields
from hybridverify.vehicles.kinematics import wrap_angle

STARBOARD = 1
PORT = -1


@dataclass(frozen=True)
class TurnModel:
    """The LAUV's full-rudder turn: radius R(u) = a + b / u at surge u through the water, after
    an advance (the distance flown before the rudder takes hold).

    Fitted on the 6-DOF model at +/-20 deg rudder (docs/maneuvers.md, "Start zones"):
    R = 8.65, 6.83, 5.36, 4.55 m at u = 0.7, 0.9, 1.2, 1.5 m/s, the circle's centre 0.9 m
    ahead of the start.  ``min_surge`` bounds u from below (the radius grows without bound
    as u -> 0).
    """

    a: float = number(0.97, ge=0.0, doc="constant part of the radius (m)")
    b: float = number(5.37, gt=0.0, doc="speed-dependent part of the radius (m^2/s)")
    advance: float = number(0.9, ge=0.0, doc="distance flown before the turn takes hold (m)")
    min_surge: float = number(0.5, gt=0.0, doc="surge below which the radius is taken at it")

    def __post_init__(self) -> None:
        validate_fields(self)

    def radius(self, surge: float) -> float:
        """R(u) (m)."""
        return self.a + self.b / max(float(surge), self.min_surge)

    def scaled(self, factor: float) -> "TurnModel":
        """The model with every radius times ``factor`` (the advance kept)."""
        return TurnModel(a=self.a * factor, b=self.b * factor, advance=self.advance,
                         min_surge=self.min_surge)


TURN_MODEL = TurnModel()


def turning_circle_clearance(position: Sequence[float], psi: float, surge: float, side: int,
                             safety_radius: float, model: TurnModel = TURN_MODEL,
                             drift: Sequence[float] = (0.0, 0.0), points: int = 36) -> float:
    """Clearance to D of one full-rudder turn on ``side`` (STARBOARD or PORT).

    The LAUV flies the advance straight, then a full circle of radius R(u) at the surge u
    through the water, while the water carries it with ``drift`` (the water past the ROV, in
    the ROV frame): a trochoid.  Returns the smallest distance of that path (sampled at
    ``points`` points of the circle, joined by segments) from the ROV-frame origin minus
    ``safety_radius`` (negative: the turn crosses D).  With no drift it is | |c| - R | - R_D
    for the circle's centre c.
    """
    u = max(float(surge), model.min_surge)
    r = model.radius(u)
    wx, wy = float(drift[0]), float(drift[1])
    c, s = math.cos(psi), math.sin(psi)
    t0 = model.advance / u
    px, py = float(position[0]), float(position[1])
    x0, y0 = px + (u * c + wx) * t0, py + (u * s + wy) * t0
    best = segment_distance(px, py, x0, y0)
    cx, cy = x0 - side * r * s, y0 + side * r * c
    omega = u / r
    last = (x0, y0)
    for k in range(1, points + 1):
        theta = 2.0 * math.pi * k / points
        phi = psi + side * theta
        t = theta / omega
        here = (cx + side * r * math.sin(phi) + wx * t, cy - side * r * math.cos(phi) + wy * t)
        best = min(best, segment_distance(last[0], last[1], here[0], here[1]))
        last = here
    return best - float(safety_radius)


def segment_distance(ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from the origin to the segment a-b."""
    dx, dy = bx - ax, by - ay
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 < 1e-18 else min(1.0, max(0.0, -(ax * dx + ay * dy) / n2))
    return math.hypot(ax + t * dx, ay + t * dy)


#: the turning radius of the 6-DOF LAUV against :class:`TurnModel`'s: within 5 % in steady
#: turns, up to 7 % in a turn begun while the speed autopilot slows down (docs/maneuvers.md,
#: "Start zones").  The path predictions are the worst over the radius scaled by 1 - band, 1
#: and 1 + band.  That also covers their branches: where a small change of the pose flips the
#: side of a turn or the way round, the predicted path jumps, and a supervisor that waits for
#: a clearance to pass a margin would act exactly at such a flip, where the vehicle may fly
#: either branch; the band asks that the neighbouring branch clears D too.
RADIUS_BAND = 0.08


def radius_band_models(model: TurnModel, band: float) -> list[TurnModel]:
    """The turn models of a prediction over the radius band (``band`` 0: the model alone)."""
    return [model.scaled(k) for k in sorted({1.0 - band, 1.0, 1.0 + band})]


def los_path_clearance(position: Sequence[float], psi: float, surge: float,
                       goal: Sequence[float], speed: float, drift: Sequence[float],
                       safety_radius: float, *, model: TurnModel = TURN_MODEL,
                       radius_band: float = RADIUS_BAND, max_surge: float = 2.0,
                       arrive: float = 2.0, dt: float = 0.5, horizon: float = 150.0,
                       gain: float = 1.0, surge_lag: float = 1.0) -> float:
    """Clearance to D of the line-of-sight path from the pose to ``goal``, the worst over
    the turning radius scaled by 1 - ``radius_band``, 1 and 1 + ``radius_band``
    (:data:`RADIUS_BAND`).

    The path is predicted on a kinematic model of the LOS maneuver (section 5.6, pure
    pursuit): the heading turns towards the bearing of the goal at ``gain`` times the heading
    error, at most u / R(u) (the full-rudder turn of :class:`TurnModel`, after its advance).
    The surge command is ``speed`` less the drift along the direction to the goal (``speed``
    is relative to the ROV: :func:`~hybridverify.control.maneuver.velocity_command` without
    drift compensation), clipped to [0, max_surge]; the surge through the water follows it
    from ``surge`` with the time constant ``surge_lag`` (the speed autopilot, thrust-limited),
    and the LAUV moves with its water velocity plus the ``drift`` of the water past the ROV.
    The path ends within ``arrive`` of the goal (the watch radius) or after ``horizon``
    seconds.  Returns the smallest distance of the path from the ROV-frame origin minus
    ``safety_radius`` (negative: the path enters D).
    """
    return min(_los_path(position, psi, surge, goal, speed, drift, safety_radius, m,
                         max_surge, arrive, dt, horizon, gain, surge_lag)
               for m in radius_band_models(model, radius_band))


def _los_path(position: Sequence[float], psi: float, surge: float, goal: Sequence[float],
              speed: float, drift: Sequence[float], safety_radius: float, model: TurnModel,
              max_surge: float, arrive: float, dt: float, horizon: float, gain: float,
              surge_lag: float) -> float:
    """:func:`los_path_clearance` for one turn model."""
    x, y = float(position[0]), float(position[1])
    gx, gy = float(goal[0]), float(goal[1])
    wx, wy = float(drift[0]), float(drift[1])
    u = float(surge)
    relax = min(1.0, dt / surge_lag) if surge_lag > 0 else 1.0
    best = math.hypot(x, y)
    travelled = 0.0
    t = 0.0
    while t < horizon:
        dx, dy = gx - x, gy - y
        dist = math.hypot(dx, dy)
        if dist <= arrive:
            break
        command = min(max(float(speed) - (wx * dx + wy * dy) / dist, 0.0), max_surge)
        u += (command - u) * relax
        c, s = math.cos(psi), math.sin(psi)
        if travelled >= model.advance:
            limit = u / model.radius(u) * dt
            step = gain * wrap_angle(math.atan2(dy, dx) - psi) * dt
            psi += min(max(step, -limit), limit)
        nx, ny = x + (u * c + wx) * dt, y + (u * s + wy) * dt
        best = min(best, segment_distance(x, y, nx, ny))
        travelled += u * dt
        x, y = nx, ny
        t += dt
    return best - float(safety_radius)


def clear_turn_heading(psi: float, psi_desired: float, position: Sequence[float],
                       surge: float, safety_radius: float, *, model: TurnModel = TURN_MODEL,
                       drift: Sequence[float] = (0.0, 0.0), side: int | None = None,
                       small: float = math.radians(20.0)) -> tuple[float, int | None]:
    """A heading command that turns on a side whose turning circle clears D.

    The heading autopilot turns the shorter way.  When the turn still to go exceeds ``small``
    and the shorter way's turning circle (:func:`turning_circle_clearance`) crosses D while the
    other side's is clearer, command a heading a quarter turn ahead on the other side instead
    (``drift``: the water past the ROV, as for :func:`turning_circle_clearance`).
    ``side`` is the side chosen at an earlier sample (kept until the turn is small, so that
    the rudder does not chatter between sides); returns (heading, side to remember).
    """
    e = wrap_angle(float(psi_desired) - float(psi))
    if abs(e) <= small:
        return float(psi_desired), None
    short = STARBOARD if e > 0 else PORT
    if side is None:
        here = turning_circle_clearance(position, psi, surge, short, safety_radius, model, drift)
        there = turning_circle_clearance(position, psi, surge, -short, safety_radius, model,
                                         drift)
        side = short if here >= 0.0 or here >= there else -short
    if side == short:
        return float(psi_desired), side
    return wrap_angle(float(psi) + side * math.pi / 2), side
