"""The operating envelope of a docking supervisor: the ``[envelope]`` table of problems 1-5.

Syntax (``docs/envelope.md``; a range is ``[lo, hi]``, a number fixes the value, a missing
key keeps the base case's value)::

    [envelope]
    claim = "docks from any start behind the ROV ..."   # one sentence, required
    runs = 300                      # default number of envelope runs
    base_case = 1                   # the case whose other data (speeds, ROV mode) runs keep
    rov_surge = [0.2, 0.4]          # ROV surge over ground (m/s)
    events = { abort_cmd = [0.0, 300.0] }     # time window of each input event (s)
    factors = { Y_v = [0.8, 1.2] }  # hydrodynamic derivative -> factor (LAUV().scaled)

    [envelope.start]                # AUV start in the ROV frame at t = 0 (m)
    shape = "box"                   # box: x, y ...
    x = [-70.0, -10.0]
    y = [-20.0, 20.0]
    z = 0.0
    # shape = "annulus": r = [3.0, 30.0], bearing_deg = [-180.0, 180.0] around
    # centre = [x, y] (default the origin, the dock entry)

    [envelope.heading]              # AUV heading (deg): absolute, from the ROV's x axis, or
    deg = [-30.0, 30.0]             # relative = true: 0 points at the ROV-frame origin
    relative = false
    turn_clear_of_hull = false      # true: only the headings that can escape the ROV hull

    [envelope.current]              # earth-fixed current (m/s): ucx, vcy, wcz, or polar
    speed = [0.0, 0.8]              # speed and direction_deg (where the water flows to)
    direction_deg = [-180.0, 180.0]

The ROV starts at the origin with heading 0, so the ROV frame at t = 0 is the earth frame of
the case data (as in the campaign specs, ``docs/campaign.md``).  A point's columns are those of
the campaign (``x``, ``y``, ``z``, ``heading_deg``, ``ucx``, ``vcy``, ``wcz``, ``rov_surge``,
``abort_at``, ``k_<derivative>``) with its rounding, plus the sampled ``r``, ``bearing_deg``,
``heading_rel_deg``, ``speed``, ``direction_deg`` where the table uses them.

Validated when the file is loaded (a one-line :class:`~hybridverify.errors.InputError` at the
key, exit 2): unknown keys (close match), inverted ranges, an event window past the runs'
``t_final`` or naming an undeclared event, an unknown hydrodynamic derivative, a base case
whose current changes during the run (``current_change``), an ROV surge
that reaches the base case's ``final_surge``, a start region that overlaps the ROV body, and a
current the LAUV cannot make good through the water: the strongest current of the envelope
must stay below the LAUV's top speed through the water (:func:`top_speed_through_water`) less
the slowest closing speed over ground the plan needs, the ROV's surge plus K_minspeed (4.27):
against a stronger head current the LAUV could not close on the dock at all.

With ``turn_clear_of_hull`` the heading coordinate maps onto the headings from which the LAUV
can keep clear of the ROV hull (:mod:`hybridverify.control.hull_clearance`; docs/envelope.md,
"Starts the LAUV can turn clear of the hull"); the loader then also requires a heading range
and water past the ROV slower than the LAUV's start surge.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from hybridverify.automata.envelope import (EnvelopeCommon, EnvelopeDim, RunInputs,
                                            base_case_of, check_event_windows,
                                            claimed_properties,
                                            command_value, event_column, event_dims,
                                            round_input, split_ranges, unit_point)
from hybridverify.automata.model import Automaton
from hybridverify.control.hull_clearance import escape_clearances, escape_horizon
from hybridverify.control.start_zones import TURN_MODEL
from hybridverify.errors import did_you_mean
from hybridverify.schema import (FieldError, Place, choice, flag, load, mapping, range_pair,
                                 table, validate_fields, vector)
from hybridverify.sim.docking_system import DockSettings, Scenario
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES, LAUV
from hybridverify.vehicles.rov import ROV

__all__ = ["CurrentTable", "DockingEnvelope", "DockingEnvelopeTable", "HeadingTable",
           "StartTable", "build_docking_envelope", "start_clearance", "top_speed_through_water"]

ABORT_EVENT = "abort_cmd"
UNITS = {"x": "m", "y": "m", "z": "m", "r": "m", "bearing_deg": "deg", "heading_deg": "deg",
         "heading_rel_deg": "deg", "ucx": "m/s", "vcy": "m/s", "wcz": "m/s", "speed": "m/s",
         "direction_deg": "deg", "rov_surge": "m/s"}
BASE_COLUMNS = ("x", "y", "z", "heading_deg", "ucx", "vcy", "wcz", "rov_surge")
#: the grid of the annulus overlap test (points per side); its error bound is added
OVERLAP_GRID = 400
#: the hull rule's heading grid: cells of at most this width (deg)
HEADING_CELL_DEG = 1.0
HULL_EXCLUSION = ("starts whose heading leaves the LAUV no escape clear of the ROV hull: "
                  "holding course and full-rudder turns to port and to starboard, with the "
                  "water drifting past the ROV, all hit the body within the time of a full "
                  "turn (inevitable collisions for any supervisor of this vehicle)")


def _varied(*, ge: float | None = None, what: str | None = None, le: float | None = None
            ) -> Any:
    return range_pair(None, scalar=True, optional=True, ge=ge, le=le, what=what)


@dataclass(frozen=True, kw_only=True)
class StartTable:
    """``[envelope.start]``: the AUV's start in the ROV frame (m), a box or an annulus."""

    shape: str = choice("box", ("box", "annulus"), what="start shape")
    x: tuple[float, float] | None = _varied(what="start `x`")
    y: tuple[float, float] | None = _varied(what="start `y`")
    r: tuple[float, float] | None = _varied(ge=0.0, what="start `r`")
    bearing_deg: tuple[float, float] | None = _varied(ge=-360.0, le=360.0,
                                                      what="start `bearing_deg`")
    centre: tuple[float, float] = vector((0.0, 0.0), 2, doc="annulus centre [x, y] (m)")
    z: tuple[float, float] | None = _varied(what="start `z`")

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.shape == "box":
            for k in ("r", "bearing_deg"):
                if getattr(self, k) is not None:
                    raise FieldError(f'`{k}` belongs to shape = "annulus"', key=k,
                                     hint='a box takes x, y, z; write shape = "annulus"')
        else:
            for k in ("x", "y"):
                if getattr(self, k) is not None:
                    raise FieldError(f'`{k}` belongs to shape = "box"', key=k,
                                     hint="an annulus takes r, bearing_deg, centre, z")
            for k in ("r", "bearing_deg"):
                if getattr(self, k) is None:
                    raise FieldError(f"an annulus needs `{k}`", key="shape",
                                     hint=f"add {k} = [lo, hi]")


