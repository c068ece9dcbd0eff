"""Load a hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23) from a TOML file.

Schema (full reference with examples: ``docs/automata-format.md``)::

    [automaton]                 # required
    name = "problem5"           # required
    description = "..."
    initial_mode = "los"        # exactly one of initial_mode and [[initial]]
    events = ["abort_cmd"]      # input events Sigma; each E also gives the latch E_received
    reach_spec = "problem5"     # name of the reach spec the supervisor uses
    t_final = 200.0             # default horizon of a run (s)
    outcomes = ["docked", "aborted"]   # allowed values of case.expected
    metadata = { ... }          # free-form

    [constants]                 # name = number; usable in every expression
    g = 9.81

    [robustness]                # boolean quantity = numeric companion, > 0 where it is true
    in_safety_zone = "5.0 - dist_rov"

    [[variable]]                # name, kind (discrete | continuous | timer), range, initial
    name = "h"
    kind = "continuous"
    range = [-1.0, 20.0]
    initial = 10.0
    unit = "m"

    [[mode]]                    # name; a flow: maneuver (+ params) OR ode; invariant; terminal
    name = "fly"
    ode = { h = "v", v = "-g" } # one right-hand side per continuous variable
    invariant = "h >= -1e-6"
    terminal = false

    [[initial]]                 # initial edges chosen by guard (instead of initial_mode)
    target = "fly"
    guard = "true"
    priority = 0
    reset = { }

    [[edge]]                    # source, target, guard, event, reset, priority, name
    name = "bounce"
    source = "fly"
    target = "fly"
    guard = "h <= 0 and v < 0"
    reset = { v = "-c * v" }

    [[property]]                # name, formula (see properties.py), expect, description
    name = "above_ground"
    formula = "always h >= -1e-6"

    [envelope]                  # the operating envelope (docs/envelope.md): claim, runs,
    claim = "..."               # base_case, events = { E = [t0, t1] }; an ODE automaton:
    initial = { h = [5.0, 12.0] }   # initial = { var = [lo, hi] },
    uncertain = { g = [9.7, 9.9] }  # uncertain = { constant = [lo, hi] }; a supervisor: the
                                # simulation layer's keys (start, heading, current, ...)

    [[case]]                    # name and/or number, expected, t_final, initial, events,
    number = 1                  # expect (property -> verdict), data (free-form for the
    expected = "rests"          # simulation layer), description
    initial = { h = 10.0 }
    events = [{ name = "abort_cmd", time = 30.0 }]
    data = { current = [0.0, 0.7, 0.0] }

The caller tells the loader what the simulation layer offers: ``maneuvers`` (names, or name ->
allowed parameter names) and ``quantities`` (names, or name -> :class:`Quantity` / kind).
With neither, only ODE automata over their own variables load.

The shape of every table (keys, kinds of value, defaults) is declared in
:mod:`hybridverify.automata.file_tables` and checked by :func:`hybridverify.schema.load`; this
module parses the expressions and checks what relates tables (names, modes, events,
properties, ranges of initial values).  Every problem is an
:class:`~hybridverify.errors.InputError` carrying the file, a location (the TOML table path,
the key and a line number) and a hint.  ``tomllib`` gives no positions, so lines are found by
scanning the raw text (:mod:`hybridverify.source_map`): they point at the key's line, or the
table header when the key sits in an inline table.  Unknown keys are errors with the closest
allowed key suggested.  After parsing, the static checks of
:mod:`hybridverify.automata.static_checks` run; in strict mode (default) their errors raise, and the
warnings are kept in ``automaton.findings``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any, NoReturn

from hybridverify.automata import static_checks
from hybridverify.automata.envelope import EnvelopeBuilder, build_ode_envelope
from hybridverify.automata.expr import (
    RESERVED, Bool, Node, Num, check_type, free_names, is_identifier, parse,
)
from hybridverify.automata.model import (
    ODE, Automaton, Case, Edge, Maneuver, Mode, Property, Variable,
)
from hybridverify.automata.properties import check_formula, parse_formula
from hybridverify.automata.system import Quantity
from hybridverify.automata.file_tables import (
    AutomatonFile, AutomatonTable, CaseTable, EdgeTable, InitialTable, ModeTable,
    PropertyTable, VariableTable,
)
from hybridverify.errors import InputError, did_you_mean
from hybridverify.schema import (NON_FINITE_HINT, Place, check_keys, declared_keys, parse_toml,
                                 show)
from hybridverify.schema import load as load_table
from hybridverify.source_map import SourceMap

__all__ = ["load", "loads", "TOP_KEYS"]

TOP_KEYS = declared_keys(AutomatonFile)


def load(path: str | Path, *, maneuvers: Collection[str] | Mapping[str, Any] | None = None,
         quantities: Collection[str] | Mapping[str, Any] | None = None, strict: bool = True,
         require_cases: bool = False, case_keys: Collection[str] | None = None,
         envelope: EnvelopeBuilder | None = None) -> Automaton:
    """Load and check an automaton file.

    ``maneuvers``: maneuver names the simulation layer binds, or a mapping name -> allowed
    parameter names, or name -> its parameter dataclass (None or a factory: any parameters).
    ``quantities``: quantity names, or a mapping name -> :class:`Quantity` or
    ``"number"``/``"boolean"``.  ``require_cases``: a file
    without ``[[case]]`` is an error.  ``case_keys``: allowed keys of ``case.data``.
    ``strict``: static-check errors raise (else they are kept in ``findings``).
    ``envelope``: the builder of the file's ``[envelope]`` table
    (:data:`~hybridverify.automata.envelope.EnvelopeBuilder`, from the simulation layer's
    ``loader_registry()``); without one an ODE automaton gets
    :func:`~hybridverify.automata.envelope.build_ode_envelope` and a supervisor (modes that
    name maneuvers) no envelope.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("automaton file not found", file=str(p),
                         hint="give a path to a .toml file or a built-in name") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read automaton file: {exc}", file=str(p)) from None
    return loads(text, file=str(p), maneuvers=maneuvers, quantities=quantities, strict=strict,
                 require_cases=require_cases, case_keys=case_keys, envelope=envelope)


