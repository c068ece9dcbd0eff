"""Motion planning for the docking (section 5.5): the glide path of waypoints behind the dock.

Everything here lives in the ROV body frame (section 5.11): x forward, y to starboard, z down,
the dock entry at the origin.  The LAUV approaches from -x heading +x.

The plan (figures 5.5-5.7):

* a glide path of waypoints along the -x axis, every ``spacing`` metres from ``-approach_length``
  up to the start of the final leg, flown at the approach ``surge``;
* the final leg, a straight line ``final_leg`` metres long through the dock entry to a point
  ``overshoot`` metres beyond it (so that guidance still points through the dock when x = 0
  is crossed); a waypoint ``slow_down`` metres before the dock marks where the speed drops to
  the ``final_surge`` wanted at the latching moment;
* the offset compensation (5.11)/(6.12): the dock point of the final leg is moved to
  y_wp = -k vcy, with vcy the cross current in the ROV frame and k = 2 by default;
* when a reach tube is given (anything with a ``cone_heading``, :class:`ConeProvider`), the
  final leg runs along the cone heading instead of along +x (section 5.5, figures 5.6-5.7).

Speeds in a plan are speeds *relative to the ROV* (the thesis' "relative reference surge",
section 6.4.1: 1.5 m/s with the ROV at 0.3 m/s is a reference of 1.2 m/s); the maneuvers turn
them into a surge through the water.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np

from hybridverify.schema import FieldError, number, validate_fields


@runtime_checkable
class ConeProvider(Protocol):
    """What the motion plan needs from a reach tube (the backward reach set, section 5.4).

    ``cone_heading``: the heading, in the ROV frame (rad, 0 = +x, positive towards +y), of the
    cone's centre line *as the LAUV flies it into the dock*, or None when the tube has no axis.
    With no current the cone points along +x (heading 0); a lateral current turns it
    (figure 5.3).  ``hybridverify.reach.tube.Tube`` provides it.
    """

    @property
    def cone_heading(self) -> float | None: ...


@dataclass(frozen=True)
class Waypoint:
    """A waypoint in the ROV frame: position (m) and the speed relative to the ROV to fly
    towards it (m/s; None: the maneuver's own ``surge``)."""

    x: float = number(what="waypoint x", doc="along the ROV axis (m)")
    y: float = number(what="waypoint y", doc="to starboard (m)")
    z: float = number(0.0, what="waypoint z", doc="down (m)")
    surge: float | None = number(None, optional=True, ge=0.0, what="waypoint surge",
                                 doc="speed relative to the ROV (m/s); None: the maneuver's")

    def __post_init__(self) -> None:
        validate_fields(self)

    @cached_property
    def xy(self) -> np.ndarray:
        """[x, y] (read-only: made once, the maneuvers read it at every control sample)."""
        out = np.array([self.x, self.y])
        out.setflags(write=False)
        return out

    @classmethod
    def from_any(cls, value: "Waypoint | Sequence[float]") -> "Waypoint":
        """A waypoint from a Waypoint or [x, y], [x, y, z] or [x, y, z, surge]."""
        if isinstance(value, Waypoint):
            return value
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) \
                or not 2 <= len(value) <= 4:
            raise ValueError(f"a waypoint is [x, y], [x, y, z] or [x, y, z, surge], got "
                             f"{value!r}")
        return cls(*value)


def as_waypoints(values: Iterable["Waypoint | Sequence[float]"]) -> tuple[Waypoint, ...]:
    """A tuple of waypoints from waypoints or number lists (ValueError on bad entries)."""
    return tuple(Waypoint.from_any(v) for v in values)


@dataclass(frozen=True)
class MotionPlan:
    """Waypoints in the ROV frame; ``final_start`` indexes the first waypoint of the final leg.

    ``approach`` is the glide path up to and including the start of the final leg;
    ``final`` is the final leg (its start, the slow-down point, the point beyond the dock).
    """

    waypoints: tuple[Waypoint, ...]
    final_start: int
    dock: Waypoint
    cone_heading: float | None = None

    def __post_init__(self) -> None:
        if len(self.waypoints) < 2:
            raise ValueError("a motion plan needs at least two waypoints")
        if not 0 <= self.final_start < len(self.waypoints) - 1:
            raise ValueError("final_start must index a waypoint before the last one")

    @property
    def first(self) -> Waypoint:
        """The first waypoint: the goal of the roundabout (section 5.8.1)."""
        return self.waypoints[0]

    @property
    def approach(self) -> tuple[Waypoint, ...]:
        return self.waypoints[:self.final_start + 1]

    @property
    def final(self) -> tuple[Waypoint, ...]:
        return self.waypoints[self.final_start:]

    def select(self, which: str) -> tuple[Waypoint, ...]:
        """``plan`` (all), ``approach`` or ``final``."""
        if which == "plan":
            return self.waypoints
        if which == "approach":
            return self.approach
        if which == "final":
            return self.final
        raise ValueError(f"unknown waypoint selection {which!r}; expected plan, approach or "
                         "final")


