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

    [[case]]                    # name and/or number, expected, t_final, initial, events,
    number = 1                  # expect (property -> verdict), data (free-form for the
    expected = "rests"          # simulation layer), description
    initial = { h = 10.0 }
    events = [{ name = "abort_cmd", time = 30.0 }]
    data = { current = [0.0, 0.7, 0.0] }

The caller tells the loader what the simulation layer offers: ``maneuvers`` (names, or name ->
allowed parameter names) and ``quantities`` (names, or name -> :class:`Quantity` / kind).
With neither, only ODE automata over their own variables load.

Every problem is an :class:`~hybridverify.errors.InputError` carrying the file, a location
(the TOML table path, the key and a line number) and a hint.  ``tomllib`` gives no positions,
so lines are found by scanning the raw text (:mod:`hybridverify.automata.tomlpos`): they point
at the key's line, or the table header when the key sits in an inline table.  Unknown keys are
errors with the closest allowed key suggested.  After parsing, the static checks of
:mod:`hybridverify.automata.static_checks` run; in strict mode (default) their errors raise, and the
warnings are kept in ``automaton.findings``.
"""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any, NoReturn

from hybridverify.automata import static_checks
from hybridverify.automata.expr import (
    RESERVED, Bool, Node, Num, check_type, free_names, is_identifier, parse,
)
from hybridverify.automata.model import (
    ODE, Automaton, Case, Edge, Maneuver, Mode, Property, Variable,
)
from hybridverify.automata.properties import check_formula, parse_formula
from hybridverify.automata.system import Quantity
from hybridverify.automata.tomlpos import SourceMap
from hybridverify.errors import InputError, did_you_mean

__all__ = ["load", "loads", "TOP_KEYS"]

TOP_KEYS = ("automaton", "constants", "robustness", "variable", "mode", "initial", "edge",
            "property", "case")
AUTOMATON_KEYS = ("name", "description", "initial_mode", "events", "reach_spec", "t_final",
                  "outcomes", "metadata")
VARIABLE_KEYS = ("name", "kind", "range", "initial", "unit", "description")
MODE_KEYS = ("name", "description", "maneuver", "params", "ode", "invariant", "terminal")
EDGE_KEYS = ("name", "source", "target", "guard", "event", "reset", "priority", "description")
INITIAL_KEYS = ("name", "target", "guard", "reset", "priority", "description")
PROPERTY_KEYS = ("name", "formula", "description", "expect")
CASE_KEYS = ("name", "number", "description", "expected", "t_final", "initial", "events",
             "expect", "data")
EVENT_KEYS = ("name", "time")
KINDS = ("discrete", "continuous", "timer")
VERDICTS = ("holds", "violated", "unknown")


def load(path: str | Path, *, maneuvers: Collection[str] | Mapping[str, Any] | None = None,
         quantities: Collection[str] | Mapping[str, Any] | None = None, strict: bool = True,
         require_cases: bool = False, case_keys: Collection[str] | None = None) -> Automaton:
    """Load and check an automaton file.

    ``maneuvers``: maneuver names the simulation layer binds, or a mapping name -> allowed
    parameter names, or name -> its parameter dataclass (None or a factory: any parameters).
    ``quantities``: quantity names, or a mapping name -> :class:`Quantity` or
    ``"number"``/``"boolean"``.  ``require_cases``: a file
    without ``[[case]]`` is an error.  ``case_keys``: allowed keys of ``case.data``.
    ``strict``: static-check errors raise (else they are kept in ``findings``).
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
                 require_cases=require_cases, case_keys=case_keys)


def loads(text: str, *, file: str = "<string>",
          maneuvers: Collection[str] | Mapping[str, Any] | None = None,
          quantities: Collection[str] | Mapping[str, Any] | None = None, strict: bool = True,
          require_cases: bool = False, case_keys: Collection[str] | None = None) -> Automaton:
    """:func:`load` from TOML text (``file`` names it in messages)."""
    return _Loader(text, file, maneuvers, quantities, require_cases, case_keys).run(strict)