@dataclass(frozen=True, kw_only=True)
class HeadingTable:
    """``[envelope.heading]``: the AUV heading range (deg), absolute or relative to the
    bearing from the AUV to the ROV-frame origin."""

    deg: tuple[float, float] = range_pair(scalar=True, ge=-360.0, le=360.0,
                                          what="heading `deg`")
    relative: bool = flag(False, doc="true: 0 points at the ROV (the dock entry)")
    turn_clear_of_hull: bool = flag(
        False, doc="true: only the headings from which the LAUV can keep clear of the ROV "
                   "hull (hold course, or a full-rudder turn to port or starboard, with the "
                   "drift past the ROV, over a full turn; docs/envelope.md)")

    def __post_init__(self) -> None:
        validate_fields(self)


CURRENT_KEYS = ("ucx", "vcy", "wcz", "speed", "direction_deg")


@dataclass(frozen=True, kw_only=True)
class CurrentTable:
    """``[envelope.current]``: components (ucx, vcy, wcz) or polar (speed, direction_deg)."""

    ucx: tuple[float, float] | None = _varied(what="current `ucx`")
    vcy: tuple[float, float] | None = _varied(what="current `vcy`")
    wcz: tuple[float, float] | None = _varied(what="current `wcz`")
    speed: tuple[float, float] | None = _varied(ge=0.0, what="current `speed`")
    direction_deg: tuple[float, float] | None = _varied(ge=-360.0, le=360.0,
                                                        what="current `direction_deg`")

    def __post_init__(self) -> None:
        validate_fields(self)
        given = {k for k in CURRENT_KEYS if getattr(self, k) is not None}
        polar = {"speed", "direction_deg"} & given
        if polar and {"ucx", "vcy"} & given:
            raise FieldError("give the horizontal current either as components (ucx, vcy) or "
                             "polar (speed, direction_deg), not both", key="speed")
        if polar and polar != {"speed", "direction_deg"}:
            missing = ({"speed", "direction_deg"} - polar).pop()
            raise FieldError(f"a polar current needs both `speed` and `direction_deg`; "
                             f"`{missing}` is missing", key=polar.pop())

    @property
    def polar(self) -> bool:
        return self.speed is not None


