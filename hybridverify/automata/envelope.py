"""The operating envelope of a problem: the set of inputs its claims are meant to hold over.

An automaton file declares it in its ``[envelope]`` table (``docs/envelope.md``).  The envelope
is searched (seeded coverage, then falsification) by ``check``; this module gives it as data:

* :class:`EnvelopeDim`: one searched input, a named closed interval with its unit;
* :class:`RunInputs`: what one run changes in the base case, as plain picklable data
  (``data`` as :func:`hybridverify.check.run.with_overrides` takes it, the input events and
  the hydrodynamic factors);
* :class:`Envelope`: the protocol every envelope follows: ``point`` maps the unit cube
  [0, 1]^d (where samplers and optimizers work) to a named point rounded to the resolution of
  :data:`DECIMALS`, so that results files and replay commands carry exactly the simulated
  values; ``inputs`` maps a point to its :class:`RunInputs`; ``replay`` gives the exact
  ``hybridverify simulate`` command of a point.

The envelope of an automaton with ODE flows (:class:`OdeEnvelope`) is built here: ranges over
its variables' initial values (``initial``), over the constants it marks uncertain
(``uncertain``) and a time window for each input event (``events``).  The envelope of a
vehicle supervisor (start region, heading, current, ROV surge, hydrodynamic factors) knows the
vehicles and lives in the simulation layer (:mod:`hybridverify.sim.docking_envelope`); the
loader receives its builder from the simulation layer's ``loader_registry()`` and knows no
vehicle.  Every table is declared with :mod:`hybridverify.schema`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from hybridverify.errors import did_you_mean
from hybridverify.schema import (FieldError, Place, custom, integer, load, mapping, range_pair,
                                 string, validate_fields)

if TYPE_CHECKING:
    from hybridverify.automata.model import Automaton, Case

__all__ = ["DECIMALS", "DEFAULT_RUNS", "EnvelopeBuilder", "EnvelopeCommon", "EnvelopeDim",
           "Envelope", "OdeEnvelope", "OdeEnvelopeTable", "RunInputs", "base_case_of",
           "build_ode_envelope", "check_event_windows", "claimed_properties",
           "command_value", "event_column", "event_dims", "horizon", "round_input",
           "split_ranges", "unit_point"]

DEFAULT_RUNS = 300
#: Decimals a point keeps, by column (the campaign's resolution, ``docs/campaign.md``):
#: 0.1 mm for positions, 1e-4 degree for angles, 1e-5 m/s for speeds, 1 ms for event times,
#: 1e-6 for hydrodynamic factors; anything else (an ODE automaton's own inputs) 1e-6.
DECIMALS = {"x": 4, "y": 4, "z": 4, "r": 4, "heading_deg": 4, "heading_rel_deg": 4,
            "bearing_deg": 4, "ucx": 5, "vcy": 5, "wcz": 5, "speed": 5, "direction_deg": 4,
            "rov_surge": 5}
EVENT_DECIMALS = 3
FACTOR_DECIMALS = 6
OTHER_DECIMALS = 6


def event_column(event: str) -> str:
    """The point's column of an input event's time: ``abort_cmd`` -> ``abort_at``
    (a trailing ``_cmd`` is dropped), ``door`` -> ``door_at``."""
    return event.removesuffix("_cmd") + "_at"


def round_input(name: str, value: float) -> float:
    """``value`` rounded to the resolution of column ``name`` (:data:`DECIMALS`); no -0.0."""
    if name.startswith("k_"):
        digits = FACTOR_DECIMALS
    elif name.endswith("_at"):
        digits = EVENT_DECIMALS
    else:
        digits = DECIMALS.get(name, OTHER_DECIMALS)
    v = round(float(value), digits)
    return 0.0 if v == 0.0 else v


@dataclass(frozen=True)
class EnvelopeDim:
    """One searched input: its column name, closed interval [lo, hi] (lo < hi) and unit."""

    name: str
    lo: float
    hi: float
    unit: str = ""


@dataclass(frozen=True)
class RunInputs:
    """What one envelope run changes in its base case (plain picklable data).

    ``data``: case-data overrides as :func:`hybridverify.check.run.with_overrides` takes them
    (for an ODE automaton the keys ``initial`` and ``constants``); ``events``: input events
    (name, time); ``factors``: hydrodynamic derivative -> factor (``LAUV().scaled``).
    """

    data: dict[str, Any]
    events: tuple[tuple[str, float], ...] = ()
    factors: dict[str, float] = field(default_factory=dict)


@runtime_checkable
class Envelope(Protocol):
    """The operating envelope of a problem (see the module docstring)."""

    dims: tuple[EnvelopeDim, ...]
    runs: int
    base_case: int | str
    claim: str
    properties: tuple[str, ...]   # the properties the claim covers over the envelope

    def point(self, u: Sequence[float]) -> dict[str, float]: ...

    def inputs(self, point: Mapping[str, float]) -> RunInputs: ...

    def replay(self, problem: str, point: Mapping[str, float]) -> str: ...

    def to_dict(self) -> dict[str, Any]: ...


#: Builds an automaton's envelope from its raw ``[envelope]`` table at ``place``.
EnvelopeBuilder = Callable[[Mapping[str, Any], Place, "Automaton"], Envelope]


def unit_point(u: Sequence[float], dims: Sequence[EnvelopeDim]) -> dict[str, float]:
    """The rounded values of the dims at the unit-cube point ``u`` (clipped to [0, 1])."""
    arr = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    if arr.shape != (len(dims),):
        raise ValueError(f"expected {len(dims)} coordinates, got shape {arr.shape}")
    return {d.name: round_input(d.name, d.lo + float(ui) * (d.hi - d.lo))
            for d, ui in zip(dims, arr)}


def split_ranges(ranges: Mapping[str, tuple[float, float]], units: Mapping[str, str]
                 ) -> tuple[list[EnvelopeDim], dict[str, float]]:
    """Varied ranges (lo < hi) as dims, the others as fixed rounded values."""
    dims, fixed = [], {}
    for name, (lo, hi) in ranges.items():
        if hi > lo:
            dims.append(EnvelopeDim(name, float(lo), float(hi), units.get(name, "")))
        else:
            fixed[name] = round_input(name, lo)
    return dims, fixed


def _case_ref(value: Any, what: str) -> int | str | None:
    if value is None or (isinstance(value, (int, str)) and not isinstance(value, bool)):
        return value
    raise FieldError(f"`base_case` must be a case number or name, got {value!r}")


def _window(what: str = "event window") -> Any:
    return range_pair(scalar=True, ge=0.0, what=what)


@dataclass(frozen=True, kw_only=True)
class EnvelopeCommon:
    """The keys every ``[envelope]`` has: the claim, the runs, the base case, event windows."""

    claim: str = string(nonempty=True, what="envelope claim",
                        hint='say in one sentence what the problem claims over the envelope')
    runs: int = integer(DEFAULT_RUNS, ge=1, le=1_000_000,
                        doc="default number of envelope runs (check --envelope-runs overrides)")
    base_case: int | str | None = custom("case", _case_ref, None,
                                         doc="the case whose other data the runs keep; "
                                             "default: the first case")
    events: dict[str, tuple[float, float]] = mapping(
        _window(), what="event window",
        doc="input event -> [earliest, latest] time (s) of its one occurrence in a run")
    properties: tuple[str, ...] | None = custom(
        "properties", lambda v, what: _names(v), None,
        doc="the properties the claim covers over the envelope; default: every property "
            "the file expects to hold")


def _names(value: Any) -> tuple[str, ...] | None:
    if value is None:
        return None
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) \
            or not all(isinstance(v, str) for v in value):
        raise FieldError(f"`properties` must be an array of property names, got {value!r}")
    return tuple(value)


def claimed_properties(names: tuple[str, ...] | None, automaton: Automaton,
                       place: Place) -> tuple[str, ...]:
    """The properties an envelope's claim covers: ``names`` (each a property of the
    automaton, InputError at ``properties`` otherwise), or every property expected to hold."""
    known = [p.name for p in automaton.properties]
    if names is None:
        return tuple(p.name for p in automaton.properties if p.expect.value == "holds")
    for n in names:
        if n not in known:
            raise place.error(f"unknown property `{n}` in `properties`", "properties",
                              did_you_mean(n, known) or "properties: " + ", ".join(known))
    return names


def base_case_of(automaton: Automaton, ref: int | str | None, place: Place) -> Case:
    """The envelope's base case (the first case when ``ref`` is None); InputError at
    ``base_case`` when there is no such case."""
    if not automaton.cases:
        raise place.error("an [envelope] needs a [[case]] to base its runs on", "base_case",
                          "add a [[case]]")
    if ref is None:
        return automaton.cases[0]
    try:
        return automaton.case(ref)
    except KeyError:
        known = [str(c.key) for c in automaton.cases]
        raise place.error(f"`base_case` {ref!r} is not a case of {automaton.name}",
                          "base_case", "cases: " + ", ".join(known)) from None


def horizon(automaton: Automaton, case: Case) -> float | None:
    """The horizon of the case's runs (s): its own ``t_final``, else the automaton's."""
    return case.t_final if case.t_final is not None else automaton.t_final


def check_event_windows(windows: Mapping[str, tuple[float, float]], automaton: Automaton,
                        case: Case, place: Place) -> None:
    """Each window names a declared input event and ends by the runs' horizon (InputError at
    the event's key otherwise)."""
    at = place.child("events")
    t_final = horizon(automaton, case)
    for name, (lo, hi) in windows.items():
        if name not in automaton.events:
            raise at.error(f"unknown input event `{name}`", name,
                           did_you_mean(name, automaton.events) or
                           ("declared events: " + ", ".join(automaton.events)
                            if automaton.events else "declare it in [automaton] events"))
        if t_final is not None and hi > t_final:
            raise at.error(f"window of `{name}` ends at {hi:g} s, past t_final = {t_final:g} s "
                           "of the runs", name, f"end it by {t_final:g}")


