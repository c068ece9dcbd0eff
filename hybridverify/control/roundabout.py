"""Maneuver 3, roundabout: collision avoidance by gradient lines (section 5.8.1, (5.30)-(5.34)).

The plane of the ROV frame is divided into sectors (figure 5.10) around the obstacle (the ROV,
at the origin) and the goal (the first waypoint of the motion plan, behind the ROV):

* the **safety zone**, |x_auv| < R (R = 5 m, section 6.6.3): gradient G = x/|x| (5.30), away
  from the ROV;
* the **collision-avoidance zone**: the goal is not in the direct line of sight, the ROV stands
  between the LAUV and the goal: gradient along the tangent from x_auv to the circle (5.31), on
  the side chosen by the orientation of x_auv to the symmetry axis (obstacle -> goal);
* the **line-of-sight zone**: the straight line to the goal is clear; the other maneuvers (LOS,
  follow track) take over.

Zone classification (:func:`classify_zone`) tests exactly whether the segment from the LAUV to
the goal cuts the safety circle.  The thesis bounds the avoidance zone by the two straight
lines (5.33)-(5.34) (:func:`avoidance_bounds`), which join the goal to (0, +R) and (0, -R);
they are offered as ``method = "thesis"``, restricted to the far side of the ROV (beyond the
ROV's centre as seen from the goal; without that restriction the wedge would also cover the
clear water between the goal and the ROV).

Gradient construction (:func:`geometric_gradient`).  The tangents are drawn to a circle of
radius R_c = R + clearance, so that a vehicle that follows them with some lag still stays out
of the safety circle.  Between the safety circle and the tangent circle, R <= |x| < R_c, the
gradient blends the radial direction of the safety sector and the circling direction of the
avoidance sector with the weight alpha = (|x| - R) / (R_c - R) of (5.32).  At |x| = R_c the
tangent direction is the circling direction, and where the line of sight clears the circle the
tangent passes through the goal, so the field is continuous across the sector boundaries.

The harmonic dipole variant (:func:`dipole_gradient`, section 5.8.1, Eichhorn): the ROV is a
positive line charge q, the goal a negative one (-1); the gradient is the unit field
E = q (x - x_rov)/|x - x_rov|^2 - (x - x_goal)/|x - x_goal|^2.  With q = 1 the field lines are
circles through the ROV and the goal, so a point that follows them from outside the safety
circle never enters it, but from the symmetry axis in front of the ROV the field line runs off
to infinity (a separatrix): the detour from there is unbounded.  The safety sector (5.30)
keeps its radial gradient in both variants.

The maneuver turns the gradient G into a heading and a surge through the water so that the
LAUV's motion *relative to the ROV* is along G (:func:`~hybridverify.control.maneuver.
velocity_command`): the ROV's own motion and the current are compensated.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hybridverify.control.maneuver import (ManeuverBase, ManeuverContext, ManeuverOutput,
                                           heading_references, turn_away_heading, velocity_command)
from hybridverify.control.params import choice, flag, number, point, validate_fields
from hybridverify.control.start_zones import clear_turn_heading
from hybridverify.errors import InputError
from hybridverify.vehicles.lauv import LAUV

SAFETY_RADIUS = 5.0


class Zone(enum.IntEnum):
    """Sectors of figure 5.10."""

    SAFETY = 0
    AVOIDANCE = 1
    LINE_OF_SIGHT = 2


def _vec(p: Sequence[float]) -> np.ndarray:
    return np.asarray(p, dtype=float)[:2]


def segment_clears_circle(start: Sequence[float], end: Sequence[float], radius: float,
                          center: Sequence[float] = (0.0, 0.0)) -> bool:
    """True when the segment start -> end stays at distance >= radius from ``center``."""
    a, b, c = _vec(start), _vec(end), _vec(center)
    ab = b - a
    n2 = float(ab @ ab)
    t = 0.0 if n2 < 1e-18 else min(1.0, max(0.0, float((c - a) @ ab) / n2))
    closest = a + t * ab
    return float(np.hypot(*(closest - c))) >= radius


def avoidance_bounds(x_auv: float, goal: Sequence[float], radius: float = SAFETY_RADIUS
                     ) -> tuple[float, float]:
    """(y_min, y_max) of the collision-avoidance zone at abscissa x_auv (5.33)-(5.34).

    y_max = (R - y_wp)/(-x_wp) (x_auv - x_wp) + y_wp,  y_min = (R + y_wp)/x_wp (x_auv - x_wp)
    + y_wp: the lines from the goal through (0, +R) and (0, -R).  Needs a goal behind the ROV
    (x_wp < 0).
    """
    x_wp, y_wp = float(goal[0]), float(goal[1])
    if x_wp >= 0:
        raise ValueError("(5.33)-(5.34) need a goal behind the ROV (x_wp < 0)")
    y_max = (radius - y_wp) / (-x_wp) * (x_auv - x_wp) + y_wp
    y_min = (radius + y_wp) / x_wp * (x_auv - x_wp) + y_wp
    return y_min, y_max


def classify_zone(position: Sequence[float], goal: Sequence[float],
                  radius: float = SAFETY_RADIUS, *, method: str = "exact",
                  obstacle: Sequence[float] = (0.0, 0.0)) -> Zone:
    """The sector of figure 5.10 that holds ``position`` (ROV frame).

    ``exact``: avoidance zone where the segment to the goal cuts the safety circle.
    ``thesis``: between the lines (5.33)-(5.34) and beyond the ROV as seen from the goal.
    """
    p, g, o = _vec(position), _vec(goal), _vec(obstacle)
    if float(np.hypot(*(p - o))) < radius:
        return Zone.SAFETY
    if method == "exact":
        blocked = not segment_clears_circle(p, g, radius, o)
    elif method == "thesis":
        y_min, y_max = avoidance_bounds(p[0] - o[0], g - o, radius)
        axis = o - g
        beyond = float((p - g) @ axis) > float(axis @ axis)
        blocked = beyond and y_min < p[1] - o[1] < y_max
    else:
        raise ValueError(f"unknown zone method {method!r}; expected exact or thesis")
    return Zone.AVOIDANCE if blocked else Zone.LINE_OF_SIGHT


def zone_flags(position: Sequence[float], goal: Sequence[float],
               radius: float = SAFETY_RADIUS, *, method: str = "exact") -> dict[str, bool]:
    """``in_safety_zone``, ``in_avoidance_zone``, ``in_los_zone`` (exactly one is true)."""
    zone = classify_zone(position, goal, radius, method=method)
    return {"in_safety_zone": zone is Zone.SAFETY,
            "in_avoidance_zone": zone is Zone.AVOIDANCE,
            "in_los_zone": zone is Zone.LINE_OF_SIGHT}


def circulation_for(position: Sequence[float], goal: Sequence[float],
                    heading: float | None = None,
                    obstacle: Sequence[float] = (0.0, 0.0)) -> int:
    """+1 (clockwise seen from above, z down) or -1: the shorter way round the obstacle to the
    goal, from the orientation of x_auv to the symmetry axis (section 5.8.1).  On the axis the
    heading decides (the way the vehicle already turns); without it, +1."""
    p, g, o = _vec(position) - _vec(obstacle), _vec(goal) - _vec(obstacle), _vec(obstacle)
    cross = float(p[0] * g[1] - p[1] * g[0])
    scale = float(np.hypot(*p) * np.hypot(*g))
    if scale > 0 and abs(cross) > 1e-6 * scale:
        return 1 if cross > 0 else -1
    if heading is not None:
        h = np.array([math.cos(heading), math.sin(heading)])
        c = float(p[0] * h[1] - p[1] * h[0])
        if abs(c) > 1e-9:
            return 1 if c > 0 else -1
    return 1


def tangent_direction(position: Sequence[float], radius: float, circulation: int,
                      center: Sequence[float] = (0.0, 0.0)) -> np.ndarray:
    """Unit direction from ``position`` to the tangent point of the circle (5.31) on the
    ``circulation`` side; the circling direction when the point is on or inside the circle."""
    p, c = _vec(position), _vec(center)
    rel = p - c
    d = float(np.hypot(*rel))
    phi = math.atan2(rel[1], rel[0])
    perp = circulation * np.array([-math.sin(phi), math.cos(phi)])
    if d <= radius:
        return perp
    gamma = math.acos(radius / d)
    ang = phi + circulation * gamma
    t = c + radius * np.array([math.cos(ang), math.sin(ang)])
    v = t - p
    return v / float(np.hypot(*v))


@dataclass(frozen=True)
class Gradient:
    """A gradient direction (unit, or zero at the goal), the zone it was built in and alpha."""

    direction: np.ndarray
    zone: Zone
    alpha: float


def geometric_gradient(position: Sequence[float], goal: Sequence[float], circulation: int,
                       radius: float = SAFETY_RADIUS, clearance: float = 2.0,
                       obstacle: Sequence[float] = (0.0, 0.0)) -> Gradient:
    """Gradient lines by geometrical construction (5.30)-(5.32) (see the module docstring).

    ``zone`` is the sector of the construction (with the tangent circle R + clearance for the
    line-of-sight test), not :func:`classify_zone`'s (which uses R).
    """
    p, g, o = _vec(position), _vec(goal), _vec(obstacle)
    rel = p - o
    d = float(np.hypot(*rel))
    rc = radius + clearance
    if d < radius:
        if d < 1e-9:
            to_goal = g - o
            n = float(np.hypot(*to_goal))
            direction = to_goal / n if n > 0 else np.array([-1.0, 0.0])
        else:
            direction = rel / d                                  # (5.30)
        return Gradient(direction, Zone.SAFETY, 0.0)
    if segment_clears_circle(p, g, min(rc, d), o):
        v = g - p
        n = float(np.hypot(*v))
        return Gradient(v / n if n > 1e-12 else np.zeros(2), Zone.LINE_OF_SIGHT, 1.0)
    tangent = tangent_direction(p, rc, circulation, o)          # (5.31)
    if d >= rc or clearance <= 0:
        return Gradient(tangent, Zone.AVOIDANCE, 1.0)
    alpha = (d - radius) / clearance
    blend = alpha * tangent + (1.0 - alpha) * rel / d            # (5.32)
    return Gradient(blend / float(np.hypot(*blend)), Zone.AVOIDANCE, alpha)


def dipole_gradient(position: Sequence[float], goal: Sequence[float], charge: float = 1.0,
                    radius: float = SAFETY_RADIUS,
                    obstacle: Sequence[float] = (0.0, 0.0)) -> Gradient:
    """Gradient lines of the harmonic dipole potential (section 5.8.1): unit
    E = q (x - x_rov)/|x - x_rov|^2 - (x - x_goal)/|x - x_goal|^2; radial (5.30) inside R."""
    p, g, o = _vec(position), _vec(goal), _vec(obstacle)
    rel = p - o
    d = float(np.hypot(*rel))
    if d < radius:
        return geometric_gradient(p, g, 1, radius, 0.0, o)
    to_goal = p - g
    dg2 = float(to_goal @ to_goal)
    if dg2 < 1e-18:
        return Gradient(np.zeros(2), Zone.LINE_OF_SIGHT, 1.0)
    e = charge * rel / (d * d) - to_goal / dg2
    n = float(np.hypot(*e))
    zone = Zone.LINE_OF_SIGHT if segment_clears_circle(p, g, radius, o) else Zone.AVOIDANCE
    return Gradient(e / n if n > 1e-15 else np.zeros(2), zone, 1.0)


@dataclass(frozen=True)
class RoundaboutParams:
    """Parameters of the roundabout (section 5.8.1)."""

    goal: str | tuple = point("plan", doc="goal [x, y] (ROV frame) or the plan's first waypoint")
    safety_radius: float = number(SAFETY_RADIUS, gt=0.0, doc="R (m)")
    clearance: float = number(2.0, ge=0.0, doc="tangent circle radius minus R (m)")
    method: str = choice("geometric", ("geometric", "dipole"), doc="gradient construction")
    charge: float = number(1.0, gt=0.0, doc="obstacle charge of the dipole variant")
    zone_method: str = choice("exact", ("exact", "thesis"), doc="zone test for the signals")
    circulation: str = choice("auto", ("auto", "clockwise", "counterclockwise"),
                              doc="way round, seen from above")
    surge: float = number(1.2, ge=0.0, doc="speed (m/s)")
    surge_frame: str = choice("rov", ("rov", "water"), doc="surge relative to ROV or water")
    compensate_drift: bool = flag(True, doc="move along G relative to the ROV")
    behind: bool = flag(True, doc="done only once past the ROV on the goal's side")
    turn_away_range: float = number(20.0, ge=0.0,
                                    doc="within this range, turn > 90 deg away from the ROV")
    clear_turns: bool = flag(False, doc="turn on the side whose turning circle clears D "
                             "(hybridverify.control.start_zones.clear_turn_heading)")
    depth: float = number(0.0, doc="ROV-frame depth (m)")

    def __post_init__(self) -> None:
        validate_fields(self)


def resolve_goal(spec: str | tuple, ctx: ManeuverContext, maneuver: str) -> np.ndarray:
    """The goal point: given, or the first waypoint of ctx.plan."""
    if isinstance(spec, str):
        if ctx.plan is None:
            raise InputError("goal = `plan` needs a motion plan, and the context has none",
                             location=f"maneuver `{maneuver}`", hint="give goal = [x, y]")
        return ctx.plan.first.xy
    return np.asarray(spec, dtype=float)


class RoundaboutManeuver(ManeuverBase):
    """Maneuver 3 (section 5.8): go round the ROV to the line-of-sight zone behind it.

    ``done`` when the LAUV is outside the safety circle, the straight line to the goal clears
    the tangent circle (R + clearance), and (with ``behind``, the default) the LAUV has passed
    the ROV on the goal's side, (x - x_rov).(x_goal - x_rov) > 0: it is then in the
    line-of-sight zone behind the ROV and the line-of-sight maneuvers can take over.  Without
    ``behind`` a start beside the ROV in the line-of-sight zone is done at once, and a pure
    pursuit from there may cut in front of an ROV that moves towards it.
    """

    name = "roundabout"
    signal_names = ("zone", "in_safety_zone", "in_avoidance_zone", "in_los_zone", "dist_rov",
                    "alpha", "circulation", "gradient_heading")

    params_type = RoundaboutParams

    def reset(self) -> None:
        self.circulation = None
        self.turn_side = None
        self.aligned = False   # the first turn of the activation is over

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        goal = resolve_goal(p.goal, ctx, self.name)
        pos = ctx.xy
        if self.circulation is None or (p.clear_turns and not self.aligned):
            if p.circulation == "clockwise":
                self.circulation = 1
            elif p.circulation == "counterclockwise":
                self.circulation = -1
            else:
                # with clear_turns, the way round follows the side the LAUV is on until the
                # first turn is over: that turn may go the long way and carry it across the
                # symmetry axis (docs/maneuvers.md, "Start zones")
                self.circulation = circulation_for(pos, goal, ctx.psi)
        if p.method == "geometric":
            grad = geometric_gradient(pos, goal, self.circulation, p.safety_radius, p.clearance)
        else:
            grad = dipole_gradient(pos, goal, p.charge, p.safety_radius)
        psi_rel, surge = velocity_command(grad.direction, p.surge, ctx.drift,
                                          frame=p.surge_frame,
                                          compensate_drift=p.compensate_drift,
                                          max_surge=self.vehicle.max_speed,
                                          fallback_heading=ctx.psi)
        if float(np.hypot(*pos)) < p.turn_away_range:
            psi_rel = turn_away_heading(ctx.psi, psi_rel, pos)
        if p.clear_turns and not self.aligned:
            psi_rel, self.turn_side = clear_turn_heading(ctx.psi, psi_rel, pos,
                                                         float(ctx.nu_auv[0]), p.safety_radius,
                                                         drift=ctx.drift, side=self.turn_side)
            self.aligned = self.turn_side is None
        zone = classify_zone(pos, goal, p.safety_radius, method=p.zone_method)
        dist = float(np.hypot(*pos))
        done = dist >= p.safety_radius and segment_clears_circle(
            pos, goal, p.safety_radius + p.clearance)
        if p.behind:
            done = done and float(pos @ goal) > 0.0
        signals = {
            "zone": float(zone),
            "in_safety_zone": float(zone is Zone.SAFETY),
            "in_avoidance_zone": float(zone is Zone.AVOIDANCE),
            "in_los_zone": float(zone is Zone.LINE_OF_SIGHT),
            "dist_rov": dist,
            "alpha": grad.alpha,
            "circulation": float(self.circulation),
            "gradient_heading": math.atan2(grad.direction[1], grad.direction[0]),
        }
        return ManeuverOutput(heading_references(ctx, psi_rel, p.depth, surge), done, signals)