@dataclass(frozen=True, kw_only=True)
class DockingEnvelopeTable(EnvelopeCommon):
    """``[envelope]`` of a docking supervisor (the module docstring shows the format)."""

    start: StartTable = table(StartTable)
    heading: HeadingTable | None = table(HeadingTable, optional=True)
    current: CurrentTable = table(CurrentTable)
    rov_surge: tuple[float, float] | None = _varied(ge=0.0, what="`rov_surge`")
    factors: dict[str, tuple[float, float]] = mapping(
        range_pair(scalar=True, gt=0.0, what="factor range"),
        doc="hydrodynamic derivative -> [lo, hi] factor")

    def __post_init__(self) -> None:
        validate_fields(self)


def top_speed_through_water(lauv: LAUV) -> float:
    """The LAUV's top surge speed through the water (m/s).

    The steady surge u at full propeller force X_prop = thrust_limit, from the surge balance
    (5.36) X_u u + X_uu |u| u + X_prop = 0, capped by ``max_speed``, the surge the autopilots
    command at most (the maneuvers' ``max_surge``): with the section 6.1.1 parameters
    (20 N, X_u = X_uu = -2.4) the propeller alone would give 2.43 m/s, the cap 2.0 m/s.
    """
    a, b, f = -lauv.X_u, -lauv.X_uu, lauv.thrust_limit
    u = f / a if b == 0 else (-a + math.sqrt(a * a + 4.0 * b * f)) / (2.0 * b)
    return min(u, lauv.max_speed)


def _wrap_deg(a: float) -> float:
    """An angle in degrees, wrapped to (-180, 180]."""
    w = math.fmod(a + 180.0, 360.0)
    w = w + 360.0 if w <= 0 else w
    return w - 180.0


