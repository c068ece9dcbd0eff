"""`hybridverify check PROBLEM|FILE|all`: the analyst's pipeline, summary, report, exit code.

After the cases, the problem's declared envelope is searched (docs/check.md, "The envelope
search"): ``--envelope-runs N`` (default: the file's ``runs``), ``--seed S`` (default 0: the
same runs every time), ``--no-envelope`` to check the cases alone.  With ``--case`` only that
case is checked, and the envelope only when ``--envelope-runs`` asks for it.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from hybridverify.automata import builtin_names
from hybridverify.check.pipeline import check_problem, default_jobs
from hybridverify.check.run import load_problem
from hybridverify.check.problem_result import CheckResult
from hybridverify.cli.args import count
from hybridverify.verdicts import Evidence
from hybridverify.errors import InputError
from hybridverify.verdicts import Status

FORMATS = ("html", "md", "pdf")


def register(sub) -> None:
    p = sub.add_parser("check", help="validate, compute reach tubes, certify, simulate, judge",
                       description="Check a problem end to end: static checks, reach tubes, "
                                   "certificate, closed-loop simulation of every case, and a "
                                   "three-valued verdict per property.  Exit 0: every "
                                   "property holds; 1: one is violated (or unknown, unless "
                                   "--allow-unknown); 2: bad input.")
    p.add_argument("problem", help="built-in problem name, automaton file, or `all`")
    p.add_argument("--case", help="check only this case (number or name)")
    p.add_argument("--out", metavar="DIR", help="report directory (default reports/PROBLEM)")
    p.add_argument("--json", action="store_true", help="print one JSON object instead")
    p.add_argument("--jobs", metavar="N", help="parallel processes for the cases "
                                               f"(default {default_jobs()})")
    p.add_argument("--format", default="html,md", metavar="LIST",
                   help="report formats, comma-separated from html, md, pdf (default html,md)")
    p.add_argument("--no-report", action="store_true", help="do not write a report")
    p.add_argument("--allow-unknown", action="store_true",
                   help="exit 0 when verdicts are holds or unknown")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.add_argument("--envelope-runs", metavar="N",
                   help="runs of the envelope search (default: the file's [envelope] runs)")
    p.add_argument("--no-envelope", action="store_true",
                   help="check the cases only, without searching the envelope")
    p.add_argument("--seed", metavar="S", help="seed of the envelope search (default 0)")
    p.add_argument("--executor", default="local", metavar="KIND",
                   help="where the envelope runs execute: local (default) or dask")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler (with --executor dask)")
    p.add_argument("--campaign", action="append", default=[], metavar="DIR",
                   help="include the summary and maps of a `hybridverify campaign` output "
                        "directory in the report (repeatable)")
    p.set_defaults(func=run)


def parse_formats(text: str) -> tuple[str, ...]:
    formats = tuple(f.strip() for f in text.split(",") if f.strip())
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise InputError(f"unknown report format `{','.join(bad) or text}`",
                         hint="choose from " + ", ".join(FORMATS))
    return formats


def _fmt(value, spec: str = ".3f") -> str:
    return "-" if value is None else format(value, spec)


def summary_table(result: CheckResult) -> str:
    """The compact stdout table: one row per case, then the certificate properties."""
    lines = [f"{result.problem}: {result.status.upper()}  ({result.description})"]
    docking = result.drives_vehicles
    dock_head = f" {'dock t (s)':>10} {'dist (m)':>9}" if docking else ""
    lines.append(f"{'case':>4}  {'expected':<9} {'outcome':<10}{dock_head} "
                 f"{'worst margin':>12}  verdicts")
    for c in result.cases:
        verdicts = ", ".join(f"{n}={p.status}" for n, p in c.properties.items())
        dock = (f" {_fmt(c.dock_time, '.2f'):>10} {_fmt(c.final_distance, '.4f'):>9}"
                if docking else "")
        lines.append(f"{str(c.case):>4}  {str(c.expected_outcome):<9} {c.outcome:<10}{dock} "
                     f"{_fmt(c.worst_margin, '.3g'):>12}  {verdicts}")
    lines += envelope_lines(result)
    for p in result.certificate_properties:
        lines.append(f"  certificate {p.name}: {p.status} (margin {_fmt(p.margin, '.3g')})")
    for name, v in (result.certificate_summary.get("informational") or {}).items():
        lines.append(f"  certificate {name}: {v['status']} (informational, not gating: "
                     f"{v.get('reason', '')})")
    if result.status is Status.UNKNOWN:
        for c in result.cases:
            for n, p in c.properties.items():
                if p.status is Status.UNKNOWN:
                    lines.append(f"  UNKNOWN case {c.case} {n}: {p.reason}")
        for p in result.certificate_properties:
            if p.status is Status.UNKNOWN:
                lines.append(f"  UNKNOWN certificate {p.name}: {p.reason}")
    for ce in result.counterexamples():
        if ce.get("evidence") == Evidence.SEARCH:
            continue                           # the envelope lines above show them
        state = ce.get("state") or ce.get("quantities") or {}
        if isinstance(state, dict):
            state = {k: v for k, v in list(state.items())[:6]}
        lines.append(f"  COUNTEREXAMPLE case {ce.get('case', '-')} {ce['property']}: "
                     f"t = {_fmt(ce.get('time'), '.2f')} s, mode {ce.get('mode', '-')}, "
                     f"{ce.get('reason', '')} {state if state else ''}".rstrip())
    return "\n".join(lines)


def envelope_lines(result: CheckResult) -> list[str]:
    """The envelope search in words: what was searched, then one line per property (a
    counterexample with its replay command, or the evidence: never "proved")."""
    env = result.envelope
    if env is None:
        return [f"  envelope: {result.envelope_note}"] if result.envelope_note else []
    errors = f", {len(env.errors)} failed (not evidence)" if env.errors else ""
    found = {Status.VIOLATED: "counterexample found",
             Status.UNKNOWN: "undecided",
             Status.HOLDS: "no counterexample found (search evidence, not a proof)"}
    fewer = f" of {env.planned} asked ({env.budget_note})" if env.budget_note else ""
    lines = [f"  envelope: {env.status.upper()}, {found[env.status]}: {env.runs} runs{fewer} "
             f"({env.guided_runs} optimizer-guided{errors}), seed {env.seed}, base case "
             f"{env.base_case}"]
    for name, p in env.properties.items():
        if p.status is Status.VIOLATED:
            ce = p.counterexample or {}
            at = (f" at t = {_fmt(ce.get('time'), '.2f')} s in mode {ce.get('mode')}"
                  if ce.get("time") is not None else "")
            lines.append(f"  COUNTEREXAMPLE envelope {name}: {p.reason}{at}")
            lines.append(f"    replay: {p.replay}")
        elif p.status is Status.UNKNOWN:
            lines.append(f"    UNKNOWN envelope {name}: {p.reason}")
        else:
            lines.append(f"    {name}: {p.reason}")
    for err in env.errors[:3]:
        lines.append(f"    failed run ({err['outcome']}): {err['error']}")
    return lines


def _progress(quiet: bool):
    if quiet or not sys.stderr.isatty():
        return None
    t0 = time.perf_counter()

    def say(msg: str) -> None:
        print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)
    return say


def targets(problem: str) -> list[str]:
    if problem == "all":
        return [n for n, p in builtin_names().items() if p.parent.name == "automata"]
    return [problem]


def envelope_options(args: argparse.Namespace) -> dict:
    """The envelope keywords of ``check_problem`` from the flags (InputError for bad ones)."""
    from hybridverify.search.executors import check_executor
    runs = None if args.envelope_runs is None else count(args.envelope_runs, "--envelope-runs")
    seed = 0 if args.seed is None else count(args.seed, "--seed", minimum=0)
    if args.no_envelope and runs is not None:
        raise InputError("--envelope-runs and --no-envelope contradict each other",
                         hint="give one of them")
    check_executor(args.executor, args.scheduler)
    search = not args.no_envelope and (args.case is None or runs is not None)
    return {"envelope": search, "envelope_runs": runs, "seed": seed,
            "executor": args.executor, "scheduler": args.scheduler}


def run(args: argparse.Namespace) -> int:
    formats = parse_formats(args.format)
    jobs = default_jobs() if args.jobs is None else count(args.jobs, "--jobs")
    envelope = envelope_options(args)
    names = targets(args.problem)
    if args.case is not None and len(names) > 1:
        raise InputError("--case needs a single problem, not `all`")
    if args.out is not None and len(names) > 1:
        out_root = Path(args.out)
    else:
        out_root = None
    campaigns: dict[str, list[dict]] = {}
    if not args.no_report:   # refuse a bad output directory (or campaign) before any work
        from hybridverify.report.render import check_out_dir, load_campaign
        for name in names:
            problem = load_problem(name).name
            check_out_dir(_out_dir(args, out_root, problem), problem)
            campaigns[problem] = [load_campaign(d, problem) for d in args.campaign]
    results = []
    for name in names:
        result = check_problem(name, case=args.case, jobs=jobs,
                               progress=_progress(args.quiet),
                               command=" ".join(["hybridverify", *sys.argv[1:]]),
                               replay_worst=not args.no_report, **envelope)
        if args.case is not None and not envelope["envelope"] and not args.no_envelope:
            result.envelope_note = ("not searched: --case checks one case "
                                    "(add --envelope-runs N to search the envelope too)")
        elif args.no_envelope:
            result.envelope_note = "not searched (--no-envelope)"
        if not args.no_report:
            result.campaigns = campaigns.get(result.problem, [])
            result.report_paths = write_report(result, _out_dir(args, out_root, result.problem),
                                               formats)
            # the certificate the report issued for its directory is the one to verify
            result.certificate_path = result.report_paths.get("certificate",
                                                              result.certificate_path)
        results.append(result)
        if not args.json:
            print(summary_table(result))
            if result.report_paths:
                print("  report: " + ", ".join(result.report_paths.values()))
    code = max(r.exit_code(args.allow_unknown) for r in results)
    if args.json:
        docs = [r.to_json() for r in results]
        print(json.dumps(docs[0] if len(docs) == 1 else
                         {"verdict": Status.HOLDS if code == 0 else Status.VIOLATED,
                          "problems": docs},
                         indent=2, sort_keys=True))
    return code


def _out_dir(args: argparse.Namespace, out_root: Path | None, problem: str) -> Path:
    if out_root is not None:
        return out_root / problem
    return Path(args.out) if args.out else Path("reports") / problem


def write_report(result: CheckResult, out: Path, formats) -> dict:
    """The safety report, with the certificate beside it."""
    from hybridverify.report.render import write_report as render
    return render(result, out, formats)