@dataclass(frozen=True)
class PlanParams:
    """Glide-path settings (section 5.5).  Lengths in m, speeds relative to the ROV in m/s."""

    approach_length: float = number(40.0, doc="glide path length behind the dock")
    spacing: float = number(10.0, gt=0.0, doc="distance between glide-path waypoints")
    final_leg: float = number(10.0, gt=0.0, doc="length of the final leg")
    slow_down: float = number(5.0, doc="distance before the dock where the speed drops")
    overshoot: float = number(2.0, gt=0.0, doc="final-leg point beyond the dock")
    depth: float = number(0.0, doc="waypoint depth")
    surge: float = number(1.5, gt=0.0, doc="approach speed (the LAUV must close, (4.25))")
    final_surge: float = number(0.6, gt=0.0, doc="speed at the latching moment (4.25)")
    offset_gain: float = number(2.0, ge=0.0, doc="k of the offset compensation (5.11)")

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.approach_length < self.final_leg:
            raise FieldError("approach_length must be at least final_leg", key="approach_length")
        if not 0 < self.slow_down < self.final_leg:
            raise FieldError("slow_down must be positive and shorter than final_leg",
                             key="slow_down")


def offset_compensation(vcy: float, k: float = 2.0) -> float:
    """The lateral waypoint offset y_wp = -k vcy of (5.11), (6.12) (k = 2 in chapter 6)."""
    return -float(k) * float(vcy) + 0.0   # + 0.0: no negative zero


def plan_docking(params: PlanParams = PlanParams(),
                 current_rov: Sequence[float] = (0.0, 0.0, 0.0),
                 cone: ConeProvider | None = None) -> MotionPlan:
    """The docking motion plan in the ROV frame (section 5.5, (5.11), (6.12), figs 5.5-5.7).

    ``current_rov`` is the known ocean current in the ROV frame [ucx, vcy, wcz]; its y part
    sets the offset compensation of the dock point.  ``cone`` (optional) turns the final leg
    onto the cone heading (a cone whose heading is None leaves the final leg along +x).
    """
    cur = np.asarray(current_rov, dtype=float)
    if cur.shape != (3,) or not np.all(np.isfinite(cur)):
        raise ValueError(f"current_rov must be 3 finite numbers, got {current_rov!r}")
    p = params
    y_dock = offset_compensation(cur[1], p.offset_gain)
    heading = 0.0
    cone_heading = None if cone is None else cone.cone_heading
    if cone_heading is not None:
        heading = float(cone_heading)
        if not math.isfinite(heading) or abs(heading) >= math.pi / 2:
            raise ValueError(f"cone_heading must point into the dock (|h| < 90 deg), got "
                             f"{heading!r}")
    direction = np.array([math.cos(heading), math.sin(heading)])
    dock = np.array([0.0, y_dock])
    start = dock - p.final_leg * direction
    beyond = dock + p.overshoot * direction
    waypoints: list[Waypoint] = []
    x = -p.approach_length
    while x < start[0] - 0.5 * p.spacing + 1e-9 or (not waypoints and x < start[0] - 1e-9):
        waypoints.append(Waypoint(x, 0.0, p.depth, p.surge))
        x += p.spacing
    waypoints.append(Waypoint(float(start[0]), float(start[1]), p.depth, p.surge))
    final_start = len(waypoints) - 1
    slow = dock - p.slow_down * direction
    waypoints.append(Waypoint(float(slow[0]), float(slow[1]), p.depth, p.surge))
    dock_wp = Waypoint(0.0, y_dock, p.depth, p.final_surge)
    waypoints.append(Waypoint(float(beyond[0]), float(beyond[1]), p.depth, p.final_surge))
    return MotionPlan(waypoints=tuple(waypoints), final_start=final_start, dock=dock_wp,
                      cone_heading=None if cone_heading is None else heading)
