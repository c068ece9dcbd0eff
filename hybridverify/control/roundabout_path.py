"""The roundabout's predicted path: does circling the ROV from this pose keep clear of D?

A full-rudder turn that clears D (:func:`~hybridverify.control.start_zones.
turning_circle_clearance`) says only that the *first turn* of the roundabout keeps out of D.
The roundabout then follows its gradient lines round the ROV (section 5.8.1, (5.30)-(5.32)),
and all the while the water drifts past the ROV.  With the drift along the dock axis towards
the ROV (a current against the ROV's surge: 0.55 m/s in the ROV frame at 0.25 m/s against an
ROV at 0.3 m/s) a start ahead of the ROV is carried 10 m towards it during one full turn, and
what matters is the whole path, not the first circle (docs/maneuvers.md, "Start zones").

:func:`roundabout_path_clearance` predicts the path the roundabout maneuver
(:class:`~hybridverify.control.roundabout.RoundaboutManeuver`) flies from a pose, on the
kinematic model of :func:`~hybridverify.control.start_zones.los_path_clearance`, with the
maneuver's own heading logic (the same functions, so the prediction follows the maneuver):

* the gradient of :func:`~hybridverify.control.roundabout.geometric_gradient` on the way round
  of :func:`~hybridverify.control.roundabout.circulation_for`, flown through the water at the
  roundabout's surge with the crab of :func:`~hybridverify.control.maneuver.velocity_command`;
* within ``turn_away_range`` the turn away from the ROV
  (:func:`~hybridverify.control.maneuver.turn_away_heading`), and the first turn on a clear
  side (:func:`~hybridverify.control.start_zones.clear_turn_heading`), during which the way
  round follows the side of the symmetry axis the LAUV is on;
* the heading turns towards the command at most u / R(u) (the full-rudder turn of
  :class:`~hybridverify.control.start_zones.TurnModel`, after its advance); the LAUV moves
  with its water velocity plus the drift of the water past the ROV, over the whole path;
* once the maneuver would be done (out of D, the line to the goal clear of the tangent circle,
  past the ROV on the goal's side) the path goes on as the line-of-sight path to the goal
  (:func:`~hybridverify.control.start_zones.los_path_clearance`), which the supervisor flies
  next.

Everything is in the ROV frame (x forward, y to starboard); plain floats where it runs often.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hybridverify.control.maneuver import turn_away_heading, velocity_command
from hybridverify.control.roundabout import (RoundaboutParams, circulation_for,
                                             geometric_gradient, segment_clears_circle)
from hybridverify.control.start_zones import (RADIUS_BAND, TURN_MODEL, TurnModel,
                                              clear_turn_heading, los_path_clearance,
                                              radius_band_models, segment_distance)
from hybridverify.vehicles.kinematics import wrap_angle

__all__ = ["roundabout_path_clearance"]


def roundabout_path_clearance(position: Sequence[float], psi: float, surge: float,
                              goal: Sequence[float], drift: Sequence[float],
                              params: RoundaboutParams, *, los_speed: float,
                              model: TurnModel = TURN_MODEL, radius_band: float = RADIUS_BAND,
                              max_surge: float = 2.0, dt: float = 0.25, horizon: float = 150.0,
                              gain: float = 1.0, surge_lag: float = 1.0) -> float:
    """Clearance to D (distance from the ROV-frame origin less ``params.safety_radius``;
    negative: the path enters D) of the roundabout path from the pose to ``goal`` and on as
    the line-of-sight path (module docstring), the worst over the turning radius scaled by
    1 - ``radius_band``, 1 and 1 + ``radius_band`` (:data:`~hybridverify.control.
    start_zones.RADIUS_BAND`: the model's error, and the path's branches).

    ``surge``: the LAUV's surge through the water now; ``params``: the roundabout's (its
    surge through the water, ``surge_frame = "water"``, tangent clearance, turn-away range,
    ``clear_turns``); ``los_speed``: the LOS maneuver's speed relative to the ROV, for the
    rest of the path; ``drift``: the water past the ROV.  Steps of ``dt`` up to ``horizon``
    seconds; the heading follows the command at ``gain`` times the error, at most u / R(u);
    the surge follows its command with the time constant ``surge_lag``.  A path that is not
    done within the horizon gives the clearance so far less the distance still to go to the
    goal, so that it never passes a margin (the roundabout would never hand over).
    """
    return min(_path_clearance(position, psi, surge, goal, drift, params, los_speed, m,
                               max_surge, dt, horizon, gain, surge_lag)
               for m in radius_band_models(model, radius_band))


def _path_clearance(position: Sequence[float], psi: float, surge: float,
                    goal: Sequence[float], drift: Sequence[float], params: RoundaboutParams,
                    los_speed: float, model: TurnModel, max_surge: float, dt: float,
                    horizon: float, gain: float, surge_lag: float) -> float:
    """:func:`roundabout_path_clearance` for one turn model."""
    p = params
    radius = float(p.safety_radius)
    x, y = float(position[0]), float(position[1])
    g = np.asarray(goal, dtype=float)[:2]
    w = np.asarray(drift, dtype=float)[:2]
    wx, wy = float(w[0]), float(w[1])
    u = float(surge)
    relax = min(1.0, dt / surge_lag) if surge_lag > 0 else 1.0
    circulation = {"clockwise": 1, "counterclockwise": -1}.get(p.circulation)
    if circulation is None:
        circulation = circulation_for((x, y), g, psi)
    side: int | None = None
    aligned = not p.clear_turns
    best = math.hypot(x, y)
    travelled = 0.0
    t = 0.0
    while t < horizon:
        pos = np.array([x, y])
        dist = math.hypot(x, y)
        done = dist >= radius and segment_clears_circle(pos, g, radius + p.clearance)
        if p.behind:
            done = done and float(pos @ g) > 0.0
        if done:
            rest = los_path_clearance((x, y), psi, u, g, los_speed, w, radius, model=model,
                                      radius_band=0.0, max_surge=max_surge)
            return min(best - radius, rest)
        if not aligned and p.circulation == "auto":
            circulation = circulation_for(pos, g, psi)   # as the maneuver: the side it is on
        grad = geometric_gradient(pos, g, circulation, radius, p.clearance)
        command, surge_cmd = velocity_command(grad.direction, p.surge, w, frame=p.surge_frame,
                                              compensate_drift=p.compensate_drift,
                                              max_surge=max_surge, fallback_heading=psi)
        if dist < p.turn_away_range:
            command = turn_away_heading(psi, command, pos)
        if not aligned:
            command, side = clear_turn_heading(psi, command, pos, u, radius, model=model,
                                               drift=w, side=side)
            aligned = side is None
        u += (surge_cmd - u) * relax
        if travelled >= model.advance:
            limit = u / model.radius(u) * dt
            psi = wrap_angle(psi + min(max(gain * wrap_angle(command - psi) * dt, -limit),
                                       limit))
        c, s = math.cos(psi), math.sin(psi)
        nx, ny = x + (u * c + wx) * dt, y + (u * s + wy) * dt
        best = min(best, segment_distance(x, y, nx, ny))
        travelled += u * dt
        x, y = nx, ny
        t += dt
    return best - radius - math.hypot(float(g[0]) - x, float(g[1]) - y)