def event_dims(windows: Mapping[str, tuple[float, float]]
               ) -> tuple[list[EnvelopeDim], dict[str, float]]:
    """The event windows as dims (``<event>_at`` columns, :func:`event_column`)."""
    return split_ranges({event_column(n): w for n, w in windows.items()},
                        {event_column(n): "s" for n in windows})


def command_value(v: float) -> str:
    """A number as a replay command writes it (repr: exact round trip)."""
    return repr(float(v))


# -- the envelope of an ODE automaton ------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class OdeEnvelopeTable(EnvelopeCommon):
    """``[envelope]`` of an automaton with ODE flows (``docs/envelope.md``)."""

    initial: dict[str, tuple[float, float]] = mapping(
        range_pair(scalar=True, what="initial range"),
        doc="variable -> [lo, hi] of its initial value (a number fixes it)")
    uncertain: dict[str, tuple[float, float]] = mapping(
        range_pair(scalar=True, what="uncertain constant range"),
        doc="constant -> [lo, hi] of its value (a number fixes it)")

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True)
class OdeEnvelope:
    """The envelope of an ODE automaton: initial values, uncertain constants, event times.

    A point has one column per declared initial value (the variable's name), uncertain
    constant (the constant's name) and event window (:func:`event_column`).
    """

    dims: tuple[EnvelopeDim, ...]
    fixed: Mapping[str, float]
    runs: int
    base_case: int | str
    claim: str
    initial_names: tuple[str, ...]
    constant_names: tuple[str, ...]
    event_names: tuple[str, ...]
    properties: tuple[str, ...] = ()
    kind: str = "ode"

    @property
    def columns(self) -> tuple[str, ...]:
        return (*self.initial_names, *self.constant_names,
                *(event_column(e) for e in self.event_names))

    def point(self, u: Sequence[float]) -> dict[str, float]:
        p = {**self.fixed, **unit_point(u, self.dims)}
        return {c: p[c] for c in self.columns}

    def inputs(self, point: Mapping[str, float]) -> RunInputs:
        data: dict[str, Any] = {}
        if self.initial_names:
            data["initial"] = {n: float(point[n]) for n in self.initial_names}
        if self.constant_names:
            data["constants"] = {n: float(point[n]) for n in self.constant_names}
        events = tuple((e, float(point[event_column(e)])) for e in self.event_names)
        return RunInputs(data=data, events=events)

    def replay(self, problem: str, point: Mapping[str, float]) -> str:
        parts = ["hybridverify", "simulate", problem, "--case", str(self.base_case)]
        for n in (*self.initial_names, *self.constant_names):
            parts.append(f"--set={n}={command_value(point[n])}")
        for e in self.event_names:
            parts.append(f"--event={e}={command_value(point[event_column(e)])}")
        return " ".join(parts)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "claim": self.claim, "runs": self.runs,
                "base_case": self.base_case, "properties": list(self.properties),
                "dims": [[d.name, d.lo, d.hi, d.unit] for d in self.dims],
                "fixed": dict(sorted(self.fixed.items())), "columns": list(self.columns)}


