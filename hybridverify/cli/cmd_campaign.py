"""`hybridverify campaign PROBLEM|FILE --over SPEC ...`: the closed-loop check at scale.

Runs the problem's base case over the start states, currents, ROV surges (and hydrodynamic
perturbations) a campaign spec declares, sampled (Sobol', Latin hypercube) or gridded, on a
local process pool or Dask; streams one CSV row per run, optionally falsifies a target, and
writes attainability maps and a summary.  Exit 0 when every run completed and holds, 1 when a
run was violated, unknown or failed, 2 for bad input, 130 when interrupted (resumable).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from hybridverify.cli.args import count, number
from hybridverify.errors import InputError


def register(sub) -> None:
    p = sub.add_parser(
        "campaign", help="run a problem over sampled start states and currents",
        description="Run the closed-loop check of a problem over the start positions, "
                    "headings, currents, ROV surges and hydrodynamic perturbations that a "
                    "campaign spec declares (a .toml file or a built-in name), write a CSV row "
                    "per run, attainability maps and a summary, and optionally search for the "
                    "worst case of a property.")
    p.add_argument("problem", help="built-in problem name or automaton file")
    p.add_argument("--over", required=True, metavar="SPEC",
                   help="campaign spec: .toml file or built-in name (e.g. problem3-behind)")
    how = p.add_mutually_exclusive_group()
    how.add_argument("--samples", metavar="N", help="number of sampled runs (spec's default)")
    how.add_argument("--grid", metavar="LEVELS",
                     help="a grid instead of the sampler: N levels in every varied "
                          "dimension, or name=N,name=N,...")
    p.add_argument("--executor", default="local", metavar="local|dask",
                   help="local process pool (default) or dask.distributed")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="Dask scheduler address (default: a LocalCluster)")
    p.add_argument("--jobs", metavar="N", help="worker processes (default: all cores)")
    p.add_argument("--out", metavar="DIR", help="output directory "
                   "(default: campaign-PROBLEM-SPEC)")
    p.add_argument("--resume", action="store_true",
                   help="continue the campaign in --out, skipping the runs it holds")
    p.add_argument("--overwrite", action="store_true",
                   help="discard the results already in --out")
    p.add_argument("--falsify", metavar="PROPERTY",
                   help="search for the worst case of a property margin, final_distance or "
                        "min_dist_rov")
    p.add_argument("--falsify-budget", metavar="N",
                   help="new runs the falsification may spend (spec's default)")
    p.add_argument("--base-case", metavar="K",
                   help="case that supplies the values not varied (spec's default, else the "
                        "first case)")
    p.add_argument("--timeout", metavar="S", default="120",
                   help="seconds a run may take before it is recorded as a timeout "
                        "(local pool; default 120)")
    p.add_argument("--no-maps", action="store_true", help="skip the PNG maps")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.set_defaults(func=run)


def _optional_count(text: str | None, flag: str) -> int | None:
    """A flag's whole number (:func:`~hybridverify.cli.args.count`), None when not given."""
    return None if text is None else count(text, flag)


def parse_grid(text: str) -> dict[str, int]:
    """``5`` (every varied dimension) or ``x=7,y=5`` (``*=N`` for the rest)."""
    text = text.strip()
    if "=" not in text:
        return {"*": count(text, "--grid")}
    out: dict[str, int] = {}
    for part in text.split(","):
        name, sep, value = part.partition("=")
        name = name.strip()
        if not sep or not name:
            raise InputError(f"--grid needs name=levels pairs, got `{part}`",
                             hint="for example --grid x=7,y=5 or --grid 5")
        if name in out:
            raise InputError(f"--grid names `{name}` twice")
        out[name] = count(value.strip(), f"--grid {name}")
    return out


def run(args: argparse.Namespace) -> int:
    from hybridverify.campaign import Campaign, CampaignInterrupted, CampaignOptions, load_spec
    spec = load_spec(args.over)
    timeout = number(args.timeout, "--timeout", minimum=0.0)
    if args.resume and args.overwrite:
        raise InputError("--resume and --overwrite exclude each other")
    out = Path(args.out) if args.out else Path(f"campaign-{Path(args.problem).stem}-"
                                               f"{spec.name}")
    options = CampaignOptions(   # checks the executor choice (unknown -> the close match)
        out=out, samples=_optional_count(args.samples, "--samples"),
        grid=parse_grid(args.grid) if args.grid is not None else None,
        executor=args.executor, scheduler=args.scheduler,
        jobs=_optional_count(args.jobs, "--jobs"), resume=args.resume,
        overwrite=args.overwrite, falsify=args.falsify,
        falsify_budget=_optional_count(args.falsify_budget, "--falsify-budget"),
        base_case=args.base_case, timeout=timeout or None, maps=not args.no_maps)
    campaign = Campaign(args.problem, spec, options)
    try:
        result = campaign.run()
    except CampaignInterrupted as exc:
        r = exc.result.summary["runs"]
        print(f"hybridverify: campaign interrupted: {r['done']} of {r['planned']} runs recorded "
              f"in {out / 'results.csv'}; continue with --resume", file=sys.stderr)
        return 130
    s = result.summary
    if args.json:
        print(json.dumps(s, indent=2, sort_keys=True))
        return result.exit_code
    r = s["runs"]
    t = s["timing"]
    print(f"{s['problem']} campaign {s['campaign']} (case {s['base_case']}, {s['sampler']}, "
          f"seed {s['seed']}) on {s['executor']}")
    print(f"  runs: {r['done']}/{r['planned']} recorded ({t['new_sample_runs']} new, "
          f"{t['resumed_runs']} from the results file), {r['failed']} failed")
    print("  outcomes: " + ", ".join(f"{k} {v}" for k, v in s["outcomes"].items()))
    print("  verdicts: " + ", ".join(f"{k} {v}" for k, v in s["verdicts"].items()))
    if s.get("fraction_docked") is not None:
        print(f"  fraction docked: {s['fraction_docked']:.3f}")
    if t.get("runs_per_min"):
        print(f"  rate: {t['runs_per_min']:.1f} runs/min")
    f = s.get("falsification")
    if f:
        kind = "counterexample" if f.get("violated") else "worst case (no violation)"
        print(f"  falsify {f['target']}: {kind}: {f.get('worst_text')} "
              f"({f['new_runs']} new runs)")
        if f.get("command"):
            print(f"    {f['command']}")
        if f.get("note"):
            print(f"    note: {f['note']}")
    files = s["files"]
    print(f"  results: {files['results']}")
    if "map_start" in files:
        print(f"  maps: {files['map_start']}, {files['map_current']}")
    print(f"  summary: {files['summary_md']}")
    return result.exit_code
