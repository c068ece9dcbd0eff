"""Leaving the ROV: move away from the safety zone (section 5.13.1) and the abort escape
(sections 5.14, 6.7.1).

* **Move away** (problem 4, a start inside the safety zone and outside the reach set): follow
  the safety-zone gradient G = x/|x| (5.30) out of the circle of radius R, moving along G
  *relative to the ROV* (drift compensated), turning away from the ROV when the turn is large;
  done at |x| >= R + margin, where the supervisor re-inspects the zone (section 5.13.2).
* **Abort escape** (problem 5): drive away from the ROV, "using the ocean currents to drive the
  state of the LAUV away from the ROV" (section 6.7.1).  The escape heading is the direction
  that maximizes the distance from the ROV a horizon T ahead under the drift w of the water
  past the ROV: the distance |x + (u d + w) T| is largest for d along x + w T
  (:func:`escape_direction`).  Drift towards the ROV is not followed: its radial inward part is
  dropped, so the escape heading always opens the distance.  Done at |x| >= escape radius.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hybridverify.control.maneuver import (ManeuverBase, ManeuverContext, ManeuverOutput,
                                           heading_references, turn_away_heading, velocity_command)
from hybridverify.control.params import choice, flag, number, validate_fields
from hybridverify.control.roundabout import SAFETY_RADIUS
from hybridverify.control.hull_clearance import hull_turn_heading
from hybridverify.control.start_zones import clear_turn_heading
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.rov import ROV

#: the ROV body's length and width (the box x in [0, L], |y| <= W/2 of the ROV frame)
ROV_BODY = ROV().size[:2]


def radial_direction(position: Sequence[float], fallback: float = math.pi) -> np.ndarray:
    """G = x/|x| (5.30): straight away from the ROV; ``fallback`` heading at the origin."""
    p = np.asarray(position, dtype=float)[:2]
    d = float(np.hypot(*p))
    if d < 1e-9:
        return np.array([math.cos(fallback), math.sin(fallback)])
    return p / d


def escape_direction(position: Sequence[float], drift: Sequence[float], horizon: float,
                     fallback: float = math.pi) -> np.ndarray:
    """Unit heading that opens the distance from the ROV the most over ``horizon`` seconds.

    d along x + w_help T, where w_help is the drift w with its component towards the ROV
    removed (section 6.7.1: use the current where it helps).  T = 0 gives (5.30).
    """
    p = np.asarray(position, dtype=float)[:2]
    w = np.asarray(drift, dtype=float)[:2]
    radial = radial_direction(p, fallback)
    inward = float(w @ radial)
    w_help = w if inward >= 0 else w - inward * radial
    v = p + float(horizon) * w_help
    n = float(np.hypot(*v))
    if n < 1e-9:
        return radial
    return v / n


@dataclass(frozen=True)
class MoveAwayParams:
    """Parameters of the move-away maneuver (section 5.13.1)."""

    safety_radius: float = number(SAFETY_RADIUS, gt=0.0, doc="R (m)")
    margin: float = number(1.0, ge=0.0, doc="done at |x| >= R + margin (m)")
    surge: float = number(1.2, ge=0.0, doc="speed (m/s)")
    surge_frame: str = choice("rov", ("rov", "water"), doc="surge relative to ROV or water")
    compensate_drift: bool = flag(True, doc="move along G relative to the ROV")
    clear_turns: bool = flag(False, doc="outside D, turn on the side whose turning circle is "
                             "clearer of D (hybridverify.control.start_zones.clear_turn_heading)")
    hull_turns: bool = flag(False, doc="inside D, make the first turn on a side that escapes "
                            "the ROV hull (hybridverify.control.hull_clearance.hull_turn_heading)")
    hull_reach: float = number(0.575, gt=0.0, doc="for hull_turns: the distance the LAUV's "
                               "centre keeps from the ROV body, half its length plus its hull "
                               "radius (m)")
    depth: float = number(0.0, doc="ROV-frame depth (m)")

    def __post_init__(self) -> None:
        validate_fields(self)


class MoveAwayManeuver(ManeuverBase):
    """Leave the safety zone along the gradient (5.30)."""

    name = "move_away"
    signal_names = ("dist_rov",)

    params_type = MoveAwayParams

    def reset(self) -> None:
        self.turn_side = None
        self.aligned = False   # the first turn of the activation is over
        self.hull_side = None
        self.hull_aligned = False   # the first turn inside D is over

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        pos = ctx.xy
        g = radial_direction(pos, fallback=ctx.psi + math.pi)
        psi_rel, surge = velocity_command(g, p.surge, ctx.drift, frame=p.surge_frame,
                                          compensate_drift=p.compensate_drift,
                                          max_surge=self.vehicle.max_speed,
                                          fallback_heading=ctx.psi)
        psi_rel = turn_away_heading(ctx.psi, psi_rel, pos)
        dist = float(np.hypot(*pos))
        if p.hull_turns and not self.hull_aligned and dist < p.safety_radius:
            length, width = ROV_BODY
            psi_rel, self.hull_side = hull_turn_heading(ctx.psi, psi_rel, pos,
                                                        float(ctx.nu_auv[0]), ctx.drift,
                                                        length, width, p.hull_reach,
                                                        side=self.hull_side)
            self.hull_aligned = self.hull_side is None
        if p.clear_turns and not self.aligned and dist >= p.safety_radius:
            psi_rel, self.turn_side = clear_turn_heading(ctx.psi, psi_rel, pos,
                                                         float(ctx.nu_auv[0]), p.safety_radius,
                                                         drift=ctx.drift, side=self.turn_side)
            self.aligned = self.turn_side is None
        return ManeuverOutput(heading_references(ctx, psi_rel, p.depth, surge),
                              dist >= p.safety_radius + p.margin, {"dist_rov": dist})


@dataclass(frozen=True)
class AbortEscapeParams:
    """Parameters of the abort escape (sections 5.14, 6.7.1)."""

    escape_radius: float = number(20.0, gt=0.0, doc="done at |x| >= escape_radius (m)")
    horizon: float = number(10.0, ge=0.0, doc="look-ahead T of the escape direction (s)")
    surge: float = number(1.5, ge=0.0, doc="surge (m/s)")
    surge_frame: str = choice("water", ("rov", "water"), doc="surge relative to ROV or water")
    depth: float | None = number(None, optional=True,
                                 doc="ROV-frame depth (m); None: hold the depth at the abort")
    clear_turns: bool = flag(False, doc="outside D, make the first turn on the side whose "
                             "turning circle is clearer of D (start_zones.clear_turn_heading)")
    safety_radius: float = number(SAFETY_RADIUS, gt=0.0, doc="R of D for clear_turns (m)")

    def __post_init__(self) -> None:
        validate_fields(self)


class AbortEscapeManeuver(ManeuverBase):
    """Drive away from the ROV, with the current where it helps (section 6.7.1)."""

    name = "abort_escape"
    signal_names = ("dist_rov", "escape_heading")

    params_type = AbortEscapeParams

    def reset(self) -> None:
        self._depth = None
        self.turn_side = None
        self.aligned = False   # the first turn of the activation is over

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        if self._depth is None:
            self._depth = float(ctx.pose[2]) if p.depth is None else p.depth
        pos = ctx.xy
        d = escape_direction(pos, ctx.drift, p.horizon, fallback=ctx.psi + math.pi)
        psi_rel, surge = velocity_command(d, p.surge, ctx.drift, frame=p.surge_frame,
                                          compensate_drift=False,
                                          max_surge=self.vehicle.max_speed,
                                          fallback_heading=ctx.psi)
        psi_rel = turn_away_heading(ctx.psi, psi_rel, pos)
        dist = float(np.hypot(*pos))
        if p.clear_turns and not self.aligned and dist >= p.safety_radius:
            psi_rel, self.turn_side = clear_turn_heading(ctx.psi, psi_rel, pos,
                                                         float(ctx.nu_auv[0]), p.safety_radius,
                                                         drift=ctx.drift, side=self.turn_side)
            self.aligned = self.turn_side is None
        return ManeuverOutput(heading_references(ctx, psi_rel, self._depth, surge),
                              dist >= p.escape_radius,
                              {"dist_rov": dist, "escape_heading": math.atan2(d[1], d[0])})