@dataclass(frozen=True)
class DockingEnvelope:
    """The envelope of a docking supervisor: start, heading, current, ROV surge, input event
    times and hydrodynamic factors around one base case."""

    dims: tuple[EnvelopeDim, ...]
    fixed: Mapping[str, float]
    runs: int
    base_case: int | str
    claim: str
    shape: str = "box"
    centre: tuple[float, float] = (0.0, 0.0)
    heading_relative: bool = False
    polar: bool = False
    event_names: tuple[str, ...] = ()
    derivatives: tuple[str, ...] = ()
    base_attitude: tuple[float, float] = (0.0, 0.0)   # roll, pitch of the base case (rad)
    properties: tuple[str, ...] = ()
    kind: str = "docking"
    #: the hull rule (docs/envelope.md): None, or the LAUV's surge at the start (m/s), the ROV
    #: body's length and width (m) and the hull's reach around the LAUV's centre (m)
    hull_rule: tuple[float, float, float, float] | None = None

    @property
    def columns(self) -> tuple[str, ...]:
        extra = []
        if self.shape == "annulus":
            extra += ["r", "bearing_deg"]
        if self.heading_relative:
            extra.append("heading_rel_deg")
        if self.polar:
            extra += ["speed", "direction_deg"]
        return (*BASE_COLUMNS, *extra, *(event_column(e) for e in self.event_names),
                *(f"k_{d}" for d in self.derivatives))

    def point(self, u: Sequence[float]) -> dict[str, float]:
        """The named, rounded point of the unit-cube point ``u`` (one coordinate per dim)."""
        p = {**self.fixed, **unit_point(u, self.dims)}
        if self.shape == "annulus":
            b = math.radians(p["bearing_deg"])
            p["x"] = round_input("x", self.centre[0] + p["r"] * math.cos(b))
            p["y"] = round_input("y", self.centre[1] + p["r"] * math.sin(b))
        if self.polar:
            a = math.radians(p["direction_deg"])
            p["ucx"] = round_input("ucx", p["speed"] * math.cos(a))
            p["vcy"] = round_input("vcy", p["speed"] * math.sin(a))
        to_rov = math.degrees(math.atan2(-p["y"], -p["x"])) if self.heading_relative else 0.0
        if self.hull_rule is not None:
            name = "heading_rel_deg" if self.heading_relative else "heading_deg"
            k = [d.name for d in self.dims].index(name)
            p[name] = self._clear_heading(p, self.dims[k], float(np.clip(u[k], 0.0, 1.0)),
                                          to_rov)
        if self.heading_relative:
            p["heading_deg"] = round_input("heading_deg",
                                           _wrap_deg(to_rov + p["heading_rel_deg"]))
        return {c: p[c] for c in self.columns}

    def admissible_headings(self, p: Mapping[str, float], dim: EnvelopeDim,
                            offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """The hull rule's grid over ``dim`` (deg, cells of at most HEADING_CELL_DEG) at the
        point's start, current and ROV surge: its edges and, per edge, whether an escape
        clears the hull (``offset``: what turns the dim's heading into an absolute one)."""
        assert self.hull_rule is not None
        surge, length, width, hull = self.hull_rule
        cells = max(1, math.ceil((dim.hi - dim.lo) / HEADING_CELL_DEG))
        edges = np.linspace(dim.lo, dim.hi, cells + 1)
        drift = (p["ucx"] - p["rov_surge"], p["vcy"])   # the water past the ROV (heading 0)
        clear = escape_clearances((p["x"], p["y"]), np.radians(edges + offset), surge, drift,
                                  length, width, hull)
        return edges, clear

    def _clear_heading(self, p: Mapping[str, float], dim: EnvelopeDim, u: float,
                       offset: float) -> float:
        """The heading coordinate ``u`` mapped linearly onto the admissible cells (those whose
        both edges clear the hull); the identity when every cell is admissible."""
        edges, clear = self.admissible_headings(p, dim, offset)
        ok = (clear[:-1] > 0.0) & (clear[1:] > 0.0)
        if ok.all():
            return round_input(dim.name, dim.lo + u * (dim.hi - dim.lo))
        if not ok.any():   # cannot happen when the drift is slower than the LAUV (validated)
            return round_input(dim.name, float(edges[int(np.argmax(clear))]))
        widths = np.where(ok, np.diff(edges), 0.0)
        target = u * float(widths.sum())
        cum = np.cumsum(widths)
        i = int(np.flatnonzero(ok & (cum >= target))[0])   # the last ok cell reaches the sum
        start = cum[i] - widths[i]
        return round_input(dim.name, float(edges[i] + min(target - start, widths[i])))

    def inputs(self, point: Mapping[str, float]) -> RunInputs:
        """The run's case-data overrides, input events and factors (as the campaign's
        ``Space.case_data`` and ``simulate`` set them)."""
        surge = float(point["rov_surge"])
        data = {"auv_position": [float(point["x"]), float(point["y"]), float(point["z"])],
                "auv_attitude": [self.base_attitude[0], self.base_attitude[1],
                                 math.radians(float(point["heading_deg"]))],
                "current": [float(point["ucx"]), float(point["vcy"]), float(point["wcz"])],
                "rov_surge": surge, "rov_mode": "surge" if surge > 0 else "hold"}
        events = tuple((e, float(point[event_column(e)])) for e in self.event_names)
        factors = {d: float(point[f"k_{d}"]) for d in self.derivatives}
        if all(v == 1.0 for v in factors.values()):
            factors = {}
        return RunInputs(data=data, events=events, factors=factors)

    def replay(self, problem: str, point: Mapping[str, float]) -> str:
        """The exact ``hybridverify simulate`` command of the point's run."""
        run = self.inputs(point)
        d = run.data

        def vec(v: Sequence[float]) -> str:
            return ",".join(command_value(x) for x in v)
        parts = ["hybridverify", "simulate", problem, "--case", str(self.base_case),
                 f"--auv-position={vec(d['auv_position'])}",
                 f"--auv-attitude={vec(d['auv_attitude'])}",
                 f"--current={vec(d['current'])}", f"--rov-surge={command_value(d['rov_surge'])}"]
        for name, t in run.events:
            parts.append(f"--abort-at={command_value(t)}" if name == ABORT_EVENT
                         else f"--event={name}={command_value(t)}")
        for name, k in run.factors.items():
            parts.append(f"--factor={name}={command_value(k)}")
        return " ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "claim": self.claim, "runs": self.runs,
                "base_case": self.base_case, "properties": list(self.properties),
                "dims": [[d.name, d.lo, d.hi, d.unit] for d in self.dims],
                "fixed": dict(sorted(self.fixed.items())), "columns": list(self.columns),
                "shape": self.shape, "centre": list(self.centre),
                "heading_relative": self.heading_relative, "polar": self.polar,
                "base_attitude": list(self.base_attitude),
                "turn_clear_of_hull": self.hull_rule is not None,
                **({"excluded": HULL_EXCLUSION, "hull_rule": {
                    "surge": self.hull_rule[0], "body": list(self.hull_rule[1:3]),
                    "hull": self.hull_rule[3], "horizon_s": escape_horizon(self.hull_rule[0]),
                    "heading_cell_deg": HEADING_CELL_DEG}}
                   if self.hull_rule is not None else {})}


