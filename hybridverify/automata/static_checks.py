"""Static checks of a hybrid automaton (before anything is simulated).

- every referenced mode, maneuver, variable, event and quantity exists;
- every mode is reachable from the initial mode(s) in the edge graph of (2.23);
- no non-terminal mode is without an outgoing edge (the run would idle there to t_final);
- guards leaving one mode with equal priority (and the same event, or none) that can be true
  together are reported as **possibly overlapping**, and a guard no sample satisfies as
  **possibly unsatisfiable**.  Both come from sampling the declared ranges with a seeded RNG
  (deterministic), mixing uniform draws with draws near the guards' own numeric thresholds;
  sampling can miss an overlap and never proves one absent, so these are warnings, worded so.

Findings are returned, never raised; the loader raises the errors in strict mode.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from hybridverify.automata.expr import (
    Bool, EvaluationError, Node, compile_scalar, compile_vector, free_names, numbers_in,
)
from hybridverify.automata.model import ODE, Automaton, Edge, Maneuver
from hybridverify.automata.system import Quantity
from hybridverify.errors import InputError, did_you_mean

__all__ = ["Finding", "check", "raise_on_errors", "DEFAULT_QUANTITY_RANGE"]

#: Where a numeric quantity without a declared range is sampled.
DEFAULT_QUANTITY_RANGE = (-1000.0, 1000.0)


@dataclass(frozen=True)
class Finding:
    """One static-check result."""

    severity: Literal["error", "warning"]
    code: str
    message: str
    location: str | None = None
    hint: str | None = None

    def __str__(self) -> str:
        loc = f"{self.location}: " if self.location else ""
        hint = f" ({self.hint})" if self.hint else ""
        return f"{self.severity}: {loc}{self.message}{hint}"


def raise_on_errors(findings: Iterable[Finding], file: str | None = None) -> None:
    """Raise InputError for the first error finding (the others are counted in the hint)."""
    errors = [f for f in findings if f.severity == "error"]
    if errors:
        first = errors[0]
        hint = first.hint
        if len(errors) > 1:
            more = f"{len(errors) - 1} more error{'s' if len(errors) > 2 else ''}"
            hint = f"{hint}; {more}" if hint else more
        raise InputError(first.message, file=file, location=first.location, hint=hint)


def _norm_quantities(quantities: Any) -> dict[str, Quantity] | None:
    if quantities is None:
        return None
    if isinstance(quantities, Mapping):
        out = {}
        for name, spec in quantities.items():
            if isinstance(spec, Quantity):
                out[name] = spec
            elif spec in ("number", "boolean", "any"):
                out[name] = Quantity(name, kind=spec)
            else:
                out[name] = Quantity(name, kind="any")
        return out
    return {name: Quantity(name, kind="any") for name in quantities}


def check(automaton: Automaton, *, maneuvers: Collection[str] | None = None,
          quantities: Collection[str] | Mapping[str, Any] | None = None, samples: int = 2000,
          seed: int = 0) -> list[Finding]:
    """All static findings for ``automaton``.

    ``maneuvers`` None skips the maneuver-name check; ``quantities`` None skips the check of
    names that are not declared in the automaton (they may be simulation quantities).
    """
    qs = _norm_quantities(quantities)
    out: list[Finding] = []
    _references(automaton, maneuvers, qs, out)
    _graph(automaton, out)
    _sampled(automaton, qs or {}, samples, seed, out)
    return out


def _loc(a: Automaton, key: str) -> str | None:
    return a.locations.get(key)


def _expressions(a: Automaton) -> Iterable[tuple[str, str, Node]]:
    """(location key, what, node) for every expression in the automaton."""
    for m in a.modes:
        if m.invariant is not None:
            yield f"mode:{m.name}", f"invariant of mode `{m.name}`", m.invariant
        if isinstance(m.flow, ODE):
            for var, rhs in m.flow.rhs.items():
                yield f"mode:{m.name}", f"ODE of `{var}` in mode `{m.name}`", rhs
    for i, e in enumerate(a.initial_edges):
        yield f"initial:{i}", f"guard of initial edge `{e.name}`", e.guard
        for var, rhs in e.reset.items():
            yield f"initial:{i}", f"reset of `{var}` on `{e.name}`", rhs
    for e in a.edges:
        yield f"edge:{e.name}", f"guard of edge `{e.name}`", e.guard
        for var, rhs in e.reset.items():
            yield f"edge:{e.name}", f"reset of `{var}` on `{e.name}`", rhs
    for p in a.properties:
        yield f"property:{p.name}", f"property `{p.name}`", p.formula
    for name, node in a.robustness_aliases.items():
        yield "robustness", f"robustness alias of `{name}`", node


def _references(a: Automaton, maneuvers: Collection[str] | None,
                qs: Mapping[str, Quantity] | None, out: list[Finding]) -> None:
    modes = set(a.mode_names)
    variables = {v.name: v for v in a.variables}
    if a.initial_mode is not None and a.initial_mode not in modes:
        out.append(Finding("error", "unknown-mode", f"initial mode `{a.initial_mode}` does not "
                           "exist", _loc(a, "automaton"), did_you_mean(a.initial_mode, modes)))
    for i, e in enumerate(a.initial_edges):
        if e.target not in modes:
            out.append(Finding("error", "unknown-mode", f"initial edge `{e.name}` enters unknown "
                               f"mode `{e.target}`", _loc(a, f"initial:{i}"),
                               did_you_mean(e.target, modes)))
    for e in a.edges:
        for end in (e.source, e.target):
            if end not in modes:
                out.append(Finding("error", "unknown-mode", f"edge `{e.name}` refers to unknown "
                                   f"mode `{end}`", _loc(a, f"edge:{e.name}"),
                                   did_you_mean(str(end), modes)))
        if e.event is not None and e.event not in a.events:
            out.append(Finding("error", "unknown-event", f"edge `{e.name}` waits for undeclared "
                               f"event `{e.event}`", _loc(a, f"edge:{e.name}"),
                               did_you_mean(e.event, a.events)))
    for key, e in [(f"initial:{i}", e) for i, e in enumerate(a.initial_edges)] + [
            (f"edge:{e.name}", e) for e in a.edges]:
        for var in e.reset:
            if var not in variables:
                out.append(Finding("error", "unknown-variable", f"edge `{e.name}` resets "
                                   f"undeclared variable `{var}`", _loc(a, key),
                                   did_you_mean(var, variables)))
    for m in a.modes:
        if isinstance(m.flow, Maneuver) and maneuvers is not None and m.flow.name not in maneuvers:
            out.append(Finding("error", "unknown-maneuver", f"mode `{m.name}` uses unknown "
                               f"maneuver `{m.flow.name}`", _loc(a, f"mode:{m.name}"),
                               did_you_mean(m.flow.name, maneuvers)))
        if isinstance(m.flow, ODE):
            for var in m.flow.rhs:
                v = variables.get(var)
                if v is None or v.kind != "continuous":
                    out.append(Finding("error", "unknown-variable", f"mode `{m.name}` gives an "
                                       f"ODE for `{var}`, which is not a continuous variable",
                                       _loc(a, f"mode:{m.name}")))
    known = set(a.name_types())
    if qs is not None:
        known |= set(qs)
        for key, what, node in _expressions(a):
            for name in sorted(free_names(node) - known):
                out.append(Finding("error", "unknown-name", f"{what} uses unknown name `{name}`",
                                   _loc(a, key), did_you_mean(name, known)))
    for c in a.cases:
        for name, _ in c.events:
            if name not in a.events:
                out.append(Finding("error", "unknown-event", f"case `{c.name}` has undeclared "
                                   f"event `{name}`", _loc(a, f"case:{c.name}"),
                                   did_you_mean(name, a.events)))
        for name in c.initial:
            if name not in variables:
                out.append(Finding("error", "unknown-variable", f"case `{c.name}` sets "
                                   f"undeclared variable `{name}`", _loc(a, f"case:{c.name}"),
                                   did_you_mean(name, variables)))


def _graph(a: Automaton, out: list[Finding]) -> None:
    modes = set(a.mode_names)
    succ: dict[str, set[str]] = {m: set() for m in modes}
    for e in a.edges:
        if e.source in succ and e.target in modes:
            succ[e.source].add(e.target)
    seen: set[str] = set()
    stack = [m for m in a.initial_targets() if m in modes]
    while stack:
        m = stack.pop()
        if m in seen:
            continue
        seen.add(m)
        stack.extend(succ[m] - seen)
    for m in a.modes:
        if m.name not in seen:
            out.append(Finding("error", "unreachable-mode", f"mode `{m.name}` is unreachable from "
                               f"the initial mode{'s' if len(a.initial_targets()) > 1 else ''} "
                               f"({', '.join(a.initial_targets())})", _loc(a, f"mode:{m.name}"),
                               "add an edge into it, or remove it"))
        outgoing = a.outgoing(m.name)
        if not m.terminal and not outgoing:
            out.append(Finding("error", "dead-end", f"mode `{m.name}` is not terminal and has no "
                               "outgoing edge", _loc(a, f"mode:{m.name}"),
                               "add an edge out of it, or mark it `terminal = true`"))
        if m.terminal and outgoing:
            out.append(Finding("warning", "terminal-exit", f"edges leaving terminal mode "
                               f"`{m.name}` never fire: a run ends when it enters a terminal mode",
                               _loc(a, f"mode:{m.name}")))
    used = {e.event for e in a.edges + a.initial_edges if e.event}
    latch_users = set()
    for _, _, node in _expressions(a):
        latch_users |= free_names(node)
    for ev in a.events:
        if ev not in used and a.latch_name(ev) not in latch_users:
            out.append(Finding("warning", "unused-event", f"event `{ev}` is declared but no edge "
                               "or guard uses it", _loc(a, "automaton")))


def _sample_env(a: Automaton, qs: Mapping[str, Quantity], names: Iterable[str],
                literals: list[float], n: int, rng: np.random.Generator) -> dict[str, Any]:
    variables = {v.name: v for v in a.variables}
    latches = {a.latch_name(e) for e in a.events}
    horizon = a.t_final if a.t_final else 1000.0
    lits = np.array(sorted(set(literals) | {-x for x in literals} | {0.0}))
    env: dict[str, Any] = {}
    for name in sorted(names):
        if name in a.constants:
            env[name] = float(a.constants[name])
            continue
        q = qs.get(name)
        if name in latches or (q is not None and q.kind == "boolean"):
            env[name] = rng.random(n) < 0.5
            continue
        if name in variables:
            lo, hi = variables[name].range
        elif name in ("t", "t_mode"):
            lo, hi = 0.0, float(horizon)
        elif q is not None and q.range is not None:
            lo, hi = q.range
        else:
            lo, hi = DEFAULT_QUANTITY_RANGE
        values = rng.uniform(lo, hi, n)
        pick = rng.random(n)
        near = rng.choice(lits, n)
        jitter = rng.normal(0.0, 1.0, n) * 0.05 * np.maximum(1.0, np.abs(near))
        values = np.where(pick < 0.4, near + jitter, values)
        values = np.where(pick < 0.1, near, values)
        if name in variables and variables[name].kind == "discrete":
            values = np.where(pick < 0.4, np.round(values), values)
        env[name] = np.clip(values, lo, hi)
    return env


def _truth(node: Node, env: Mapping[str, Any], n: int) -> np.ndarray:
    try:
        return np.broadcast_to(np.asarray(compile_vector(node)(env), dtype=bool), (n,))
    except EvaluationError:
        fn = compile_scalar(node)
        out = np.zeros(n, dtype=bool)
        for i in range(n):
            point = {k: (v[i] if isinstance(v, np.ndarray) else v) for k, v in env.items()}
            try:
                out[i] = bool(fn(point))
            except EvaluationError:
                out[i] = False
        return out


def _fmt_witness(env: Mapping[str, Any], names: Iterable[str], i: int) -> str:
    parts = []
    for name in sorted(names):
        v = env.get(name)
        if isinstance(v, np.ndarray):
            v = v[i]
        parts.append(f"{name}={str(bool(v)).lower()}" if isinstance(v, (bool, np.bool_))
                     else f"{name}={float(v):.4g}")
    return ", ".join(parts)


def _sampled(a: Automaton, qs: Mapping[str, Quantity], samples: int, seed: int,
             out: list[Finding]) -> None:
    if samples <= 0:
        return
    known = set(a.name_types()) | set(qs)
    rng = np.random.default_rng(seed)
    groups: list[list[Edge]] = []
    for m in a.modes:
        by_key: dict[tuple[int, str | None], list[Edge]] = {}
        for e in a.outgoing(m.name):
            by_key.setdefault((e.priority, e.event), []).append(e)
        groups.extend(g for g in by_key.values() if len(g) > 1)
    by_key0: dict[int, list[Edge]] = {}
    for e in a.initial_edges:
        by_key0.setdefault(e.priority, []).append(e)
    groups.extend(g for g in by_key0.values() if len(g) > 1)
    for e in a.edges + a.initial_edges:
        if isinstance(e.guard, Bool) or not free_names(e.guard) <= known:
            continue
        env = _sample_env(a, qs, free_names(e.guard), list(numbers_in(e.guard)), samples, rng)
        if not np.any(_truth(e.guard, env, samples)):
            key = f"edge:{e.name}" if e.source is not None else "initial:" + str(
                a.initial_edges.index(e))
            out.append(Finding("warning", "possibly-unsatisfiable",
                               f"guard `{e.guard}` of edge `{e.name}` was false on all "
                               f"{samples} samples of the declared ranges: possibly "
                               "unsatisfiable (sampled, not proved)", _loc(a, key)))
    for group in groups:
        for i in range(len(group)):
            for j in range(i + 1, len(group)):
                e1, e2 = group[i], group[j]
                names = free_names(e1.guard) | free_names(e2.guard)
                if not names <= known:
                    continue
                lits = list(numbers_in(e1.guard)) + list(numbers_in(e2.guard))
                env = _sample_env(a, qs, names, lits, samples, rng)
                both = _truth(e1.guard, env, samples) & _truth(e2.guard, env, samples)
                hits = np.nonzero(both)[0]
                if len(hits):
                    src = e1.source if e1.source is not None else "the initial choice"
                    key = f"edge:{e2.name}" if e2.source is not None else "automaton"
                    out.append(Finding(
                        "warning", "possibly-overlapping",
                        f"guards of `{e1.name}` and `{e2.name}` leaving `{src}` are possibly "
                        f"overlapping with equal priority {e1.priority}: both hold at "
                        f"{_fmt_witness(env, names, int(hits[0]))} (found by sampling)",
                        _loc(a, key), "give them different priorities, or make the guards "
                        "exclusive (the first declared wins a tie)"))
