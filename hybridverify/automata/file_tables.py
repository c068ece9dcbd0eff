"""The tables of an automaton file, declared with :mod:`hybridverify.schema` (shape only).

Each table of the format (``docs/automata-format.md``) is a frozen dataclass: the keys it may
have, the kind of each value and its default.  :func:`hybridverify.schema.load` checks a parsed
file against :class:`AutomatonFile` (unknown keys with the close match, missing keys, wrong
kinds, NaN and inf, inverted ranges, each located at file, table, key and line); the loader
(:mod:`hybridverify.automata.loader`) then parses the expressions and checks the cross
references (names, modes, events, properties), which need more than one table.

Expressions (guards, invariants, resets, ODE right-hand sides) are :func:`~hybridverify.schema.value`
fields or free tables of name = expression: the loader parses them, never evaluates them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from hybridverify.schema import (MISSING, choice, flag, free_table, integer, mapping, number,
                                 range_pair, string, strings, table, table_list, value)
from hybridverify.verdicts import Status

__all__ = ["AutomatonFile", "AutomatonTable", "CaseEvent", "CaseTable", "EdgeTable",
           "InitialTable", "KINDS", "MAX_T_FINAL", "ModeTable", "PropertyTable", "VERDICTS",
           "VariableTable"]

KINDS = ("discrete", "continuous", "timer")
VERDICTS = tuple(s.value for s in Status)   # the one vocabulary (hybridverify.verdicts)
# A run is simulated at fixed control samples (0.05 s by default), so 1e6 s is already
# 2e7 samples, days of computing: a longer horizon is a typo, and t_final = 1e300 would
# never end (docs/automata-format.md, "Tables and keys").
MAX_T_FINAL = 1e6
_T_FINAL_MESSAGE = ("{what} must be positive and at most 1e6 s (runs are simulated sample by "
                    "sample), got {value}")


@dataclass(frozen=True, kw_only=True)
class AutomatonTable:
    """``[automaton]``: the name, the initial mode, the input events Sigma, defaults."""

    name: str = string(nonempty=True, what="automaton name", hint='add name = "..."')
    description: str = string("")
    initial_mode: str | None = string(None, optional=True)
    events: tuple[str, ...] = strings((), what="events",
                                      doc="input events; each E also gives the latch "
                                          "E_received")
    reach_spec: str | None = string(None, optional=True)
    t_final: float | None = number(None, optional=True, gt=0.0, le=MAX_T_FINAL,
                                   message=_T_FINAL_MESSAGE,
                                   doc="default horizon of a run (s), at most MAX_T_FINAL")
    outcomes: tuple[str, ...] = strings((), what="outcomes",
                                        doc="allowed values of case.expected")
    metadata: dict[str, Any] = free_table(doc="free-form, read by the simulation layer")


@dataclass(frozen=True, kw_only=True)
class VariableTable:
    """``[[variable]]``: a state variable with its range [lo, hi] and initial value."""

    name: str = string()
    kind: str = choice(MISSING, KINDS, what="variable kind")
    range: tuple[float, float] = range_pair(what="range of `{label}`")
    initial: float | None = number(None, optional=True, what="initial value of `{label}`",
                                   doc="default: 0 clipped to the range")
    unit: str = string("")
    description: str = string("")


@dataclass(frozen=True, kw_only=True)
class ModeTable:
    """``[[mode]]``: a location q with one flow (a maneuver with params, or ODEs)."""

    name: str = string()
    description: str = string("")
    maneuver: str | None = string(None, optional=True)
    params: dict[str, Any] | None = free_table(optional=True)
    ode: dict[str, Any] | None = free_table(optional=True, doc="variable = expression")
    invariant: Any = value(None, doc="a condition")
    terminal: bool = flag(False)


@dataclass(frozen=True, kw_only=True)
class EdgeTable:
    """``[[edge]]``: a discrete transition e = (q, q', guard, event, reset)."""

    name: str | None = string(None, optional=True, what="edge name")
    source: str = string()
    target: str = string()
    guard: Any = value(True, doc="a condition")
    event: str | None = string(None, optional=True)
    reset: dict[str, Any] = free_table(doc="variable = expression")
    priority: int = integer(0, hint="the enabled edge with the highest priority fires")
    description: str = string("")


@dataclass(frozen=True, kw_only=True)
class InitialTable:
    """``[[initial]]``: an initial edge, chosen by its guard."""

    name: str | None = string(None, optional=True)
    target: str = string()
    guard: Any = value(True, doc="a condition")
    reset: dict[str, Any] = free_table(doc="variable = expression")
    priority: int = integer(0, hint="the enabled edge with the highest priority fires")
    description: str = string("")


@dataclass(frozen=True, kw_only=True)
class PropertyTable:
    """``[[property]]``: a temporal formula and the verdict it is expected to get."""

    name: str = string(what="property name")
    formula: str = string()
    description: str = string("")
    expect: str = choice(Status.HOLDS.value, VERDICTS, what="verdict",
                         doc="the verdict expected: holds, violated or unknown")


@dataclass(frozen=True, kw_only=True)
class CaseEvent:
    """An input event of a case: ``{ name = "abort_cmd", time = 30.0 }``."""

    name: str = string(what="event name")
    time: float = number(ge=0.0, what="event time",
                         message="event at negative time {value}: {what} must be {bounds}",
                         doc="when the event arrives (s from the start of the run)")


@dataclass(frozen=True, kw_only=True)
class CaseTable:
    """``[[case]]``: a scenario, by name and/or number."""

    name: str | None = string(None, optional=True, what="case name")
    description: str = string("")
    expected: str | None = string(None, optional=True)
    t_final: float | None = number(None, optional=True, gt=0.0, le=MAX_T_FINAL,
                                   message=_T_FINAL_MESSAGE,
                                   doc="horizon of this case (s), at most MAX_T_FINAL")
    initial: dict[str, float] = mapping(number(), what="initial")
    events: tuple[CaseEvent, ...] = table_list(CaseEvent, label=None)
    expect: dict[str, str] = mapping(choice(MISSING, VERDICTS, what="verdict"),
                                     doc="property = verdict (holds, violated, unknown)")
    data: dict[str, Any] = free_table(doc="free-form, read by the simulation layer")
    number: int | None = integer(None, optional=True, what="case number")  # last: it
    #                                    would hide the `number` helper from later fields


@dataclass(frozen=True, kw_only=True)
class AutomatonFile:
    """An automaton file, table by table."""

    automaton: AutomatonTable = table(AutomatonTable, required=True,
                                      hint='start the file with [automaton] and name = "..."')
    constants: dict[str, float] = mapping(number(), what="constant")
    robustness: dict[str, Any] = free_table(doc="boolean quantity = numeric expression")
    variable: tuple[VariableTable, ...] = table_list(VariableTable)
    mode: tuple[ModeTable, ...] = table_list(ModeTable)
    initial: tuple[InitialTable, ...] = table_list(InitialTable)
    edge: tuple[EdgeTable, ...] = table_list(EdgeTable)
    property: tuple[PropertyTable, ...] = table_list(PropertyTable)
    case: tuple[CaseTable, ...] = table_list(CaseTable)
    envelope: dict[str, Any] | None = free_table(
        optional=True, doc="the operating envelope; its keys are declared by the envelope's "
                           "builder (hybridverify.automata.envelope, docs/envelope.md)")
