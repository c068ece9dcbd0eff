"""Load a problem and run its cases: the automaton executor on the right continuous system.

A problem whose modes name maneuvers runs on the vehicles
(:class:`~hybridverify.sim.docking_system.DockingSystem`); one whose modes are ODEs over its own
variables (a thermostat, a bouncing ball) runs on
:class:`~hybridverify.automata.ode.ODESystem`.  Either way the result is a
:class:`~hybridverify.check.results.CaseResult` with three-valued property verdicts.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify.automata import load_automaton
from hybridverify.automata.executor import Executor, ZenoError
from hybridverify.automata.model import Automaton, Case, Maneuver
from hybridverify.automata.ode import ODESystem
from hybridverify.automata.properties import evaluate_properties
from hybridverify.automata.trace import LazyColumns
from hybridverify.check.results import CaseResult
from hybridverify.data_files import resolve_data_file
from hybridverify.errors import InputError
from hybridverify.sim.docking_system import (CASE_KEYS, DockingSystem, DockSettings, Scenario,
                                      loader_registry, validate_maneuver_params)
from hybridverify.tube_view import TubeView

SAMPLE_TIME = 0.05


def uses_vehicles(automaton: Automaton) -> bool:
    """True when the automaton's modes name maneuvers (a vehicle supervisor)."""
    return any(isinstance(m.flow, Maneuver) for m in automaton.modes)


def load_problem(name_or_path: str | Path) -> Automaton:
    """A built-in problem by name (``problem5``) or a file, loaded and statically checked.

    Files are first read without a registry to see whether they are vehicle supervisors; those
    are then loaded against the maneuvers and quantities the simulation layer provides.
    """
    path = resolve_data_file(name_or_path, "automaton").path
    maneuvers, quantities, envelope = loader_registry()
    try:
        text = path.read_text(encoding="utf-8") if path.is_file() else ""
    except UnicodeDecodeError:
        raise InputError("not a text file (not UTF-8)", file=str(path),
                         hint="give an automaton file in TOML") from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", file=str(path)) from None
    if "maneuver" in text:
        automaton = load_automaton(path, maneuvers=maneuvers, quantities=quantities,
                                   require_cases=True, case_keys=CASE_KEYS, envelope=envelope)
        validate_maneuver_params(automaton)
        DockSettings.from_metadata(automaton.metadata, automaton.source).check_modes(automaton)
        for case in automaton.cases:
            Scenario.from_case(case, automaton.source, cases=automaton.cases)
        return automaton
    return load_automaton(path, require_cases=True)


def select_cases(automaton: Automaton, case: int | str | None) -> list[Case]:
    """All cases, or the one numbered (or named) ``case`` (InputError when out of range)."""
    if case is None:
        return list(automaton.cases)
    key = str(case)
    # the case's key first (its number, else its name: what results and certificates name
    # it by), then a numbered case's name
    for c in automaton.cases:
        if str(c.key) == key:
            return [c]
    for c in automaton.cases:
        if c.name == key:
            return [c]
    numbers = [str(c.key) for c in automaton.cases]
    raise InputError(f"no case {case} in {automaton.name}", file=automaton.source,
                     hint="cases: " + ", ".join(numbers))


def with_overrides(case: Case, data: Mapping[str, Any] | None,
                   events: list[tuple[str, float]] | None) -> Case:
    """A copy of ``case`` with data overrides and extra input events (what-if runs).

    Two keys of ``data`` are not case data: ``initial`` (variable -> initial value) merges
    into the case's initial values and ``constants`` (constant -> value) into its constant
    overrides, which :func:`run_case` honours (``simulate --set``, an ODE envelope's
    :class:`~hybridverify.automata.envelope.RunInputs`).
    """
    if not data and not events:
        return case
    from dataclasses import replace
    data = dict(data or {})
    initial = {**dict(case.initial), **dict(data.pop("initial", None) or {})}
    constants = {**dict(case.constants), **dict(data.pop("constants", None) or {})}
    new_data = {**dict(case.data), **data}
    new_events = tuple(case.events) + tuple(events or ())
    return replace(case, data=new_data, events=new_events, initial=initial, constants=constants)



def case_for_inputs(base: Case, data: Mapping[str, Any] | None,
                    events: Sequence[tuple[str, float]] | None,
                    factors: Mapping[str, float] | None) -> tuple[Case, Any]:
    """The case and the LAUV of one what-if run: ``base`` with its data overrides and input
    events (:func:`with_overrides`), and the LAUV with its hydrodynamic factors scaled (None:
    the nominal vehicle).  One rule for ``simulate``, envelope runs and their replays."""
    case = with_overrides(base, dict(data or {}), list(events or ()) or None)
    if not factors:
        return case, None
    from hybridverify.vehicles import LAUV
    return case, LAUV().scaled(dict(factors))

