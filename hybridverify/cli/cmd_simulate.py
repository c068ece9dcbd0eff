"""`hybridverify simulate PROBLEM|FILE --case K [--json]`: one closed-loop run, judged."""

from __future__ import annotations

import argparse
import json

from hybridverify.check.run import load_problem, run_case, select_cases, with_overrides
from hybridverify.check.tubes import tube_for_case
from hybridverify.cli.args import floats, number
from hybridverify.errors import InputError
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
    p.set_defaults(func=run)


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
    data, events = overrides(args)
    if events and "abort_cmd" not in automaton.events:
        raise InputError("--abort-at needs an automaton with the input event `abort_cmd`",
                         file=automaton.source, hint="problem5 declares it")
    case = with_overrides(select_cases(automaton, args.case)[0], data, events)
    result = run_case(automaton, case, tube=tube_for_case(automaton, case))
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
