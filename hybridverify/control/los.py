"""Maneuver 1, line-of-sight guidance (section 5.6, (5.12)-(5.15)), with waypoint switching.

    psi_ref = atan2(Y_wpt(i) - y, X_wpt(i) - x)                         (5.12)-(5.14)
    psi_LoS = psi_ref - psi       (wrapped to [-pi, pi))                 (5.15)

The next waypoint becomes active when the vehicle is inside the watch radius, D <= R_w, or
when the along-track distance still to go to the waypoint, S_i (the projection of the
vehicle-to-waypoint vector on track i), falls to S_min (section 5.6).  Track i runs from the
previous waypoint to the active one; for the first waypoint it runs from where the vehicle was
when the maneuver started.

All of it in the ROV frame (section 5.11); the references go out in the earth frame.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hybridverify.control.maneuver import (ManeuverBase, ManeuverContext, ManeuverOutput,
                                           heading_references, velocity_command)
from hybridverify.control.params import choice, flag, number, validate_fields, waypoint_list
from hybridverify.control.planning import Waypoint
from hybridverify.errors import InputError
from hybridverify.vehicles.kinematics import wrap_angle
from hybridverify.vehicles.lauv import LAUV


def los_heading(position: Sequence[float], waypoint: Sequence[float],
                fallback: float = 0.0) -> float:
    """psi_ref(LoS) = atan2(Y_wpt - y, X_wpt - x) (5.12)-(5.14); ``fallback`` when the
    waypoint is on the vehicle (atan2(0, 0) has no direction)."""
    dx = float(waypoint[0]) - float(position[0])
    dy = float(waypoint[1]) - float(position[1])
    if math.hypot(dx, dy) < 1e-9:
        return float(fallback)
    return math.atan2(dy, dx)


def los_heading_error(psi_ref: float, psi: float) -> float:
    """psi_LoS = psi_ref - psi (5.15), wrapped to [-pi, pi) (an error of 180 deg is -pi)."""
    return wrap_angle(float(psi_ref) - float(psi))


def along_track_distance(position: Sequence[float], previous: Sequence[float],
                         waypoint: Sequence[float]) -> float:
    """S_i: the distance still to go to ``waypoint`` along track previous -> waypoint.

    The projection of (waypoint - position) on the track direction (section 5.6); for a
    zero-length track it is the plain distance D.
    """
    px, py = float(position[0]), float(position[1])
    bx, by = float(waypoint[0]), float(waypoint[1])
    tx, ty = bx - float(previous[0]), by - float(previous[1])
    n = math.hypot(tx, ty)
    if n < 1e-9:
        return math.hypot(bx - px, by - py)
    return ((bx - px) * tx + (by - py) * ty) / n


def should_switch(position: Sequence[float], previous: Sequence[float],
                  waypoint: Sequence[float], watch_radius: float, s_min: float) -> bool:
    """Switch rule of section 5.6: D <= R_w or S_i <= S_min."""
    dist = math.hypot(float(waypoint[0]) - float(position[0]),
                      float(waypoint[1]) - float(position[1]))
    return dist <= watch_radius or along_track_distance(position, previous, waypoint) <= s_min


class WaypointTracker:
    """The active waypoint of a list, advanced by :func:`should_switch` (section 5.6)."""

    def __init__(self, waypoints: Sequence[Waypoint], origin: Sequence[float],
                 watch_radius: float, s_min: float, start_index: int = 0) -> None:
        if not waypoints:
            raise ValueError("no waypoints to track")
        if not 0 <= start_index < len(waypoints):
            raise ValueError("start_index must index one of the waypoints")
        self.waypoints = tuple(waypoints)
        self.origin = np.asarray(origin, dtype=float)[:2].copy()
        self.watch_radius = float(watch_radius)
        self.s_min = float(s_min)
        self.index = int(start_index)

    @property
    def finished(self) -> bool:
        return self.index >= len(self.waypoints)

    @property
    def current(self) -> Waypoint:
        return self.waypoints[min(self.index, len(self.waypoints) - 1)]

    def previous_xy(self, index: int | None = None) -> np.ndarray:
        i = self.index if index is None else index
        i = min(i, len(self.waypoints) - 1)
        return self.origin if i == 0 else self.waypoints[i - 1].xy

    def update(self, position: Sequence[float]) -> int:
        """Advance past every waypoint the switch rule accepts; returns how many."""
        switched = 0
        while not self.finished and should_switch(position, self.previous_xy(),
                                                  self.current.xy, self.watch_radius,
                                                  self.s_min):
            self.index += 1
            switched += 1
        return switched


def resolve_waypoints(spec: str | tuple[Waypoint, ...], ctx: ManeuverContext,
                      maneuver: str) -> tuple[Waypoint, ...]:
    """Waypoints from a list or a selection (``plan``, ``approach``, ``final``) of ctx.plan."""
    if isinstance(spec, str):
        if ctx.plan is None:
            raise InputError(f"waypoints = `{spec}` needs a motion plan, and the context has "
                             "none", location=f"maneuver `{maneuver}`",
                             hint="give the waypoints as a list, or run with a plan")
        return ctx.plan.select(spec)
    return tuple(spec)


@dataclass(frozen=True)
class LOSParams:
    """Parameters of the LOS maneuver (section 5.6)."""

    waypoints: str | tuple = waypoint_list("plan", doc="waypoints in the ROV frame")
    watch_radius: float = number(2.0, ge=0.0, doc="R_w (m)")
    s_min: float = number(0.0, doc="S_min (m): switch when the along-track distance <= S_min")
    surge: float = number(1.5, ge=0.0, doc="speed for waypoints without their own (m/s)")
    surge_frame: str = choice("rov", ("rov", "water"), doc="surge relative to ROV or water")
    compensate_drift: bool = flag(False, doc="crab against the drift (not in the thesis)")
    depth: float | None = number(None, optional=True, doc="ROV-frame depth; None: waypoint z")

    def __post_init__(self) -> None:
        validate_fields(self)


class LOSManeuver(ManeuverBase):
    """Maneuver 1 (section 5.6): steer at the active waypoint, switch, done after the last."""

    name = "los"
    signal_names = ("waypoint_index", "waypoint_distance", "along_track", "los_error")

    params_type = LOSParams

    def reset(self) -> None:
        self.tracker = None

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        p = self.params
        xy = ctx.xy            # one copy of the position for the whole sample (read only)
        if self.tracker is None:
            wps = resolve_waypoints(p.waypoints, ctx, self.name)
            self.tracker = WaypointTracker(wps, xy, p.watch_radius, p.s_min)
        tr = self.tracker
        tr.update(xy)
        wp = tr.current
        speed = p.surge if wp.surge is None else wp.surge
        depth = wp.z if p.depth is None else p.depth
        if tr.finished:
            # hold the direction of the last track until the supervisor moves on
            prev = tr.previous_xy(len(tr.waypoints) - 1)
            direction = wp.xy - prev
        else:
            direction = wp.xy - xy
        psi = ctx.psi
        psi_rel, surge = velocity_command(direction, speed, ctx.drift, frame=p.surge_frame,
                                          compensate_drift=p.compensate_drift,
                                          max_surge=self.vehicle.max_speed,
                                          fallback_heading=psi)
        dist = math.hypot(float(wp.xy[0]) - float(xy[0]), float(wp.xy[1]) - float(xy[1]))
        signals = {
            "waypoint_index": float(tr.index),
            "waypoint_distance": dist,
            "along_track": along_track_distance(xy, tr.previous_xy(), wp.xy),
            "los_error": los_heading_error(psi_rel, psi),
        }
        return ManeuverOutput(heading_references(ctx, psi_rel, depth, surge), tr.finished,
                              signals)
