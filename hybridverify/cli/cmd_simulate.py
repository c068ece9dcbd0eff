"""`hybridverify simulate PROBLEM|FILE --case K [--json]`: one closed-loop run, judged.

The flags change the case as an envelope run does (``docs/envelope.md``): the case data of a
docking problem (``--auv-position`` ...), input events (``--abort-at``, ``--event``), the
LAUV's hydrodynamic factors (``--factor``) and an automaton's initial values and constants
(``--set``), so that an envelope point's replay command reproduces its run exactly.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from hybridverify.automata.model import Automaton, Case
from hybridverify.check.run import (case_for_inputs, load_problem, run_case, select_cases,
                                    uses_vehicles)
from hybridverify.check.tubes import tube_for_case
from hybridverify.cli.args import floats, number
from hybridverify.errors import InputError, did_you_mean
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES
from hybridverify.verdicts import Status


def register(sub) -> None:
    p = sub.add_parser("simulate", help="simulate one case of a problem and judge its properties",
                       description="Simulate one case of a problem (a built-in name such as "
                                   "problem5, or a .toml file) and judge every property.")
    p.add_argument("problem", help="built-in problem name or automaton file")
    p.add_argument("--case", required=True, help="case number (or name)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--auv-position", metavar="X,Y,Z", help="AUV start position (m, earth)")
    p.add_argument("--auv-attitude", metavar="PHI,THETA,PSI", help="AUV attitude (rad)")
    p.add_argument("--current", metavar="UCX,VCY,WCZ", help="earth-fixed current (m/s)")
    p.add_argument("--rov-surge", metavar="U", help="ROV surge over ground (m/s)")
    p.add_argument("--abort-at", metavar="T", help="send the abort command at time T (s)")
    p.add_argument("--event", metavar="NAME=T", action="append", default=[],
                   help="add the input event NAME at time T (s); repeatable")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="set a variable's initial value or a constant; repeatable")
    p.add_argument("--factor", metavar="DERIVATIVE=K", action="append", default=[],
                   help="scale an LAUV hydrodynamic derivative (e.g. Y_v=1.1); repeatable")
    p.set_defaults(func=run)


def name_value(text: str, flag: str) -> tuple[str, float]:
    """``NAME=VALUE`` with a finite number (InputError naming the flag otherwise)."""
    name, sep, value = str(text).partition("=")
    if not sep or not name.strip():
        raise InputError(f"{flag} needs NAME=VALUE, got `{text}`",
                         hint=f"for example {flag} h=5.0")
    return name.strip(), floats(value, 1, f"{flag} {name.strip()}")[0]


def automaton_overrides(args: argparse.Namespace, automaton: Automaton
                        ) -> tuple[dict, list, dict[str, float]]:
    """What ``--set``, ``--event`` and ``--factor`` change: case data (``initial`` and
    ``constants``, as :func:`~hybridverify.check.run.with_overrides` takes them), input
    events and hydrodynamic factors, each name checked against the automaton."""
    variables = {v.name: v for v in automaton.variables}
    initial: dict[str, float] = {}
    constants: dict[str, float] = {}
    for text in args.set:
        name, value = name_value(text, "--set")
        if name in variables:
            lo, hi = variables[name].range
            if not lo <= value <= hi:
                raise InputError(f"--set {name}={value:g} is outside the range [{lo:g}, {hi:g}] "
                                 f"of `{name}`", file=automaton.source)
            initial[name] = value
        elif name in automaton.constants:
            constants[name] = value
        else:
            raise InputError(f"--set names `{name}`, which is neither a variable nor a constant "
                             f"of {automaton.name}", file=automaton.source,
                             hint=did_you_mean(name, [*variables, *automaton.constants]))
    events = []
    for text in args.event:
        name, t = name_value(text, "--event")
        if name not in automaton.events:
            raise InputError(f"--event names `{name}`, which is not an input event of "
                             f"{automaton.name}", file=automaton.source,
                             hint=did_you_mean(name, automaton.events) or
                             "declared events: " + (", ".join(automaton.events) or "none"))
        if t < 0:
            raise InputError(f"--event {name} must be at time >= 0, got {t:g}")
        events.append((name, t))
    factors: dict[str, float] = {}
    for text in args.factor:
        name, k = name_value(text, "--factor")
        if name not in HYDRODYNAMIC_DERIVATIVES:
            raise InputError(f"--factor names `{name}`, which is not a hydrodynamic derivative",
                             hint=did_you_mean(name, HYDRODYNAMIC_DERIVATIVES)
                             or "see hybridverify.vehicles.lauv.HYDRODYNAMIC_DERIVATIVES")
        if not k > 0:
            raise InputError(f"--factor {name} must be positive, got {k:g}")
        factors[name] = k
    if factors and not uses_vehicles(automaton):
        raise InputError("--factor scales the LAUV, and this automaton runs no vehicle",
                         file=automaton.source)
    data: dict = {}
    if initial:
        data["initial"] = initial
    if constants:
        data["constants"] = constants
    return data, events, factors


def run_inputs(args: argparse.Namespace, automaton: Automaton) -> tuple[Case, Any]:
    """The case the flags describe and the LAUV to fly it with (None: the nominal one)."""
    data, events = overrides(args)
    if events and "abort_cmd" not in automaton.events:
        raise InputError("--abort-at needs an automaton with the input event `abort_cmd`",
                         file=automaton.source, hint="problem5 declares it")
    more, more_events, factors = automaton_overrides(args, automaton)
    return case_for_inputs(select_cases(automaton, args.case)[0], {**data, **more},
                           events + more_events, factors)


def overrides(args: argparse.Namespace) -> tuple[dict, list]:
    data: dict = {}
    if args.auv_position is not None:
        data["auv_position"] = floats(args.auv_position, 3, "--auv-position")
    if args.auv_attitude is not None:
        data["auv_attitude"] = floats(args.auv_attitude, 3, "--auv-attitude")
    if args.current is not None:
        data["current"] = floats(args.current, 3, "--current")
    if args.rov_surge is not None:
        surge = number(args.rov_surge, "--rov-surge", minimum=0.0)
        data["rov_surge"] = surge
        data["rov_mode"] = "surge" if surge > 0 else "hold"
    events = []
    if args.abort_at is not None:
        events.append(("abort_cmd", number(args.abort_at, "--abort-at", minimum=0.0)))
    return data, events


def run(args: argparse.Namespace) -> int:
    automaton = load_problem(args.problem)
    case, lauv = run_inputs(args, automaton)
    result = run_case(automaton, case, tube=tube_for_case(automaton, case), lauv=lauv)
    if args.json:
        out = result.to_json()
        out["properties"] = {k: v["verdict"] for k, v in out["properties"].items()}
        out["property_margins"] = {k: v.margin for k, v in result.properties.items()}
        out["wall_seconds"] = result.wall_time   # the run and its judgement, not the start-up
        print(json.dumps(out, indent=2, sort_keys=True))
    else:
        print(f"{automaton.name} case {result.case}: {result.outcome}"
              f" (expected {result.expected_outcome}) after {result.duration:.2f} s")
        print("  modes: " + " -> ".join(result.modes))
        if result.docked:
            print(f"  docked at t = {result.dock_time:.2f} s, distance {result.final_distance:.4f} m"
                  f" (y {result.offset_y:+.4f}, z {result.offset_z:+.4f})")
        for name, p in result.properties.items():
            margin = "" if p.margin is None else f" margin {p.margin:.3g}"
            print(f"  {name}: {p.status} (expected {p.expected}){margin}")
    return 0 if result.status is Status.HOLDS else 1
