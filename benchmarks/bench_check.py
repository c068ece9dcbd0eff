"""Wall time of the analyst's main job, `hybridverify check`, cold and warm, phase by phase.

Prints `name: value unit` lines.  For the problem (default problem5, with its default envelope
search and the report), each as a fresh process from the command line:

- ``check_<problem>_cold_wall``: with an empty cache directory (``HYBRIDVERIFY_CACHE``): the
  README's first command on a fresh machine (reach tubes and LMI solutions computed);
- ``check_<problem>_warm_wall``: again, with the cache the cold run left (tubes and LMI
  solutions from disk, each re-checked: docs/check.md, "Phases and what overlaps");
- for each, the phases of ``check --json`` ``timings`` (validate, reach, simulate, envelope,
  certify, total; the cases and the certificate overlap the envelope search, so the phases
  do not add up to the total), and ``..._outside_pipeline``: the wall time less the
  pipeline's total (interpreter start-up, the report, the JSON);
- the load average before and after (the machine may be shared: compare figures measured
  back to back).

Target (issue 12): ``check problem5`` with its >= 300-run envelope search in <= 30 s on 2 cores.
``--all`` also times ``check all --jobs 2`` (warm).  ``--tree DIR`` times another source tree
(a ``git archive`` of an older commit, say), for a before/after table; ``--keep DIR`` keeps
each run's JSON and report (to compare the outputs of two trees).

Run: python benchmarks/bench_check.py [--problem problem5] [--jobs 2] [--all] [--tree DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PHASES = ("validate", "reach", "simulate", "envelope", "certify", "total")


def timed(args: list[str], cwd: Path, env: dict[str, str]) -> tuple[float, int, dict | None]:
    """Wall seconds, exit code and the parsed ``--json`` output (None if not JSON)."""
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "hybridverify", *args], cwd=cwd, env=env,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    try:
        doc = json.loads(proc.stdout)
    except ValueError:
        doc = None
    return wall, proc.returncode, doc


def phase_lines(prefix: str, wall: float, code: int, doc: dict | None) -> list[str]:
    lines = [f"{prefix}_wall: {wall:.1f} s (exit {code})"]
    timings = (doc or {}).get("timings") or {}
    for name in PHASES:
        if name in timings:
            lines.append(f"{prefix}_{name}: {float(timings[name]):.2f} s")
    if "total" in timings:
        lines.append(f"{prefix}_outside_pipeline: {wall - float(timings['total']):.2f} s")
    env = (doc or {}).get("envelope") or {}
    if env:
        lines.append(f"{prefix}_envelope_runs: {env.get('runs')} runs")
    return lines


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:   # pragma: no cover - not on this platform
        return "n/a"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", default="problem5")
    ap.add_argument("--jobs", default="2")
    ap.add_argument("--all", action="store_true", help="also time `check all` (warm)")
    ap.add_argument("--tree", help="source tree to time (default: this one)")
    ap.add_argument("--keep", help="directory to copy each run's JSON and report into")
    args = ap.parse_args()
    tree = Path(args.tree).resolve() if args.tree else Path(__file__).resolve().parents[1]
    print(f"load_average_before: {load()} (1, 5, 15 min)")
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        env = {**os.environ, "PYTHONPATH": str(tree), "HYBRIDVERIFY_CACHE": str(cwd / "cache")}
        cmd = ["check", args.problem, "--json", "--jobs", args.jobs, "--out", str(cwd / "out")]
        for label in ("cold", "warm"):
            wall, code, doc = timed(cmd, cwd, env)
            for line in phase_lines(f"check_{args.problem}_{label}", wall, code, doc):
                print(line, flush=True)
            if args.keep:
                import shutil
                keep = Path(args.keep) / label
                shutil.rmtree(keep, ignore_errors=True)
                shutil.copytree(cwd / "out", keep)
                (keep / "stdout.json").write_text(json.dumps(doc, indent=1, sort_keys=True))
        if args.all:
            wall, code, _ = timed(["check", "all", "--quiet", "--jobs", args.jobs,
                                   "--out", str(cwd / "all")], cwd, env)
            print(f"check_all_jobs{args.jobs}_wall: {wall:.1f} s (exit {code})")
    print(f"load_average_after: {load()} (1, 5, 15 min)")


if __name__ == "__main__":
    main()