# -- validation ----------------------------------------------------------------------------
def _interval_gap(lo: float, hi: float, a: float, b: float) -> float:
    """Distance between the intervals [lo, hi] and [a, b] (0 when they meet)."""
    return max(a - hi, lo - b, 0.0)


def start_clearance(start: Mapping[str, tuple[float, float]], shape: str,
                    centre: Sequence[float], rov: ROV) -> float:
    """A lower bound on the distance (m) from the start region's points (LAUV centres) to
    the ROV body, the box x in [0, L], |y| <= W/2, |z| <= H/2 of the ROV frame.

    The region is a horizontal set times a depth interval, so the distance is
    sqrt(dh^2 + dz^2).  For a box dh is exact; for an annulus it is the minimum over a polar
    grid less the grid's error bound (the distance is 1-Lipschitz; the grid covers the radii
    up to 1 m beyond the body's farthest corner from the centre, and the bound returned is
    then at most 1 m), or exact by the triangle inequality when the inner radius clears that
    corner.
    """
    L, W, H = rov.size
    dz = _interval_gap(*start["z"], -H / 2, H / 2)
    if shape == "box":
        dh = math.hypot(_interval_gap(*start["x"], 0.0, L),
                        _interval_gap(*start["y"], -W / 2, W / 2))
        return math.hypot(dh, dz)
    cx, cy = float(centre[0]), float(centre[1])
    r0, r1 = start["r"]
    b0, b1 = start["bearing_deg"]
    corners = [math.hypot(px - cx, py - cy) for px in (0.0, L) for py in (-W / 2, W / 2)]
    if r0 >= max(corners):
        return math.hypot(r0 - max(corners), dz)
    # beyond max(corners) + 1 every point is at least 1 m from the body (triangle inequality)
    r_hi = min(r1, max(corners) + 1.0)
    rs = np.linspace(r0, r_hi, OVERLAP_GRID)
    bs = np.radians(np.linspace(b0, b1, OVERLAP_GRID))
    R, B = np.meshgrid(rs, bs)
    px, py = cx + R * np.cos(B), cy + R * np.sin(B)
    gx = np.maximum.reduce([0.0 - px, np.zeros_like(px), px - L])
    gy = np.maximum(np.abs(py) - W / 2, 0.0)
    dmin = float(np.min(np.hypot(gx, gy)))
    step_r = (r_hi - r0) / (OVERLAP_GRID - 1)
    step_b = r_hi * abs(math.radians(b1 - b0)) / (OVERLAP_GRID - 1)
    dh = max(dmin - 0.5 * math.hypot(step_r, step_b), 0.0)
    if r1 > r_hi:
        dh = min(dh, 1.0)
    return math.hypot(dh, dz)


