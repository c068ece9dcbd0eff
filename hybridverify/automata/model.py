"""The hybrid automaton model: H = (Q, R^n, Sigma, E, Phi) (2.23), as frozen dataclasses.

Thesis section 2.2: Q is the finite set of discrete states (here :class:`Mode`), R^n the
continuous state, Sigma the finite set of input events (``Automaton.events``), E the edges
(q_e, X_e, V_e, r_e, q_e^new) (:class:`Edge`: source, guard, event, reset, target) and Phi the
flows, one per mode (:class:`Maneuver` for a named closed-loop behaviour the simulation layer
binds to controllers, or :class:`ODE` for right-hand sides over the automaton's own
continuous variables).

The shape follows SpaceEx (locations with flows and invariants, transitions with guard and
assignment, variables with kinds), so that import and export stay possible.  Expressions are
ASTs of :mod:`hybridverify.automata.expr`.  Nothing here knows about vehicles.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

from hybridverify.automata.envelope import Envelope
from hybridverify.automata.expr import Bool, Node
from hybridverify.verdicts import Status

__all__ = ["VariableKind", "Variable", "Maneuver", "ODE", "Flow", "Mode", "Edge", "Property",
           "Case", "Automaton", "TRUE"]

VariableKind = Literal["discrete", "continuous", "timer"]
TRUE = Bool(True)


def _frozen(mapping: Mapping[str, Any] | None) -> Mapping[str, Any]:
    return MappingProxyType(dict(mapping or {}))


@dataclass(frozen=True)
class Variable:
    """A declared variable.

    ``discrete`` variables change only at jumps (resets); ``timer`` variables grow at rate 1 in
    every mode (SpaceEx clocks) and are reset by edges; both live in the executor.
    ``continuous`` variables are part of the continuous state x in R^n and evolve by the
    mode's flow (the :class:`~hybridverify.automata.system.ContinuousSystem` owns them).
    """

    name: str
    kind: VariableKind
    range: tuple[float, float]
    initial: float = 0.0
    unit: str = ""
    description: str = ""


@dataclass(frozen=True)
class Maneuver:
    """A flow given by name: the simulation layer binds it to a controller through a registry."""

    name: str
    params: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", _frozen(self.params))

    def __hash__(self) -> int:
        return hash((self.name, tuple(sorted(self.params))))


@dataclass(frozen=True)
class ODE:
    """A flow given as right-hand sides: d(var)/dt = expr, one per continuous variable."""

    rhs: Mapping[str, Node] = field(default_factory=dict)

    def __post_init__(self) -> None:
        object.__setattr__(self, "rhs", _frozen(self.rhs))

    def __hash__(self) -> int:
        return hash(tuple(self.rhs.items()))


Flow = Maneuver | ODE


@dataclass(frozen=True)
class Mode:
    """A discrete state q in Q: its flow F_q, an optional invariant, and whether runs end here."""

    name: str
    flow: Flow
    invariant: Node | None = None
    terminal: bool = False
    description: str = ""


@dataclass(frozen=True)
class Edge:
    """An edge e = (q_e, X_e, V_e, r_e, q_e^new) of (2.23).

    ``source`` None marks an *initial* edge: at t = 0 the enabled initial edge of highest
    priority picks the first mode.  ``event`` names an input event of Sigma: the edge is then
    enabled only at that event's instant (and when its guard also holds).  ``reset`` maps a
    variable to the expression of its new value, all evaluated in the state before the jump.
    Among enabled edges the highest ``priority`` fires; ties go to the edge declared first.
    """

    source: str | None
    target: str
    guard: Node = TRUE
    event: str | None = None
    reset: Mapping[str, Node] = field(default_factory=dict)
    priority: int = 0
    name: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "reset", _frozen(self.reset))
        if not self.name:
            src = self.source if self.source is not None else "<initial>"
            object.__setattr__(self, "name", f"{src}->{self.target}")

    def __hash__(self) -> int:
        return hash((self.name, self.source, self.target))

    @property
    def label(self) -> str:
        """``guard ?event / v := expr`` as drawn on the edge."""
        text = self.guard.to_text()
        if self.event:
            text += f" ?{self.event}"
        if self.reset:
            text += " / " + ", ".join(f"{k} := {v}" for k, v in self.reset.items())
        return text


@dataclass(frozen=True)
class Property:
    """A temporal property (see :mod:`hybridverify.automata.properties`) and its expectation."""

    name: str
    formula: Node
    text: str
    description: str = ""
    expect: Status = Status.HOLDS

    def __post_init__(self) -> None:
        object.__setattr__(self, "expect", Status(self.expect))


@dataclass(frozen=True)
class Case:
    """One run to check: initial values, input events, expected outcome, simulation data.

    ``data`` is free-form for the simulation layer (initial vehicle states, currents, ROV
    motion...).  ``initial`` overrides the declared initial values of variables.  ``events``
    lists (name, time) input events.  ``expect`` overrides a property's expected verdict for
    this case.  ``constants`` overrides constants of the automaton for this run (a what-if
    run: ``simulate --set``, an envelope run over uncertain constants); files do not set it,
    and :func:`hybridverify.check.run.run_case` runs the case on the automaton with them.
    """

    name: str
    number: int | None = None
    data: Mapping[str, Any] = field(default_factory=dict)
    events: tuple[tuple[str, float], ...] = ()
    expected: str | None = None
    initial: Mapping[str, float] = field(default_factory=dict)
    t_final: float | None = None
    expect: Mapping[str, Status] = field(default_factory=dict)
    description: str = ""
    constants: Mapping[str, float] = field(default_factory=dict)

    @property
    def key(self) -> int | str:
        """How results, certificates and ``--case`` name the case: its number, else its name
        (the loader keeps keys unambiguous)."""
        return self.number if self.number is not None else self.name

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", _frozen(self.data))
        object.__setattr__(self, "initial", _frozen(self.initial))
        object.__setattr__(self, "constants", _frozen(self.constants))
        object.__setattr__(self, "expect", _frozen({k: Status(v)
                                                    for k, v in dict(self.expect).items()}))
        object.__setattr__(self, "events", tuple((str(n), float(t)) for n, t in self.events))

    def __hash__(self) -> int:
        return hash((self.name, self.number))


@dataclass(frozen=True)
class Automaton:
    """A hybrid automaton with its properties and the cases it is checked on.

    Exactly one of ``initial_mode`` and ``initial_edges`` is given.  ``source``,
    ``locations`` (element key -> "[[edge]] #2 (name), line 17") and ``findings`` (warnings of
    the static checks) are bookkeeping of the loader and take no part in equality.
    ``envelope`` is the operating envelope of the file's ``[envelope]`` table
    (:mod:`hybridverify.automata.envelope`), None when the file declares none.
    """

    name: str
    variables: tuple[Variable, ...]
    modes: tuple[Mode, ...]
    edges: tuple[Edge, ...]
    initial_mode: str | None = None
    initial_edges: tuple[Edge, ...] = ()
    events: tuple[str, ...] = ()
    constants: Mapping[str, float] = field(default_factory=dict)
    properties: tuple[Property, ...] = ()
    cases: tuple[Case, ...] = ()
    robustness_aliases: Mapping[str, Node] = field(default_factory=dict)
    reach_spec: str | None = None
    t_final: float | None = None
    description: str = ""
    outcomes: tuple[str, ...] = ()
    metadata: Mapping[str, Any] = field(default_factory=dict)
    source: str | None = field(default=None, compare=False)
    locations: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    findings: tuple[Any, ...] = field(default=(), compare=False, repr=False)
    envelope: Envelope | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        for name in ("constants", "robustness_aliases", "metadata", "locations"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        if (self.initial_mode is None) == (not self.initial_edges):
            raise ValueError("give exactly one of initial_mode and initial_edges")

    def __hash__(self) -> int:
        return hash((self.name, len(self.modes), len(self.edges)))

    # look-ups
    def mode(self, name: str) -> Mode:
        for m in self.modes:
            if m.name == name:
                return m
        raise KeyError(name)

    def variable(self, name: str) -> Variable:
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def edge(self, name: str) -> Edge:
        for e in self.edges + self.initial_edges:
            if e.name == name:
                return e
        raise KeyError(name)

    def prop(self, name: str) -> Property:
        for p in self.properties:
            if p.name == name:
                return p
        raise KeyError(name)

    def case(self, key: str | int) -> Case:
        """A case by name, or by number when ``key`` is an int (or a string of digits)."""
        for c in self.cases:
            if c.name == key or (c.number is not None and str(c.number) == str(key)):
                return c
        raise KeyError(key)

    def outgoing(self, mode: str) -> tuple[Edge, ...]:
        return tuple(e for e in self.edges if e.source == mode)

    @property
    def mode_names(self) -> tuple[str, ...]:
        return tuple(m.name for m in self.modes)

    def variables_of(self, kind: VariableKind) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.kind == kind)

    def initial_targets(self) -> tuple[str, ...]:
        if self.initial_mode is not None:
            return (self.initial_mode,)
        return tuple(dict.fromkeys(e.target for e in self.initial_edges))

    def latch_name(self, event: str) -> str:
        """The latched quantity that is true from ``event``'s first occurrence on."""
        return f"{event}_received"

    def name_types(self) -> dict[str, str]:
        """Types of the names the automaton itself provides (not the simulation quantities)."""
        types = {"t": "number", "t_mode": "number"}
        types.update({c: "number" for c in self.constants})
        types.update({v.name: "number" for v in self.variables})
        types.update({self.latch_name(e): "boolean" for e in self.events})
        return types

    def to_dot(self, path: Any = None) -> str:
        """Graphviz DOT text; ``path`` (a Trace or edge names) highlights the taken edges."""
        from hybridverify.automata.dot import to_dot
        return to_dot(self, path)
