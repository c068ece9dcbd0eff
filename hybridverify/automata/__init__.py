"""Hybrid automata: model, TOML loader, safe expression language, static checks, executor.

A hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23, thesis section 2.2) is declared as data
(``docs/automata-format.md``), loaded with :func:`load_automaton`, checked statically
(:mod:`.checks`), run against a continuous system (:class:`Executor`, with :class:`ODESystem`
for automata with ODE flows, or the vehicle simulation of ``hybridverify.sim``) and its
temporal properties evaluated on the trace (:mod:`.properties`).  This package knows no
maneuver or vehicle: names are bound by the simulation layer.

Modules, one job each: ``expr`` (expression language), ``model`` (dataclasses), ``tomlpos``
(re-export of :mod:`hybridverify.source_map`), ``loader`` (TOML), ``checks`` (static checks), ``system`` (the continuous
system protocol), ``ode`` (ODESystem), ``trace`` (the run record), ``executor`` (runs),
``properties`` (temporal logic and robustness), ``dot`` and ``draw`` (pictures).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping
from pathlib import Path
from typing import Any

from hybridverify.automata.static_checks import Finding, check
from hybridverify.automata.executor import Executor, ZenoError, execute
from hybridverify.automata.expr import (
    EvaluationError, Node, compile_robustness, compile_scalar, compile_vector, evaluate,
    free_names, parse, robustness,
)
from hybridverify.automata.loader import load, loads
from hybridverify.automata.model import (
    ODE, Automaton, Case, Edge, Maneuver, Mode, Property, Variable,
)
from hybridverify.automata.ode import ODESystem
from hybridverify.automata.properties import (
    PropertyResult, evaluate_properties, parse_formula,
)
from hybridverify.automata.properties import evaluate as evaluate_property
from hybridverify.automata.system import (
    INITIAL_PSEUDO_MODE, ContinuousSystem, DiscreteAware, Quantity,
)
from hybridverify.automata.trace import Trace
from hybridverify.data_files import DATA_KINDS, builtin_data_files, resolve_data_file
from hybridverify.errors import InputError, did_you_mean

__all__ = [
    "Automaton", "Case", "ContinuousSystem", "DiscreteAware", "Edge", "EvaluationError",
    "Executor", "Finding", "INITIAL_PSEUDO_MODE", "Maneuver", "Mode", "Node", "ODE", "ODESystem",
    "Property", "PropertyResult", "Quantity", "Trace", "Variable", "ZenoError", "builtin_names",
    "check", "compile_robustness", "compile_scalar", "compile_vector", "evaluate",
    "evaluate_properties", "evaluate_property", "execute", "free_names", "load",
    "load_automaton", "loads", "parse", "parse_formula", "resolve_path", "robustness",
    "simulate_ode_automaton",
]

#: Package-data folders searched for built-in automata, in order.
BUILTIN_DIRS = DATA_KINDS["automaton"]


def builtin_names() -> dict[str, Path]:
    """Built-in automaton name -> file (``hybridverify/data/{examples,automata}/*.toml``)."""
    return builtin_data_files("automaton")


def resolve_path(path_or_name: str | Path) -> Path:
    """The file of an automaton path or built-in name (:func:`resolve_data_file`)."""
    return resolve_data_file(path_or_name, "automaton").path


def load_automaton(path_or_name: str | Path, *,
                   maneuvers: Collection[str] | Mapping[str, Any] | None = None,
                   quantities: Collection[str] | Mapping[str, Any] | None = None,
                   strict: bool = True, require_cases: bool = False,
                   case_keys: Collection[str] | None = None,
                   envelope: Any = None) -> Automaton:
    """Load a file, or a built-in automaton by name (``bouncing_ball``, ``thermostat``...).

    See :func:`hybridverify.automata.loader.load` for the keyword arguments.
    """
    return load(resolve_path(path_or_name), maneuvers=maneuvers, quantities=quantities,
                strict=strict, require_cases=require_cases, case_keys=case_keys,
                envelope=envelope)


def simulate_ode_automaton(automaton: Automaton, case: Case | str | int | None = None,
                           t_final: float | None = None, *, sample_time: float = 0.01,
                           max_step: float | None = None, max_jumps: int = 100,
                           zeno_window: float | None = None, tol: float = 1e-9) -> Trace:
    """Run an ODE automaton with :class:`ODESystem`.

    ``case`` is a :class:`Case`, a case name or number of the automaton, or None (the first
    declared case, else the declared initial values).
    """
    if isinstance(case, (str, int)):
        try:
            case = automaton.case(case)
        except KeyError:
            names = [c.name for c in automaton.cases]
            raise InputError(f"automaton `{automaton.name}` has no case `{case}`",
                             file=automaton.source, hint=did_you_mean(str(case), names) or
                             ("cases: " + ", ".join(names) if names else "it has no cases")
                             ) from None
    elif case is None and automaton.cases:
        case = automaton.cases[0]
    system = ODESystem(automaton, sample_time=sample_time, max_step=max_step)
    return execute(automaton, system, case, t_final=t_final, max_jumps=max_jumps,
                   zeno_window=zeno_window, tol=tol)