def loads(text: str, *, file: str = "<string>",
          maneuvers: Collection[str] | Mapping[str, Any] | None = None,
          quantities: Collection[str] | Mapping[str, Any] | None = None, strict: bool = True,
          require_cases: bool = False, case_keys: Collection[str] | None = None,
          envelope: EnvelopeBuilder | None = None) -> Automaton:
    """:func:`load` from TOML text (``file`` names it in messages)."""
    return _Loader(text, file, maneuvers, quantities, require_cases, case_keys,
                   envelope).run(strict)


class _Loader:
    def __init__(self, text: str, file: str, maneuvers: Any, quantities: Any,
                 require_cases: bool, case_keys: Collection[str] | None,
                 envelope: EnvelopeBuilder | None = None) -> None:
        self.envelope = envelope
        self.text = text
        self.file = file
        self.src = SourceMap(text)
        self.top = Place(file=file, source=self.src)
        if maneuvers is None:
            self.maneuvers: dict[str, Collection[str] | None] = {}
        elif isinstance(maneuvers, Mapping):
            self.maneuvers = {k: _param_names(v) for k, v in maneuvers.items()}
        else:
            self.maneuvers = {k: None for k in maneuvers}
        self.quantities: dict[str, Quantity] = static_checks._norm_quantities(quantities) or {}
        self.require_cases = require_cases
        self.case_keys = None if case_keys is None else tuple(case_keys)
        self.locations: dict[str, str] = {}

    # -------------------------------------------------------------------- errors & names
    def fail(self, message: str, loc: str, hint: str | None = None) -> NoReturn:
        raise InputError(message, file=self.file, location=loc, hint=hint)

    def ident(self, name: str, loc: str, what: str) -> str:
        if not is_identifier(name):
            self.fail(f"{what} `{name}` is not a valid name", loc,
                      "use letters, digits and `_`, starting with a letter")
        return name

    def declared_name(self, value: Any, loc: str, what: str) -> str:
        name = self.ident(value, loc, what)
        if name in RESERVED:
            self.fail(f"{what} `{name}` is a reserved word", loc, "choose another name")
        return name

    def expr(self, value: Any, expect: str, loc: str, what: str) -> Node:
        """An expression from a string (or a bare number / boolean) checked against names."""
        if isinstance(value, bool):
            if expect != "boolean":
                self.fail(f"{what} must be a number expression, got {show(value)}", loc)
            return Bool(value)
        if isinstance(value, (int, float)):
            if expect != "number":
                self.fail(f"{what} must be a condition, got the number {value}", loc,
                          "write a comparison such as `x > 0`, or `true`")
            if not math.isfinite(value):
                self.fail(f"{what} must be finite, got {value}", loc, NON_FINITE_HINT)
            return Num(float(value))
        if not isinstance(value, str):
            self.fail(f"{what} must be an expression string, got {show(value)}", loc)
        node = parse(value, file=self.file, location=loc, what=what)
        for name in sorted(free_names(node)):
            if name not in self.types:
                hint = did_you_mean(name, self.types) or _known_hint(self.types)
                self.fail(f"{what} `{value}` uses unknown name `{name}`", loc, hint)
        check_type(node, expect, self.types, text=value, file=self.file, location=loc, what=what)
        return node

    # --------------------------------------------------------------------------------- run
    def run(self, strict: bool) -> Automaton:
        doc = parse_toml(self.text, file=self.file)
        f = load_table(AutomatonFile, doc, self.top)
        auto = f.automaton
        aw = self.top.child("automaton").where
        self.locations["automaton"] = aw()

        # names: constants, events, variables
        self.types: dict[str, str] = {"t": "number", "t_mode": "number"}
        self.origin: dict[str, str] = {"t": "built-in time", "t_mode": "built-in time in mode"}
        for q in self.quantities.values():
            self.types[q.name] = q.kind
            self.origin[q.name] = "a simulation quantity"
        constants = self.constants(f.constants)
        events = self.events(auto.events, aw("events"))
        variables = self.variables(f.variable)
        aliases = self.aliases(f.robustness)
        modes = self.modes(f.mode, variables)
        mode_names = [m.name for m in modes]
        initial_mode, initial_edges = self.initial(f.initial, auto, mode_names, variables)
        edges = self.edges(f.edge, mode_names, variables, events)
        properties = self.properties(f.property, events, mode_names)
        cases = self.cases(f.case, variables, events, properties, auto.outcomes)

        try:
            automaton = Automaton(
                name=auto.name, variables=tuple(variables.values()), modes=tuple(modes),
                edges=tuple(edges), initial_mode=initial_mode, initial_edges=tuple(initial_edges),
                events=tuple(events), constants=constants, properties=tuple(properties),
                cases=tuple(cases), robustness_aliases=aliases, reach_spec=auto.reach_spec,
                t_final=auto.t_final, description=auto.description, outcomes=auto.outcomes,
                metadata=auto.metadata, source=self.file, locations=self.locations)
        except ValueError as exc:  # pragma: no cover - guarded by initial() above
            self.fail(str(exc), aw())
        findings = static_checks.check(automaton, maneuvers=set(self.maneuvers),
                                quantities=self.quantities)
        if strict:
            static_checks.raise_on_errors(findings, self.file)
        object.__setattr__(automaton, "findings", tuple(findings))
        if f.envelope is not None:
            builder = self.envelope
            if builder is None and not any(isinstance(m.flow, Maneuver) for m in modes):
                builder = build_ode_envelope
            if builder is not None:   # a supervisor's envelope needs the simulation layer's
                place = self.top.child("envelope")
                self.locations["envelope"] = place.where()
                object.__setattr__(automaton, "envelope", builder(f.envelope, place, automaton))
        return automaton

    # ---------------------------------------------------------------------------- sections
    def element(self, array: str, i: int, label: str | None) -> Place:
        return self.top.element(array, i, label)

    def claim(self, name: str, what: str, loc: str) -> None:
        if name in self.origin:
            self.fail(f"{what} `{name}` clashes with {self.origin[name]}", loc,
                      "names of constants, variables, events and quantities must differ")
        self.origin[name] = f"the {what} declared at {loc}"

    def constants(self, table: Mapping[str, float]) -> dict[str, float]:
        place = self.top.child("constants")
        for key in table:
            loc = place.where(key)
            self.declared_name(key, loc, "constant")
            self.claim(key, "constant", loc)
            self.types[key] = "number"
        return dict(table)

    def events(self, names: tuple[str, ...], loc: str) -> list[str]:
        out: list[str] = []
        for e in names:
            name = self.declared_name(e, loc, "event")
            if name in out:
                self.fail(f"event `{name}` is declared twice", loc)
            self.claim(name, "event", loc)
            latch = f"{name}_received"
            self.claim(latch, "event latch", loc)
            self.types[latch] = "boolean"
            out.append(name)
        return out

    def variables(self, tables: tuple[VariableTable, ...]) -> dict[str, Variable]:
        out: dict[str, Variable] = {}
        for i, v in enumerate(tables):
            w = self.element("variable", i, v.name).where
            name = self.declared_name(v.name, w("name"), "variable name")
            if name in out:
                self.fail(f"duplicate variable `{name}`", w("name"),
                          f"`{name}` is already declared at {self.locations[f'variable:{name}']}")
            lo, hi = v.range
            initial = min(max(0.0, lo), hi) if v.initial is None else v.initial
            if not lo <= initial <= hi:
                self.fail(f"initial value {initial:g} of `{name}` is outside its range "
                          f"[{lo:g}, {hi:g}]", w("initial"))
            if name in self.quantities and v.kind != "continuous":
                self.fail(f"{v.kind} variable `{name}` clashes with a simulation quantity",
                          w("name"))
            if name not in self.quantities:
                self.claim(name, "variable", w("name"))
            self.types[name] = "number"
            self.locations[f"variable:{name}"] = w()
            out[name] = Variable(name, v.kind, (lo, hi), initial, v.unit,  # type: ignore[arg-type]
                                 v.description)
        return out

    def aliases(self, table: Mapping[str, Any]) -> dict[str, Node]:
        place = self.top.child("robustness")
        self.locations["robustness"] = place.where()
        out = {}
        for key, value in table.items():
            loc = place.where(key)
            kind = self.types.get(key)
            if kind is None:
                self.fail(f"robustness alias for unknown quantity `{key}`", loc,
                          did_you_mean(key, self.types) or "aliases are for boolean quantities")
            if kind == "number":
                self.fail(f"`{key}` is a number: only boolean quantities take a robustness alias",
                          loc, "a numeric quantity already has a distance")
            out[key] = self.expr(value, "number", loc, f"robustness alias of `{key}`")
        return out

    def params(self, params: dict[str, Any], maneuver: str, loc: str) -> dict[str, Any]:
        allowed = self.maneuvers.get(maneuver)
        if allowed is not None:
            for key in params:
                if key not in allowed:
                    self.fail(f"maneuver `{maneuver}` has no parameter `{key}`", loc,
                              did_you_mean(key, allowed) or "parameters: " +
                              (", ".join(sorted(allowed)) or "none"))
        return params

    def modes(self, tables: tuple[ModeTable, ...],
              variables: Mapping[str, Variable]) -> list[Mode]:
        if not tables:
            self.fail("the automaton has no [[mode]]", "top level", "declare at least one mode")
        out: list[Mode] = []
        seen: dict[str, str] = {}
        continuous = [v for v in variables.values() if v.kind == "continuous"]
        for i, m in enumerate(tables):
            w = self.element("mode", i, m.name).where
            name = self.ident(m.name, w("name"), "mode name")
            if name in seen:
                self.fail(f"duplicate mode name `{name}`", w("name"),
                          f"`{name}` is already declared at {seen[name]}")
            seen[name] = w()
            self.locations[f"mode:{name}"] = w()
            has_m, has_o = m.maneuver is not None, m.ode is not None
            if has_m and has_o:
                self.fail(f"mode `{name}` has both `maneuver` and `ode`", w(),
                          "a mode has one flow: a named maneuver or ODEs")
            if not has_m and not has_o:
                self.fail(f"mode `{name}` has no flow", w(),
                          'add maneuver = "..." or ode = { var = "expr" }')
            if m.params is not None and not has_m:
                self.fail(f"mode `{name}` has `params` but no `maneuver`", w("params"))
            flow: Maneuver | ODE
            if m.maneuver is not None:
                man = m.maneuver
                if man not in self.maneuvers:
                    hint = (did_you_mean(man, self.maneuvers) or
                            ("known maneuvers: " + ", ".join(sorted(self.maneuvers))
                             if self.maneuvers else "no maneuvers are registered with this "
                             "loader: ODE-only automata use ode = {...}"))
                    self.fail(f"unknown maneuver `{man}` in mode `{name}`", w("maneuver"), hint)
                flow = Maneuver(man, self.params(m.params or {}, man, w("params")))
            else:
                rhs: dict[str, Node] = {}
                for var, text in (m.ode or {}).items():
                    v = variables.get(var)
                    loc = w(f"ode.{var}")
                    if v is None:
                        self.fail(f"ODE for undeclared variable `{var}` in mode `{name}`", loc,
                                  did_you_mean(var, variables) or "declare it as a [[variable]]")
                    if v.kind != "continuous":
                        self.fail(f"ODE for {v.kind} variable `{var}` in mode `{name}`", loc,
                                  "only continuous variables have flows; timers grow at rate 1 "
                                  "and discrete variables change by resets")
                    rhs[var] = self.expr(text, "number", loc, f"ODE of `{var}`")
                for v in continuous:
                    if v.name not in rhs:
                        self.fail(f"mode `{name}` gives no ODE for continuous variable "
                                  f"`{v.name}`", w("ode"), f'add {v.name} = "0" if it is constant')
                flow = ODE(rhs)
            invariant = None
            if m.invariant is not None:
                invariant = self.expr(m.invariant, "boolean", w("invariant"), "invariant")
            out.append(Mode(name, flow, invariant, m.terminal, m.description))
        return out

    def reset(self, table: Mapping[str, Any], loc: str,
              variables: Mapping[str, Variable]) -> dict[str, Node]:
        out = {}
        for var, text in table.items():
            if var in ("t", "t_mode"):
                self.fail(f"`{var}` cannot be reset", loc,
                          "t_mode restarts by itself on every jump; declare a timer variable "
                          "for a clock you reset")
            if var not in variables:
                self.fail(f"reset of undeclared variable `{var}`", loc,
                          did_you_mean(var, variables) or "declare it as a [[variable]]")
            out[var] = self.expr(text, "number", loc, f"reset of `{var}`")
        return out

    def initial(self, tables: tuple[InitialTable, ...], auto: AutomatonTable,
                modes: list[str], variables: Mapping[str, Variable]
                ) -> tuple[str | None, list[Edge]]:
        aw = self.top.child("automaton").where
        has_mode = auto.initial_mode is not None
        if has_mode and tables:
            self.fail("both `initial_mode` and [[initial]] are given", aw("initial_mode"),
                      "keep one: a fixed initial mode, or initial edges chosen by guard")
        if not has_mode and not tables:
            self.fail("no initial mode", aw(),
                      'add initial_mode = "..." to [automaton], or [[initial]] edges')
        if auto.initial_mode is not None:
            mode = auto.initial_mode
            if mode not in modes:
                self.fail(f"initial mode `{mode}` does not exist", aw("initial_mode"),
                          did_you_mean(mode, modes) or "modes: " + ", ".join(modes))
            return mode, []
        edges = []
        for i, e in enumerate(tables):
            w = self.element("initial", i, e.name).where
            self.locations[f"initial:{i}"] = w()
            if e.target not in modes:
                self.fail(f"initial edge enters unknown mode `{e.target}`", w("target"),
                          did_you_mean(e.target, modes) or "modes: " + ", ".join(modes))
            guard = self.expr(e.guard, "boolean", w("guard"), "guard")
            reset = self.reset(e.reset, w("reset"), variables)
            name = e.name if e.name is not None else f"<initial>->{e.target}#{i + 1}"
            edges.append(Edge(None, e.target, guard, None, reset, e.priority, name))
        return None, edges

    def edges(self, tables: tuple[EdgeTable, ...], modes: list[str],
              variables: Mapping[str, Variable], events: list[str]) -> list[Edge]:
        out: list[Edge] = []
        names: set[str] = set()
        for i, e in enumerate(tables):
            w = self.element("edge", i, e.name).where
            for end, mode in (("source", e.source), ("target", e.target)):
                if mode not in modes:
                    self.fail(f"edge {end} `{mode}` is not a mode", w(end),
                              did_you_mean(mode, modes) or "modes: " + ", ".join(modes))
            if e.name is not None:
                name = e.name
                if name in names:
                    self.fail(f"duplicate edge name `{name}`", w("name"))
            else:
                name = f"{e.source}->{e.target}"
                k = 2
                while name in names:
                    name = f"{e.source}->{e.target}#{k}"
                    k += 1
            names.add(name)
            self.locations[f"edge:{name}"] = w()
            guard = self.expr(e.guard, "boolean", w("guard"), "guard")
            if e.event is not None and e.event not in events:
                self.fail(f"edge waits for undeclared event `{e.event}`", w("event"),
                          did_you_mean(e.event, events) or
                          "declare it in [automaton] events = [...]")
            reset = self.reset(e.reset, w("reset"), variables)
            out.append(Edge(e.source, e.target, guard, e.event, reset, e.priority, name))
        return out

    def properties(self, tables: tuple[PropertyTable, ...], events: list[str],
                   modes: list[str]) -> list[Property]:
        out: list[Property] = []
        for i, p in enumerate(tables):
            w = self.element("property", i, p.name).where
            name = self.ident(p.name, w("name"), "property name")
            if any(q.name == name for q in out):
                self.fail(f"duplicate property `{name}`", w("name"))
            node = parse_formula(p.formula, file=self.file, location=w("formula"))
            check_formula(node, self.types, events=events, modes=modes, known=self.types,
                          text=p.formula, file=self.file, location=w("formula"))
            self.locations[f"property:{name}"] = w()
            out.append(Property(name, node, p.formula, p.description,
                                p.expect))  # type: ignore[arg-type]
        return out

    def cases(self, tables: tuple[CaseTable, ...], variables: Mapping[str, Variable],
              events: list[str], properties: list[Property],
              outcomes: tuple[str, ...]) -> list[Case]:
        if self.require_cases and not tables:
            self.fail("the automaton has no [[case]]", "top level",
                      "this command needs the cases to check: add [[case]] tables")
        out: list[Case] = []
        prop_names = [p.name for p in properties]
        for i, c in enumerate(tables):
            if c.name is None and c.number is None:
                self.fail("case has neither `name` nor `number`", self.element("case", i,
                                                                                None).where())
            name = c.name if c.name is not None else f"case{c.number}"
            place = self.element("case", i, name)
            w = place.where
            for prev in out:
                if prev.name == name or (c.number is not None and prev.number == c.number):
                    self.fail(f"duplicate case `{name}`",
                              w("name" if c.name is not None else "number"))
                # a case is keyed by its number, else its name (check, certificates): a name
                # that reads as another case's number would make `--case` and a tube claim's
                # case key ambiguous
                if (c.name is not None and prev.number is not None
                        and c.name == str(prev.number)) or (
                        c.number is not None and prev.name == str(c.number)):
                    self.fail(f"case name `{c.name if c.name is not None else prev.name}` is "
                              "also another case's number", w("name" if c.name is not None
                                                               else "number"),
                              "give the case a name that is not a number of another case")
            if c.expected is not None and outcomes and c.expected not in outcomes:
                self.fail(f"unknown outcome `{c.expected}`", w("expected"),
                          did_you_mean(c.expected, outcomes) or "outcomes: " +
                          ", ".join(outcomes))
            initial = {}
            for var, x in c.initial.items():
                v = variables.get(var)
                if v is None:
                    self.fail(f"case sets undeclared variable `{var}`", w("initial"),
                              did_you_mean(var, variables))
                if not v.range[0] <= x <= v.range[1]:
                    self.fail(f"initial value {x:g} of `{var}` is outside its range "
                              f"[{v.range[0]:g}, {v.range[1]:g}]", w("initial"))
                initial[var] = x
            evs = []
            for ev in c.events:
                if ev.name not in events:
                    self.fail(f"case event `{ev.name}` is not declared", w("events"),
                              did_you_mean(ev.name, events) or
                              "declare it in [automaton] events = [...]")
                evs.append((ev.name, ev.time))
            for pname in c.expect:
                if pname not in prop_names:
                    self.fail(f"case expects a verdict for unknown property `{pname}`",
                              w("expect"), did_you_mean(pname, prop_names))
            if self.case_keys is not None:   # the keys the simulation layer's case data declares
                check_keys(c.data, self.case_keys, place.child("data"),
                           noun="unknown case data key")
            self.locations[f"case:{name}"] = w()
            out.append(Case(name, c.number, c.data, tuple(evs), c.expected, initial, c.t_final,
                            dict(c.expect), c.description))
        return out


def _param_names(spec: Any) -> set[str] | None:
    """Allowed parameter names from a registry value: names, a params dataclass, or None.

    Anything else (a factory function, say) allows any parameters: the simulation layer then
    validates them when it builds the maneuver.
    """
    if spec is None or isinstance(spec, (str, bytes)):
        return None
    if dataclasses.is_dataclass(spec):
        return {f.name for f in dataclasses.fields(spec)}
    if isinstance(spec, Collection):
        return {str(v) for v in spec}
    return None


def _known_hint(types: Mapping[str, str]) -> str:
    names = sorted(types)
    shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
    return f"known names: {shown}"