def _first_time(trace, predicate) -> int | None:
    for i, m in enumerate(trace.modes):
        if predicate(m):
            return i
    return None


def run_case(automaton: Automaton, case: Case, *, tube: TubeView | None = None,
             lauv: Any = None) -> CaseResult:
    """Execute one case and judge every property on its trace.

    ``lauv`` is an optional (for instance perturbed) LAUV model for a vehicle supervisor;
    None is the nominal vehicle.
    """
    t0 = time.perf_counter()
    if case.constants:   # a what-if run over constants (with_overrides)
        from dataclasses import replace
        automaton = replace(automaton, constants={**automaton.constants, **case.constants})
    vehicles = uses_vehicles(automaton)
    system = (DockingSystem(automaton, tube=tube, sample_time=SAMPLE_TIME, lauv=lauv)
              if vehicles else ODESystem(automaton, sample_time=0.01))
    try:
        trace = Executor(automaton, system).run(case)
    except ZenoError as exc:
        trace = exc.trace
    props = evaluate_properties(automaton, trace, case)
    wall = time.perf_counter() - t0
    return summarize(automaton, case, trace, props, system if vehicles else None, wall)


def summarize(automaton: Automaton, case: Case, trace, props, system, wall: float) -> CaseResult:
    """Case metrics (Tables 6.2-6.6) from a trace."""
    modes = list(trace.modes)
    q = trace.quantities
    settings = getattr(system, "settings", None)
    docked_modes = set(settings.docked_modes) if settings else set()
    abort_modes = set(settings.abort_modes) if settings else set()
    final_modes = set(settings.final_approach_modes) if settings else set()
    docked = bool(modes) and modes[-1] in docked_modes
    aborted = any(m in abort_modes for m in modes)
    if docked:
        outcome = "docked"
    elif aborted and modes[-1] in abort_modes:   # an abort that ended as an abort
        outcome = "aborted"
    elif trace.end_reason == "terminal":
        outcome = modes[-1]
    else:
        outcome = "incomplete" if vehicles_run(system) else trace.final_mode
    dock_time = final_distance = offset_y = offset_z = None
    if docked:
        i = _first_time(trace, lambda m: m in docked_modes)
        dock_time = float(trace.times[i])
        offset_y = float(q["y_rel"][i])
        offset_z = float(q["z_rel"][i])
        final_distance = float(math.hypot(offset_y, offset_z))
    min_before = None
    if "dist_rov" in q:
        i_final = _first_time(trace, lambda m: m in final_modes or m in docked_modes)
        upto = len(modes) if i_final is None else i_final
        if upto > 0:
            min_before = float(np.min(q["dist_rov"][:upto]))
    jumps = [{"time": float(j.time), "edge": j.edge_name, "source": j.source,
              "target": j.target} for j in trace.jumps]
    series: dict[str, Any] = {"t": trace.times, "modes": modes}
    if system is not None:
        series.update({
            "rel": np.column_stack([q["x_rel"], q["y_rel"], q["z_rel"]]),
            "nu": trace.states[:, 6:12],
            "inputs": np.column_stack([q["X_prop"], q["delta_R"], q["delta_S"]]),
            "distance": q["dist_dock"],
            "waypoints": (np.array([[w.x, w.y] for w in system.plan.waypoints])
                          if system.plan is not None else None),
            "safety_radius": system.settings.safety_radius,
            "psi": q["psi_rel"], "r": q["r"],
        })
        series = LazyColumns(series)   # the tube columns only when a figure or claim reads them
        series.defer(("brs_margin", "inside_brs"),
                     lambda: {k: q.get(k) for k in ("brs_margin", "inside_brs")})
    else:
        series["states"] = trace.states
        series["state_names"] = trace.state_names
    return CaseResult(
        problem=automaton.name, case=case.key,
        label=case.description or case.name, expected_outcome=case.expected, outcome=outcome,
        docked=docked, aborted=aborted, dock_time=dock_time, final_distance=final_distance,
        offset_y=offset_y, offset_z=offset_z, min_dist_rov_before_final_approach=min_before,
        modes=trace.mode_sequence(), jumps=jumps, properties=props,
        duration=float(trace.times[-1]), end_reason=trace.end_reason, wall_time=wall,
        series=series, outcome_judged=system is not None or case.expected in
        {m.name for m in automaton.modes})


def vehicles_run(system) -> bool:
    return isinstance(system, DockingSystem)
