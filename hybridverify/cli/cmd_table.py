"""`hybridverify table [PROBLEM ...] [--json]`: our results beside the thesis' Tables 6.2-6.6.

Runs every case of the named built-in problems (default: the five thesis problems), prints
one row per case with our dock time, final distance and offsets beside the thesis', and the
mean final distance over the docking cases against the thesis' 0.068 m (the target is to
beat it).  Exit 0 (the table is information, not a verdict; use `check` for verdicts), 2 for
bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from hybridverify.automata import builtin_names
from hybridverify.cli.args import count
from hybridverify.errors import InputError
from hybridverify.report import thesis


def register(sub) -> None:
    p = sub.add_parser("table", help="our results beside the thesis' Tables 6.2-6.6",
                       description="Run the cases of the thesis problems and print our dock "
                                   "time, final distance and offsets beside Tables 6.2-6.6, "
                                   "with the mean final distance against the thesis' 0.068 m.")
    p.add_argument("problems", nargs="*", metavar="PROBLEM",
                   help="built-in problem names or automaton files (default: problem1 to "
                        "problem5)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--jobs", metavar="N", default=None,
                   help=f"parallel processes over the cases (default {default_jobs()})")
    p.set_defaults(func=run)


def default_jobs() -> int:
    """As `check`: up to two processes."""
    return max(1, min(2, os.cpu_count() or 1))


def default_problems() -> list[str]:
    """The built-in problems the thesis has results for, in order."""
    numbers = {r.problem for r in thesis.load_tables()}
    return [name for name in builtin_names() if thesis.problem_number(name) in numbers]


def _run_one(problem: str, case_key: str) -> Any:
    """One case (in this or a worker process), its series dropped (not needed here)."""
    from hybridverify.check.run import load_problem, run_case, select_cases
    from hybridverify.check.tubes import tube_for_case

    automaton = load_problem(problem)
    case = select_cases(automaton, case_key)[0]
    result = run_case(automaton, case, tube=tube_for_case(automaton, case))
    result.series = {}
    return result


def run_cases(problems: list[str], jobs: int = 1, progress: Any = None) -> list[Any]:
    """Case results of every case of ``problems``, in problem and case order."""
    from hybridverify.check.run import load_problem, select_cases

    work = []
    for name in problems:
        automaton = load_problem(name)      # InputError early, before any simulation
        for c in select_cases(automaton, None):
            work.append((name, str(c.key)))
    if jobs > 1 and len(work) > 1:
        with ProcessPoolExecutor(max_workers=min(jobs, len(work))) as pool:
            futures = [pool.submit(_run_one, p, k) for p, k in work]
            results = []
            for (p, k), f in zip(work, futures):
                results.append(f.result())
                if progress:
                    progress(f"{p} case {k}: {results[-1].outcome}")
            return results
    results = []
    for p, k in work:
        results.append(_run_one(p, k))
        if progress:
            progress(f"{p} case {k}: {results[-1].outcome}")
    return results


def _f(v: Any, spec: str) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return format(v, spec)


def format_table(rows: list[thesis.ComparisonRow], means: dict) -> str:
    """The text table: ours beside the thesis, then the mean final distance."""
    head = (f"{'problem':<9} {'case':>4}  {'table':<5} {'docked':<12} {'time (s)':>15}  "
            f"{'distance (m)':>17}  {'delta':>8}  {'offset y':>17}  {'offset z':>17}")
    sub = (f"{'':<9} {'':>4}  {'':<5} {'ours/thesis':<12} {'ours / thesis':>15}  "
           f"{'ours / thesis':>17}  {'':>8}  {'ours / thesis':>17}  {'ours / thesis':>17}")
    lines = [head, sub]
    for r in rows:
        t = r.thesis
        ours = "yes" if r.docked else (r.outcome or "no")
        docked = f"{ours}/{'-' if t is None else _f(t.docked, '')}"
        lines.append((
            f"{r.problem:<9} {r.case:>4}  {'-' if t is None else t.table:<5} {docked:<12} "
            f"{_f(r.time, '.2f'):>7}/{'-' if t is None else _f(t.time, '.2f'):<7}  "
            f"{_f(r.distance, '.4f'):>8}/{'-' if t is None else _f(t.distance, '.4f'):<8}  "
            f"{_f(r.distance_delta, '+.4f'):>8}  "
            f"{_f(r.offset_y, '+.4f'):>8}/{'-' if t is None else _f(t.offset_y, '+.4f'):<8}  "
            f"{_f(r.offset_z, '+.4f'):>8}/{'-' if t is None else _f(t.offset_z, '+.4f'):<8}"
            + ("" if t is not None else "  (not in the thesis)")).rstrip())
    lines.append("")
    if means["cases"]:
        lines.append(f"mean final distance over {means['cases']} case(s) docked in both: "
                     f"ours {means['ours']:.4f} m, thesis {means['thesis']:.4f} m")
    if means["missed"]:
        lines.append("not docked here although the thesis docked: " + ", ".join(means["missed"]))
    verdict = ("BEATEN" if means["beats_reference"] else "NOT BEATEN") if means["complete"] \
        else f"covers {means['cases']} of {means['reference_cases']} cases"
    lines.append(f"target: the thesis' mean over its {means['reference_cases']} docking cases, "
                 f"{means['reference']:.3f} m: {verdict}")
    return "\n".join(lines)


def _progress() -> Any:
    if not sys.stderr.isatty():
        return None
    t0 = time.perf_counter()

    def say(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)
    return say


def run(args: argparse.Namespace) -> int:
    jobs = default_jobs() if args.jobs is None else count(args.jobs, "--jobs")
    problems = list(args.problems) or default_problems()
    if not problems:
        raise InputError("no thesis problems are installed", hint="name a problem file")
    results = run_cases(problems, jobs=jobs, progress=_progress())
    rows = thesis.compare(results)
    means = thesis.mean_distance(rows)
    if args.json:
        from hybridverify.check.results import clean_json
        print(json.dumps(clean_json({"rows": [r.to_dict() for r in rows], "mean": means}),
                         indent=2, sort_keys=True))
    else:
        print(format_table(rows, means))
    return 0