class _Loader:
    def __init__(self, text: str, file: str, maneuvers: Any, quantities: Any,
                 require_cases: bool, case_keys: Collection[str] | None) -> None:
        self.text = text
        self.file = file
        self.src = SourceMap(text)
        if maneuvers is None:
            self.maneuvers: dict[str, Collection[str] | None] = {}
        elif isinstance(maneuvers, Mapping):
            self.maneuvers = {k: _param_names(v) for k, v in maneuvers.items()}
        else:
            self.maneuvers = {k: None for k in maneuvers}
        self.quantities: dict[str, Quantity] = static_checks._norm_quantities(quantities) or {}
        self.require_cases = require_cases
        self.case_keys = None if case_keys is None else set(case_keys)
        self.locations: dict[str, str] = {}

    # -------------------------------------------------------------------- errors & places
    def where(self, table: str, index: int | None = None, key: str | None = None,
              label: str | None = None) -> str:
        if index is None:
            head = f"[{table}]" if table else "top level"
        else:
            head = f"[[{table}]] #{index + 1}" + (f" ({label})" if label else "")
        if key:
            head += f" key `{key}`"
        line = self.src.line(table, index, key)
        if line is not None:
            head += f", line {line}"
        return head

    def fail(self, message: str, loc: str, hint: str | None = None) -> NoReturn:
        raise InputError(message, file=self.file, location=loc, hint=hint)

    def keys(self, table: Mapping[str, Any], allowed: tuple[str, ...], tname: str,
             index: int | None = None, label: str | None = None) -> None:
        for key in table:
            if key not in allowed:
                hint = did_you_mean(key, allowed) or "allowed keys: " + ", ".join(allowed)
                self.fail(f"unknown key `{key}`", self.where(tname, index, key, label), hint)

    # ----------------------------------------------------------------------- value helpers
    def number(self, value: Any, loc: str, what: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{what} must be a number, got {_show(value)}", loc)
        if not math.isfinite(value):
            self.fail(f"{what} must be finite, got {value}", loc,
                      "nan and inf are not allowed; give a finite bound")
        return float(value)

    def string(self, value: Any, loc: str, what: str) -> str:
        if not isinstance(value, str):
            self.fail(f"{what} must be a string, got {_show(value)}", loc)
        return value

    def ident(self, value: Any, loc: str, what: str) -> str:
        name = self.string(value, loc, what)
        if not is_identifier(name):
            self.fail(f"{what} `{name}` is not a valid name", loc,
                      "use letters, digits and `_`, starting with a letter")
        return name

    def declared_name(self, value: Any, loc: str, what: str) -> str:
        name = self.ident(value, loc, what)
        if name in RESERVED:
            self.fail(f"{what} `{name}` is a reserved word", loc, "choose another name")
        return name

    def table(self, value: Any, loc: str, what: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            self.fail(f"{what} must be a table, got {_show(value)}", loc)
        return value

    def array_of_tables(self, doc: Mapping[str, Any], key: str) -> list[dict[str, Any]]:
        value = doc.get(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            self.fail(f"`{key}` must be an array of tables, written [[{key}]]",
                      self.where("", None, key), f"start every entry with its own [[{key}]] line")
        return value

    def finite_tree(self, value: Any, loc: str, what: str) -> None:
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(f"{what} contains the non-finite number {value}", loc,
                      "nan and inf are not allowed")
        if isinstance(value, dict):
            for k, v in value.items():
                self.finite_tree(v, loc, f"{what}.{k}")
        if isinstance(value, list):
            for v in value:
                self.finite_tree(v, loc, what)

    def expr(self, value: Any, expect: str, loc: str, what: str) -> Node:
        """An expression from a string (or a bare number / boolean) checked against names."""
        if isinstance(value, bool):
            if expect != "boolean":
                self.fail(f"{what} must be a number expression, got {_show(value)}", loc)
            return Bool(value)
        if isinstance(value, (int, float)):
            if expect != "number":
                self.fail(f"{what} must be a condition, got the number {value}", loc,
                          "write a comparison such as `x > 0`, or `true`")
            return Num(self.number(value, loc, what))
        if not isinstance(value, str):
            self.fail(f"{what} must be an expression string, got {_show(value)}", loc)
        node = parse(value, file=self.file, location=loc, what=what)
        for name in sorted(free_names(node)):
            if name not in self.types:
                hint = did_you_mean(name, self.types) or _known_hint(self.types)
                self.fail(f"{what} `{value}` uses unknown name `{name}`", loc, hint)
        check_type(node, expect, self.types, text=value, file=self.file, location=loc, what=what)
        return node

    # --------------------------------------------------------------------------------- run
    def run(self, strict: bool) -> Automaton:
        try:
            doc = tomllib.loads(self.text)
        except tomllib.TOMLDecodeError as exc:
            msg = str(exc)
            m = re.search(r"at line (\d+), column (\d+)", msg)
            loc = f"line {m.group(1)}, column {m.group(2)}" if m else None
            self.fail(f"TOML syntax error: {re.sub(r' [(]at line.*[)]', '', msg)}", loc or "",
                      "see https://toml.io for the syntax")
        for key in doc:
            if key not in TOP_KEYS:
                hint = did_you_mean(key, TOP_KEYS) or "top-level tables: " + ", ".join(TOP_KEYS)
                self.fail(f"unknown top-level key `{key}`", self.where("", None, key), hint)
        if "automaton" not in doc:
            self.fail("missing [automaton] table", "top level",
                      'start the file with [automaton] and name = "..."')
        auto = self.table(doc["automaton"], self.where("", None, "automaton"), "[automaton]")
        self.keys(auto, AUTOMATON_KEYS, "automaton")
        aw = lambda k=None: self.where("automaton", None, k)  # noqa: E731
        self.locations["automaton"] = aw()
        if "name" not in auto:
            self.fail("[automaton] has no `name`", aw(), 'add name = "..."')
        name = self.string(auto["name"], aw("name"), "automaton name")
        if not name.strip():
            self.fail("automaton name is empty", aw("name"))
        description = self.string(auto.get("description", ""), aw("description"), "description")
        reach_spec = auto.get("reach_spec")
        if reach_spec is not None:
            reach_spec = self.string(reach_spec, aw("reach_spec"), "reach_spec")
        t_final = auto.get("t_final")
        if t_final is not None:
            t_final = self.number(t_final, aw("t_final"), "t_final")
            if t_final <= 0:
                self.fail(f"t_final must be positive, got {t_final:g}", aw("t_final"))
        outcomes = auto.get("outcomes", [])
        if not isinstance(outcomes, list):
            self.fail("outcomes must be an array of strings", aw("outcomes"))
        outcomes = tuple(self.string(o, aw("outcomes"), "outcome") for o in outcomes)
        metadata = self.table(auto.get("metadata", {}), aw("metadata"), "metadata")
        self.finite_tree(metadata, aw("metadata"), "metadata")

        # names: constants, events, variables
        self.types: dict[str, str] = {"t": "number", "t_mode": "number"}
        self.origin: dict[str, str] = {"t": "built-in time", "t_mode": "built-in time in mode"}
        for q in self.quantities.values():
            self.types[q.name] = q.kind
            self.origin[q.name] = "a simulation quantity"
        constants = self.constants(doc)
        events = self.events(auto, aw("events"))
        variables = self.variables(doc)
        aliases = self.aliases(doc)
        modes = self.modes(doc, variables)
        mode_names = [m.name for m in modes]
        initial_mode, initial_edges = self.initial(doc, auto, mode_names, variables)
        edges = self.edges(doc, mode_names, variables, events)
        properties = self.properties(doc, events, mode_names)
        cases = self.cases(doc, variables, events, properties, outcomes)

        try:
            automaton = Automaton(
                name=name, variables=tuple(variables.values()), modes=tuple(modes),
                edges=tuple(edges), initial_mode=initial_mode, initial_edges=tuple(initial_edges),
                events=tuple(events), constants=constants, properties=tuple(properties),
                cases=tuple(cases), robustness_aliases=aliases, reach_spec=reach_spec,
                t_final=t_final, description=description, outcomes=outcomes,
                metadata=metadata, source=self.file, locations=self.locations)
        except ValueError as exc:  # pragma: no cover - guarded by initial() above
            self.fail(str(exc), aw())
        findings = static_checks.check(automaton, maneuvers=set(self.maneuvers),
                                quantities=self.quantities)
        if strict:
            static_checks.raise_on_errors(findings, self.file)
        object.__setattr__(automaton, "findings", tuple(findings))
        return automaton

    # ---------------------------------------------------------------------------- sections
    def claim(self, name: str, what: str, loc: str) -> None:
        if name in self.origin:
            self.fail(f"{what} `{name}` clashes with {self.origin[name]}", loc,
                      "names of constants, variables, events and quantities must differ")
        self.origin[name] = f"the {what} declared at {loc}"

    def constants(self, doc: Mapping[str, Any]) -> dict[str, float]:
        raw = self.table(doc.get("constants", {}), self.where("", None, "constants"),
                         "[constants]")
        out = {}
        for key, value in raw.items():
            loc = self.where("constants", None, key)
            self.declared_name(key, loc, "constant")
            out[key] = self.number(value, loc, f"constant `{key}`")
            self.claim(key, "constant", loc)
            self.types[key] = "number"
        return out

    def events(self, auto: Mapping[str, Any], loc: str) -> list[str]:
        raw = auto.get("events", [])
        if not isinstance(raw, list):
            self.fail("events must be an array of names", loc)
        out: list[str] = []
        for e in raw:
            name = self.declared_name(e, loc, "event")
            if name in out:
                self.fail(f"event `{name}` is declared twice", loc)
            self.claim(name, "event", loc)
            latch = f"{name}_received"
            self.claim(latch, "event latch", loc)
            self.types[latch] = "boolean"
            out.append(name)
        return out

    def variables(self, doc: Mapping[str, Any]) -> dict[str, Variable]:
        out: dict[str, Variable] = {}
        for i, raw in enumerate(self.array_of_tables(doc, "variable")):
            label = raw.get("name") if isinstance(raw.get("name"), str) else None
            w = lambda k=None: self.where("variable", i, k, label)  # noqa: E731
            self.keys(raw, VARIABLE_KEYS, "variable", i, label)
            if "name" not in raw:
                self.fail("variable has no `name`", w())
            name = self.declared_name(raw["name"], w("name"), "variable name")
            if name in out:
                self.fail(f"duplicate variable `{name}`", w("name"),
                          f"`{name}` is already declared at {self.locations[f'variable:{name}']}")
            if "kind" not in raw:
                self.fail(f"variable `{name}` has no `kind`", w(), "kind is one of " +
                          ", ".join(KINDS))
            kind = self.string(raw["kind"], w("kind"), "kind")
            if kind not in KINDS:
                self.fail(f"unknown variable kind `{kind}`", w("kind"),
                          did_you_mean(kind, KINDS) or "kind is one of " + ", ".join(KINDS))
            if "range" not in raw:
                self.fail(f"variable `{name}` has no `range`", w(), "add range = [lo, hi]")
            rng = raw["range"]
            if not isinstance(rng, list) or len(rng) != 2:
                self.fail(f"range of `{name}` must be [lo, hi]", w("range"))
            lo = self.number(rng[0], w("range"), f"lower bound of `{name}`")
            hi = self.number(rng[1], w("range"), f"upper bound of `{name}`")
            if lo > hi:
                self.fail(f"range of `{name}` is inverted: [{lo:g}, {hi:g}]", w("range"),
                          f"write [{hi:g}, {lo:g}]")
            initial = self.number(raw.get("initial", min(max(0.0, lo), hi)), w("initial"),
                                  f"initial value of `{name}`")
            if not lo <= initial <= hi:
                self.fail(f"initial value {initial:g} of `{name}` is outside its range "
                          f"[{lo:g}, {hi:g}]", w("initial"))
            unit = self.string(raw.get("unit", ""), w("unit"), "unit")
            desc = self.string(raw.get("description", ""), w("description"), "description")
            if name in self.quantities and kind != "continuous":
                self.fail(f"{kind} variable `{name}` clashes with a simulation quantity", w("name"))
            if name not in self.quantities:
                self.claim(name, "variable", w("name"))
            self.types[name] = "number"
            self.locations[f"variable:{name}"] = w()
            out[name] = Variable(name, kind, (lo, hi), initial, unit,  # type: ignore[arg-type]
                                 desc)
        return out

    def aliases(self, doc: Mapping[str, Any]) -> dict[str, Node]:
        raw = self.table(doc.get("robustness", {}), self.where("", None, "robustness"),
                         "[robustness]")
        self.locations["robustness"] = self.where("robustness")
        out = {}
        for key, value in raw.items():
            loc = self.where("robustness", None, key)
            kind = self.types.get(key)
            if kind is None:
                self.fail(f"robustness alias for unknown quantity `{key}`", loc,
                          did_you_mean(key, self.types) or "aliases are for boolean quantities")
            if kind == "number":
                self.fail(f"`{key}` is a number: only boolean quantities take a robustness alias",
                          loc, "a numeric quantity already has a distance")
            out[key] = self.expr(value, "number", loc, f"robustness alias of `{key}`")
        return out

    def params(self, raw: Any, maneuver: str, loc: str) -> dict[str, Any]:
        params = self.table(raw, loc, "params")
        self.finite_tree(params, loc, "params")
        allowed = self.maneuvers.get(maneuver)
        if allowed is not None:
            for key in params:
                if key not in allowed:
                    self.fail(f"maneuver `{maneuver}` has no parameter `{key}`", loc,
                              did_you_mean(key, allowed) or "parameters: " +
                              (", ".join(sorted(allowed)) or "none"))
        return params

    def modes(self, doc: Mapping[str, Any], variables: Mapping[str, Variable]) -> list[Mode]:
        raws = self.array_of_tables(doc, "mode")
        if not raws:
            self.fail("the automaton has no [[mode]]", "top level", "declare at least one mode")
        out: list[Mode] = []
        seen: dict[str, str] = {}
        continuous = [v for v in variables.values() if v.kind == "continuous"]
        for i, raw in enumerate(raws):
            label = raw.get("name") if isinstance(raw.get("name"), str) else None
            w = lambda k=None: self.where("mode", i, k, label)  # noqa: E731
            self.keys(raw, MODE_KEYS, "mode", i, label)
            if "name" not in raw:
                self.fail("mode has no `name`", w())
            name = self.ident(raw["name"], w("name"), "mode name")
            if name in seen:
                self.fail(f"duplicate mode name `{name}`", w("name"),
                          f"`{name}` is already declared at {seen[name]}")
            seen[name] = w()
            self.locations[f"mode:{name}"] = w()
            has_m, has_o = "maneuver" in raw, "ode" in raw
            if has_m and has_o:
                self.fail(f"mode `{name}` has both `maneuver` and `ode`", w(),
                          "a mode has one flow: a named maneuver or ODEs")
            if not has_m and not has_o:
                self.fail(f"mode `{name}` has no flow", w(),
                          'add maneuver = "..." or ode = { var = "expr" }')
            if "params" in raw and not has_m:
                self.fail(f"mode `{name}` has `params` but no `maneuver`", w("params"))
            flow: Maneuver | ODE
            if has_m:
                man = self.string(raw["maneuver"], w("maneuver"), "maneuver")
                if man not in self.maneuvers:
                    hint = (did_you_mean(man, self.maneuvers) or
                            ("known maneuvers: " + ", ".join(sorted(self.maneuvers))
                             if self.maneuvers else "no maneuvers are registered with this "
                             "loader: ODE-only automata use ode = {...}"))
                    self.fail(f"unknown maneuver `{man}` in mode `{name}`", w("maneuver"), hint)
                flow = Maneuver(man, self.params(raw.get("params", {}), man, w("params")))
            else:
                ode_raw = self.table(raw["ode"], w("ode"), "ode")
                rhs: dict[str, Node] = {}
                for var, text in ode_raw.items():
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
            if "invariant" in raw:
                invariant = self.expr(raw["invariant"], "boolean", w("invariant"), "invariant")
            terminal = raw.get("terminal", False)
            if not isinstance(terminal, bool):
                self.fail("terminal must be true or false", w("terminal"))
            desc = self.string(raw.get("description", ""), w("description"), "description")
            out.append(Mode(name, flow, invariant, terminal, desc))
        return out

    def reset(self, raw: Any, loc: str, variables: Mapping[str, Variable]) -> dict[str, Node]:
        table = self.table(raw, loc, "reset")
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

    def priority(self, raw: Mapping[str, Any], loc: str) -> int:
        p = raw.get("priority", 0)
        if isinstance(p, bool) or not isinstance(p, int):
            self.fail(f"priority must be an integer, got {_show(p)}", loc,
                      "the enabled edge with the highest priority fires")
        return p

    def initial(self, doc: Mapping[str, Any], auto: Mapping[str, Any], modes: list[str],
                variables: Mapping[str, Variable]) -> tuple[str | None, list[Edge]]:
        raws = self.array_of_tables(doc, "initial")
        has_mode = "initial_mode" in auto
        if has_mode and raws:
            self.fail("both `initial_mode` and [[initial]] are given",
                      self.where("automaton", None, "initial_mode"),
                      "keep one: a fixed initial mode, or initial edges chosen by guard")
        if not has_mode and not raws:
            self.fail("no initial mode", self.where("automaton"),
                      'add initial_mode = "..." to [automaton], or [[initial]] edges')
        if has_mode:
            loc = self.where("automaton", None, "initial_mode")
            mode = self.string(auto["initial_mode"], loc, "initial_mode")
            if mode not in modes:
                self.fail(f"initial mode `{mode}` does not exist", loc,
                          did_you_mean(mode, modes) or "modes: " + ", ".join(modes))
            return mode, []
        edges = []
        for i, raw in enumerate(raws):
            w = lambda k=None: self.where("initial", i, k)  # noqa: E731
            self.keys(raw, INITIAL_KEYS, "initial", i)
            self.locations[f"initial:{i}"] = w()
            if "target" not in raw:
                self.fail("initial edge has no `target`", w())
            target = self.string(raw["target"], w("target"), "target")
            if target not in modes:
                self.fail(f"initial edge enters unknown mode `{target}`", w("target"),
                          did_you_mean(target, modes) or "modes: " + ", ".join(modes))
            guard = self.expr(raw.get("guard", True), "boolean", w("guard"), "guard")
            reset = self.reset(raw.get("reset", {}), w("reset"), variables)
            name = self.string(raw.get("name", f"<initial>->{target}#{i + 1}"), w("name"), "name")
            edges.append(Edge(None, target, guard, None, reset, self.priority(raw, w("priority")),
                              name))
        return None, edges

    def edges(self, doc: Mapping[str, Any], modes: list[str],
              variables: Mapping[str, Variable], events: list[str]) -> list[Edge]:
        out: list[Edge] = []
        names: set[str] = set()
        for i, raw in enumerate(self.array_of_tables(doc, "edge")):
            label = raw.get("name") if isinstance(raw.get("name"), str) else None
            w = lambda k=None: self.where("edge", i, k, label)  # noqa: E731
            self.keys(raw, EDGE_KEYS, "edge", i, label)
            ends = []
            for end in ("source", "target"):
                if end not in raw:
                    self.fail(f"edge has no `{end}`", w())
                mode = self.string(raw[end], w(end), end)
                if mode not in modes:
                    self.fail(f"edge {end} `{mode}` is not a mode", w(end),
                              did_you_mean(mode, modes) or "modes: " + ", ".join(modes))
                ends.append(mode)
            source, target = ends
            if "name" in raw:
                name = self.string(raw["name"], w("name"), "edge name")
                if name in names:
                    self.fail(f"duplicate edge name `{name}`", w("name"))
            else:
                name = f"{source}->{target}"
                k = 2
                while name in names:
                    name = f"{source}->{target}#{k}"
                    k += 1
            names.add(name)
            self.locations[f"edge:{name}"] = w()
            guard = self.expr(raw.get("guard", True), "boolean", w("guard"), "guard")
            event = raw.get("event")
            if event is not None:
                event = self.string(event, w("event"), "event")
                if event not in events:
                    self.fail(f"edge waits for undeclared event `{event}`", w("event"),
                              did_you_mean(event, events) or
                              "declare it in [automaton] events = [...]")
            reset = self.reset(raw.get("reset", {}), w("reset"), variables)
            self.string(raw.get("description", ""), w("description"), "description")
            out.append(Edge(source, target, guard, event, reset,
                            self.priority(raw, w("priority")), name))
        return out

    def properties(self, doc: Mapping[str, Any], events: list[str],
                   modes: list[str]) -> list[Property]:
        out: list[Property] = []
        for i, raw in enumerate(self.array_of_tables(doc, "property")):
            label = raw.get("name") if isinstance(raw.get("name"), str) else None
            w = lambda k=None: self.where("property", i, k, label)  # noqa: E731
            self.keys(raw, PROPERTY_KEYS, "property", i, label)
            if "name" not in raw:
                self.fail("property has no `name`", w())
            name = self.ident(raw["name"], w("name"), "property name")
            if any(p.name == name for p in out):
                self.fail(f"duplicate property `{name}`", w("name"))
            if "formula" not in raw:
                self.fail(f"property `{name}` has no `formula`", w())
            text = self.string(raw["formula"], w("formula"), "formula")
            node = parse_formula(text, file=self.file, location=w("formula"))
            check_formula(node, self.types, events=events, modes=modes, known=self.types,
                          text=text, file=self.file, location=w("formula"))
            expect = self.string(raw.get("expect", "holds"), w("expect"), "expect")
            if expect not in VERDICTS:
                self.fail(f"unknown verdict `{expect}`", w("expect"),
                          did_you_mean(expect, VERDICTS) or "one of " + ", ".join(VERDICTS))
            desc = self.string(raw.get("description", ""), w("description"), "description")
            self.locations[f"property:{name}"] = w()
            out.append(Property(name, node, text, desc, expect))  # type: ignore[arg-type]
        return out

    def cases(self, doc: Mapping[str, Any], variables: Mapping[str, Variable],
              events: list[str], properties: list[Property],
              outcomes: tuple[str, ...]) -> list[Case]:
        raws = self.array_of_tables(doc, "case")
        if self.require_cases and not raws:
            self.fail("the automaton has no [[case]]", "top level",
                      "this command needs the cases to check: add [[case]] tables")
        out: list[Case] = []
        prop_names = [p.name for p in properties]
        for i, raw in enumerate(raws):
            label = raw.get("name") if isinstance(raw.get("name"), str) else None
            w = lambda k=None: self.where("case", i, k, label)  # noqa: E731
            self.keys(raw, CASE_KEYS, "case", i, label)
            number = raw.get("number")
            if number is not None and (isinstance(number, bool) or not isinstance(number, int)):
                self.fail(f"case number must be an integer, got {_show(number)}", w("number"))
            if "name" not in raw and number is None:
                self.fail("case has neither `name` nor `number`", w())
            name = self.string(raw.get("name", f"case{number}"), w("name"), "case name")
            for c in out:
                if c.name == name or (number is not None and c.number == number):
                    self.fail(f"duplicate case `{name}`", w("name" if "name" in raw else "number"))
            expected = raw.get("expected")
            if expected is not None:
                expected = self.string(expected, w("expected"), "expected")
                if outcomes and expected not in outcomes:
                    self.fail(f"unknown outcome `{expected}`", w("expected"),
                              did_you_mean(expected, outcomes) or "outcomes: " +
                              ", ".join(outcomes))
            t_final = raw.get("t_final")
            if t_final is not None:
                t_final = self.number(t_final, w("t_final"), "t_final")
                if t_final <= 0:
                    self.fail(f"t_final must be positive, got {t_final:g}", w("t_final"))
            initial = {}
            for var, value in self.table(raw.get("initial", {}), w("initial"), "initial").items():
                v = variables.get(var)
                if v is None:
                    self.fail(f"case sets undeclared variable `{var}`", w("initial"),
                              did_you_mean(var, variables))
                x = self.number(value, w("initial"), f"initial value of `{var}`")
                if not v.range[0] <= x <= v.range[1]:
                    self.fail(f"initial value {x:g} of `{var}` is outside its range "
                              f"[{v.range[0]:g}, {v.range[1]:g}]", w("initial"))
                initial[var] = x
            evs = []
            raw_events = raw.get("events", [])
            if not isinstance(raw_events, list):
                self.fail("events must be an array of {name, time} tables", w("events"))
            for ev in raw_events:
                ev = self.table(ev, w("events"), "event")
                for key in ev:
                    if key not in EVENT_KEYS:
                        self.fail(f"unknown key `{key}` in a case event", w("events"),
                                  did_you_mean(key, EVENT_KEYS) or "keys: name, time")
                if "name" not in ev or "time" not in ev:
                    self.fail("a case event needs `name` and `time`", w("events"))
                ename = self.string(ev["name"], w("events"), "event name")
                if ename not in events:
                    self.fail(f"case event `{ename}` is not declared", w("events"),
                              did_you_mean(ename, events) or
                              "declare it in [automaton] events = [...]")
                time = self.number(ev["time"], w("events"), f"time of event `{ename}`")
                if time < 0:
                    self.fail(f"event `{ename}` at negative time {time:g}", w("events"))
                evs.append((ename, time))
            expect = {}
            for pname, verdict in self.table(raw.get("expect", {}), w("expect"),
                                             "expect").items():
                if pname not in prop_names:
                    self.fail(f"case expects a verdict for unknown property `{pname}`",
                              w("expect"), did_you_mean(pname, prop_names))
                if verdict not in VERDICTS:
                    self.fail(f"unknown verdict `{verdict}` for `{pname}`", w("expect"),
                              did_you_mean(str(verdict), VERDICTS) or
                              "one of " + ", ".join(VERDICTS))
                expect[pname] = verdict
            data = self.table(raw.get("data", {}), w("data"), "data")
            self.finite_tree(data, w("data"), "data")
            if self.case_keys is not None:
                for key in data:
                    if key not in self.case_keys:
                        self.fail(f"unknown case data key `{key}`", w("data"),
                                  did_you_mean(key, self.case_keys) or
                                  "allowed: " + ", ".join(sorted(self.case_keys)))
            desc = self.string(raw.get("description", ""), w("description"), "description")
            self.locations[f"case:{name}"] = w()
            out.append(Case(name, number, data, tuple(evs), expected, initial, t_final, expect,
                            desc))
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


def _show(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, dict):
        return "a table"
    if isinstance(value, list):
        return "an array"
    return repr(value)


def _known_hint(types: Mapping[str, str]) -> str:
    names = sorted(types)
    shown = ", ".join(names[:12]) + (", ..." if len(names) > 12 else "")
    return f"known names: {shown}"
