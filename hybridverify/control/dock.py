"""Into the dock: direct docking from inside the reach set (section 5.13.1) and the docked hold.

* **Direct dock**: "in the case where the vehicle's initial state is inside the backward reach
  set, the hybrid state should drive the state to directly dock inside the ROV, without having
  to perform the complete motion plan" (5.13.1).  With ``law = "tube"`` (the default) and a
  reach tube that calls the first sample's state inside, the LAUV flies the tube's certified
  strategy, sampled at the control period and held (tube_policy.CertifiedFlight: the thesis'
  switch to the boundary controller, 5.4.3), so the law flown is the law certified.  Otherwise
  (``law = "los"``, no tube, or a state the tube does not call inside) the LAUV steers onto the
  dock axis
  (through (0, y_dock), heading +x in the ROV frame, or the reach tube's cone heading with
  ``axis = "cone"``) by line of sight to a point ``lookahead`` metres ahead on the axis,
  moving along that line of sight relative to the ROV (the drift of the water past the ROV is
  compensated, so there is no steady lateral offset), at the final surge.
  Done when the LAUV reaches x = 0 in the ROV frame; ``docked`` is 1 when it does so less
  than ``dock_radius`` (0.5 m, section 6.3.1) from the dock centre.
* **Docked**: hold in the dock, moving with the ROV: heading of the ROV, no speed relative to
  it (a surge through the water equal to the ROV's own), depth of the dock.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hybridverify.control.maneuver import (ManeuverBase, ManeuverContext, ManeuverOutput,
                                           heading_references, velocity_command)
from hybridverify.control.params import choice, flag, number, validate_fields
from hybridverify.control.tube_policy import CertifiedFlight
from hybridverify.vehicles.lauv import LAUV

DOCK_RADIUS = 0.5


def dock_axis_direction(position: tuple[float, float] | np.ndarray, y_dock: float,
                        lookahead: float, heading: float = 0.0) -> np.ndarray:
    """Unit line of sight to the point ``lookahead`` ahead, along the axis, of the foot of the
    perpendicular from the LAUV to the dock axis (through (0, y_dock) with ``heading``)."""
    t = np.array([math.cos(heading), math.sin(heading)])
    n = np.array([-math.sin(heading), math.cos(heading)])
    offset = float((np.asarray(position, dtype=float)[:2] - np.array([0.0, y_dock])) @ n)
    v = float(lookahead) * t - offset * n
    return v / float(np.hypot(*v))


def dock_signals(ctx: ManeuverContext, dock_radius: float = DOCK_RADIUS) -> dict[str, float]:
    """Offsets from the dock centre (the ROV-frame origin) and the success flag (6.3.1)."""
    x, y, z = (float(v) for v in ctx.pose[:3])
    dist = math.hypot(y, z)
    return {"dock_x": x, "dock_offset_y": y, "dock_offset_z": z, "dock_distance": dist,
            "docked": 1.0 if (x >= 0.0 and dist < dock_radius) else 0.0}


@dataclass(frozen=True)
class DirectDockParams:
    """Parameters of the direct docking (section 5.13.1)."""

    surge: float = number(0.6, gt=0.0, doc="final surge (m/s)")
    surge_frame: str = choice("rov", ("rov", "water"), doc="surge relative to ROV or water")
    lookahead: float = number(3.0, gt=0.0, doc="line-of-sight distance along the axis (m)")
    y_dock: float = number(0.0, doc="lateral position of the dock axis (m)")
    z_dock: float = number(0.0, doc="ROV-frame depth of the dock (m)")
    compensate_drift: bool = flag(True, doc="move along the line of sight relative to the ROV")
    axis: str = choice("dock", ("dock", "cone"), doc="dock axis: +x, or the cone heading")
    dock_radius: float = number(DOCK_RADIUS, gt=0.0, doc="success radius (m)")
    law: str = choice("tube", ("tube", "los"),
                      doc="the tube's certified strategy when inside, or line of sight")

    def __post_init__(self) -> None:
        validate_fields(self)


class DirectDockManeuver(ManeuverBase):
    """Dock directly from inside the reach set (section 5.13.1)."""

    name = "direct_dock"
    signal_names = ("dock_x", "dock_offset_y", "dock_offset_z", "dock_distance", "docked")

    params_type = DirectDockParams

    def reset(self) -> None:
        self.flight = CertifiedFlight()

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        signals = dock_signals(ctx, p.dock_radius)
        if p.law == "tube" and self.flight.start(ctx):
            return ManeuverOutput(self.flight.references(ctx, p.z_dock),
                                  signals["dock_x"] >= 0.0, signals)
        heading = 0.0
        if p.axis == "cone" and ctx.cone is not None and ctx.cone.cone_heading is not None:
            heading = float(ctx.cone.cone_heading)
        g = dock_axis_direction(ctx.xy, p.y_dock, p.lookahead, heading)
        psi_rel, surge = velocity_command(g, p.surge, ctx.drift, frame=p.surge_frame,
                                          compensate_drift=p.compensate_drift,
                                          max_surge=self.vehicle.max_speed,
                                          fallback_heading=ctx.psi)
        return ManeuverOutput(heading_references(ctx, psi_rel, p.z_dock, surge),
                              signals["dock_x"] >= 0.0, signals)


@dataclass(frozen=True)
class DockedParams:
    """Parameters of the docked hold."""

    surge: float = number(0.0, ge=0.0, doc="speed relative to the ROV (m/s)")
    z_dock: float = number(0.0, doc="ROV-frame depth of the dock (m)")

    def __post_init__(self) -> None:
        validate_fields(self)


class DockedManeuver(ManeuverBase):
    """Hold in the dock: the ROV's heading, no motion relative to it (always done)."""

    name = "docked"
    signal_names = ("dock_x", "dock_offset_y", "dock_offset_z", "dock_distance", "docked")

    params_type = DockedParams

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        _, surge = velocity_command((1.0, 0.0), p.surge, ctx.drift, frame="rov",
                                    compensate_drift=False, max_surge=self.vehicle.max_speed)
        return ManeuverOutput(heading_references(ctx, 0.0, p.z_dock, surge), True,
                              dock_signals(ctx))