def build_docking_envelope(raw: Mapping[str, Any], place: Place, automaton: Automaton
                           ) -> DockingEnvelope:
    """The envelope of a docking supervisor from its ``[envelope]`` table (validated as the
    module docstring says; every error a located InputError)."""
    t = load(DockingEnvelopeTable, raw, place, what="[envelope]")
    case = base_case_of(automaton, t.base_case, place)
    sc = Scenario.from_case(case, automaton.source, cases=automaton.cases)
    if sc.change is not None:
        raise place.error(f"base case {case.key} changes the current during the run "
                          "(`current_change`), so the runs would not fly the envelope's "
                          "current", "base_case" if t.base_case is not None else None,
                          "base the envelope on a case with a constant current")
    settings = DockSettings.from_metadata(automaton.metadata, automaton.source)
    base = {"x": float(sc.auv_position[0]), "y": float(sc.auv_position[1]),
            "z": float(sc.auv_position[2]),
            "heading_deg": math.degrees(float(sc.auv_attitude[2])),
            "ucx": float(sc.current[0]), "vcy": float(sc.current[1]),
            "wcz": float(sc.current[2]), "rov_surge": float(sc.rov_surge)}

    def pair(v: tuple[float, float] | None, name: str) -> tuple[float, float]:
        return v if v is not None else (base[name], base[name])

    ranges: dict[str, tuple[float, float]] = {}
    s = t.start
    if s.shape == "box":
        ranges["x"], ranges["y"] = pair(s.x, "x"), pair(s.y, "y")
    else:
        ranges["r"], ranges["bearing_deg"] = s.r, s.bearing_deg   # type: ignore[assignment]
    ranges["z"] = pair(s.z, "z")
    relative = t.heading is not None and t.heading.relative
    if t.heading is None:
        ranges["heading_deg"] = pair(None, "heading_deg")
    else:
        ranges["heading_rel_deg" if relative else "heading_deg"] = t.heading.deg
    c = t.current
    if c.polar:
        ranges["speed"], ranges["direction_deg"] = c.speed, c.direction_deg  # type: ignore
    else:
        ranges["ucx"], ranges["vcy"] = pair(c.ucx, "ucx"), pair(c.vcy, "vcy")
    ranges["wcz"] = pair(c.wcz, "wcz")
    ranges["rov_surge"] = pair(t.rov_surge, "rov_surge")

    # the factors
    at = place.child("factors")
    for d in t.factors:
        if d not in HYDRODYNAMIC_DERIVATIVES:
            raise at.error(f"unknown hydrodynamic derivative `{d}`", d,
                           did_you_mean(d, HYDRODYNAMIC_DERIVATIVES)
                           or "see hybridverify.vehicles.lauv.HYDRODYNAMIC_DERIVATIVES")
    # the ROV must be slower than the final approach (4.27), as campaign specs require
    surge_hi = ranges["rov_surge"][1]
    if surge_hi >= sc.final_surge:
        raise place.error(f"ROV surge up to {surge_hi:g} m/s reaches the base case's "
                          f"final_surge {sc.final_surge:g} m/s: the LAUV could not close on "
                          "the dock (4.27)", "rov_surge" if t.rov_surge else None,
                          f"keep the ROV surge below {sc.final_surge:g}")
    # the current the LAUV can make good through the water
    worst = LAUV().scaled({d: max(t.factors[d]) for d in ("X_u", "X_uu") if d in t.factors})
    top = top_speed_through_water(worst)
    need = surge_hi + settings.k_minspeed
    if c.polar:
        strongest = math.hypot(c.speed[1], max(map(abs, ranges["wcz"])))  # type: ignore
    else:
        strongest = math.sqrt(sum(max(map(abs, ranges[k])) ** 2 for k in ("ucx", "vcy", "wcz")))
    if strongest >= top - need:
        given = [k for k in ("speed", "ucx", "vcy", "wcz") if getattr(c, k) is not None]
        key = max(given, key=lambda k: max(map(abs, getattr(c, k))), default=None)
        raise place.child("current").error(
            f"current up to {strongest:.3g} m/s is beyond what the LAUV can make good through "
            f"the water: top speed {top:.3g} m/s less the slowest closing speed the plan needs "
            f"({surge_hi:g} m/s ROV surge + {settings.k_minspeed:g} m/s K_minspeed) leaves "
            f"{top - need:.3g} m/s", key, f"keep the current below {top - need:.3g} m/s")
    # the start region must not overlap the ROV body (with the LAUV hull around its centre)
    hull = 0.5 * LAUV().length + settings.auv_radius
    clearance = start_clearance(ranges, s.shape, s.centre, ROV())
    if clearance < hull:
        raise place.child("start").error(
            f"the start region overlaps the ROV body: a start comes within {clearance:.3g} m "
            f"of the body, and the LAUV hull needs {hull:.3g} m (half its length plus its "
            "radius) around its centre", "r" if s.shape == "annulus" else None,
            "move the region away from the box x in [0, 2.1], |y| <= 0.8, |z| <= 0.85 m")
    hull_rule = None
    if t.heading is not None and t.heading.turn_clear_of_hull:
        hull_rule = _hull_rule(place.child("heading"), ranges, relative, sc, strongest, hull)
    check_event_windows(t.events, automaton, case, place)

    dims, fixed = split_ranges(ranges, UNITS)
    edims, efixed = event_dims(t.events)
    fdims, ffixed = split_ranges({f"k_{d}": w for d, w in t.factors.items()}, {})
    fixed = {**fixed, **efixed, **ffixed}
    env = DockingEnvelope(
        dims=tuple(dims + edims + fdims), fixed=fixed, runs=t.runs, base_case=case.key,
        claim=t.claim, shape=s.shape, centre=tuple(s.centre), heading_relative=relative,
        polar=c.polar, event_names=tuple(t.events), derivatives=tuple(t.factors),
        base_attitude=(float(sc.auv_attitude[0]), float(sc.auv_attitude[1])),
        properties=claimed_properties(t.properties, automaton, place), hull_rule=hull_rule)
    return env