def build_ode_envelope(raw: Mapping[str, Any], place: Place, automaton: Automaton
                       ) -> OdeEnvelope:
    """The envelope of an ODE automaton from its ``[envelope]`` table (InputError located
    at the key: unknown keys with the close match, inverted ranges, a variable or constant
    the automaton does not declare, an initial range outside the variable's range, an event
    window past ``t_final``)."""
    t = load(OdeEnvelopeTable, raw, place, what="[envelope]")
    case = base_case_of(automaton, t.base_case, place)
    variables = {v.name: v for v in automaton.variables}
    at = place.child("initial")
    for name, (lo, hi) in t.initial.items():
        v = variables.get(name)
        if v is None:
            raise at.error(f"`{name}` is not a variable of {automaton.name}", name,
                           did_you_mean(name, variables) or "declare it as a [[variable]]")
        if lo < v.range[0] or hi > v.range[1]:
            raise at.error(f"initial range [{lo:g}, {hi:g}] of `{name}` leaves its range "
                           f"[{v.range[0]:g}, {v.range[1]:g}]", name,
                           "keep the initial values inside the variable's range")
    at = place.child("uncertain")
    for name in t.uncertain:
        if name not in automaton.constants:
            raise at.error(f"`{name}` is not a constant of {automaton.name}", name,
                           did_you_mean(name, automaton.constants) or
                           "declare it in [constants]")
    check_event_windows(t.events, automaton, case, place)
    units = {n: variables[n].unit for n in t.initial}
    dims, fixed = split_ranges({**t.initial, **t.uncertain}, units)
    edims, efixed = event_dims(t.events)
    return OdeEnvelope(dims=tuple(dims + edims), fixed={**fixed, **efixed}, runs=t.runs,
                       base_case=case.key, claim=t.claim,
                       initial_names=tuple(t.initial), constant_names=tuple(t.uncertain),
                       event_names=tuple(t.events),
                       properties=claimed_properties(t.properties, automaton, place))