def _hull_rule(place: Place, ranges: Mapping[str, tuple[float, float]], relative: bool,
               sc: Scenario, strongest: float, hull: float
               ) -> tuple[float, float, float, float]:
    """The hull rule of ``turn_clear_of_hull`` (docs/envelope.md), validated: the heading
    must be a range, and the water past the ROV slower than the LAUV, so that at every start
    clear of the body some heading escapes (the one away from the body's nearest point)."""
    name = "heading_rel_deg" if relative else "heading_deg"
    lo, hi = ranges[name]
    if not hi > lo:
        raise place.error("`turn_clear_of_hull` maps the heading range onto the headings that "
                          "clear the ROV hull, but the heading is fixed", "turn_clear_of_hull",
                          "give `deg` as a range [lo, hi]")
    surge = float(sc.initial_surge)
    drift = strongest + ranges["rov_surge"][1]
    if drift >= max(surge, TURN_MODEL.min_surge):
        raise place.error(f"with the water past the ROV up to {drift:.3g} m/s (current plus ROV "
                          f"surge) and the LAUV at {surge:g} m/s some starts may have no "
                          "heading that clears the ROV hull", "turn_clear_of_hull",
                          "keep the current plus the ROV surge below the LAUV's start surge")
    L, W, _ = ROV().size
    return (surge, float(L), float(W), float(hull))
