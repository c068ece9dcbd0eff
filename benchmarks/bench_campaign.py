"""Campaign throughput and the 1,000-run problem 3 campaign (issue 8).

Prints one figure per line, `name: value unit`.

Modes:
- ``rate`` (default): the same RUNS runs of the built-in ``problem3-behind`` campaign (starts
  in a 60 x 40 m box behind the ROV, currents up to 0.4 m/s) on a 2-process local pool and on
  a 2-worker dask LocalCluster, in ABBA order (``--repeat`` passes each); runs per minute end
  to end (executor start-up included, best pass), the mean wall and CPU time of a run, and the
  Dask overhead relative to the local pool.  Targets: >= 60 runs/min, overhead < 15 %.
- ``thousand``: the campaign through the real CLI in a subprocess, SIGKILLed (process group)
  once half of its runs are in the results file, then resumed with ``--resume``; checks that
  the file recovers, that the resume runs exactly the missing runs, that no run is recorded
  twice and that the maps exist.  ``--samples N`` runs the first N points of the 1,000 (Sobol'
  prefix) and extrapolates the wall time to 1,000.

Run: python benchmarks/bench_campaign.py [rate [RUNS] [--repeat R] | thousand [--samples N]]
"""

from __future__ import annotations

import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from hybridverify.campaign import load_spec, recover, run_campaign  # noqa: E402

SPEC = "problem3-behind"


def rate(runs: int, jobs: int = 2, repeat: int = 1) -> None:
    """Local pool vs Dask LocalCluster, in ABBA order (local, dask, dask, local, ...) so that
    a drifting machine load hits both alike; the best rate of each is reported."""
    spec = load_spec(SPEC)
    tmp = Path(tempfile.mkdtemp(prefix="bench-campaign-"))
    order = []
    for i in range(repeat):
        order += ["local", "dask"] if i % 2 == 0 else ["dask", "local"]
    try:
        best: dict[str, float] = {}
        cpu: dict[str, list[float]] = {"local": [], "dask": []}
        wall_run: dict[str, list[float]] = {"local": [], "dask": []}
        for n, executor in enumerate(order):
            out = tmp / f"{executor}-{n}"
            t0 = time.perf_counter()
            result = run_campaign("problem3", spec, out=out, samples=runs, jobs=jobs,
                                  executor=executor, maps=False)
            wall = time.perf_counter() - t0
            done = result.summary["timing"]["new_runs"]
            failed = result.summary["runs"]["failed"]
            per_min = done / wall * 60.0
            best[executor] = max(best.get(executor, 0.0), per_min)
            cpu[executor] += [r.get("cpu_time") or 0.0 for r in result.rows]
            wall_run[executor] += [r.get("wall_time") or 0.0 for r in result.rows]
            print(f"campaign_{executor}_{jobs}_pass{n}_rate: {per_min:.1f} runs/min "
                  f"({done} runs, {failed} failed, {wall:.1f} s)")
        for executor in ("local", "dask"):
            print(f"campaign_{executor}_{jobs}_rate: {best[executor]:.1f} runs/min")
            print(f"campaign_{executor}_{jobs}_mean_run_wall: "
                  f"{sum(wall_run[executor]) / len(wall_run[executor]):.3f} s")
            print(f"campaign_{executor}_{jobs}_mean_run_cpu: "
                  f"{sum(cpu[executor]) / len(cpu[executor]):.3f} s")
        overhead = (best["local"] - best["dask"]) / best["local"] * 100.0
        print(f"campaign_dask_overhead: {overhead:.1f} %")
        a, _ = recover(tmp / "local-0" / "results.csv")
        b, _ = recover(tmp / "dask-1" / "results.csv")
        same = sorted((r["run"], r["outcome"], r["final_distance"]) for r in a) == \
            sorted((r["run"], r["outcome"], r["final_distance"]) for r in b)
        print(f"campaign_dask_equals_local: {int(same)} bool")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _rows(path: Path) -> int:
    try:
        return path.read_bytes().count(b"\n") - 1
    except FileNotFoundError:
        return 0


def thousand(samples: int, jobs: int = 2, out: Path | None = None) -> None:
    out = out or Path(tempfile.mkdtemp(prefix="bench-campaign-1000-")) / "out"
    cmd = [sys.executable, "-m", "hybridverify", "campaign", "problem3", "--over", SPEC,
           "--samples", str(samples), "--jobs", str(jobs), "--out", str(out)]
    results = out / "results.csv"
    half = samples // 2
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd + ["--overwrite"], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)
    while proc.poll() is None and _rows(results) < half:
        time.sleep(0.2)
    first_leg = time.perf_counter() - t0
    killed = proc.poll() is None
    if killed:
        os.killpg(proc.pid, signal.SIGKILL)        # the process group this script started
    proc.wait()
    rows, report = recover(results)
    print(f"campaign_{samples}_killed_after: {len(rows)} runs")
    print(f"campaign_{samples}_first_leg_wall: {first_leg:.1f} s")
    print(f"campaign_{samples}_torn_lines_recovered: {report['torn']} lines")
    t1 = time.perf_counter()
    p = subprocess.run(cmd + ["--resume"], capture_output=True, text=True)
    second_leg = time.perf_counter() - t1
    new = None
    for line in p.stdout.splitlines():
        if line.strip().startswith("runs:"):
            new = int(line.split("(")[1].split(" new")[0])
    final, report2 = recover(results)
    keys = [r["run"] for r in final]
    print(f"campaign_{samples}_resume_exit: {p.returncode} code")
    print(f"campaign_{samples}_resume_new_runs: {new} runs (expected {samples - len(rows)})")
    print(f"campaign_{samples}_rows: {len(final)} rows")
    print(f"campaign_{samples}_duplicate_rows: {len(keys) - len(set(keys))} rows")
    print(f"campaign_{samples}_second_leg_wall: {second_leg:.1f} s")
    total = first_leg + second_leg
    per_min = samples / total * 60.0
    print(f"campaign_{samples}_total_wall: {total:.1f} s")
    print(f"campaign_{samples}_rate: {per_min:.1f} runs/min")
    if samples != 1000:
        print(f"campaign_1000_extrapolated_wall: {1000 / per_min * 60.0:.0f} s")
    outcomes: dict[str, int] = {}
    for r in final:
        outcomes[r["outcome"]] = outcomes.get(r["outcome"], 0) + 1
    for k, v in sorted(outcomes.items()):
        print(f"campaign_{samples}_outcome_{k}: {v} runs")
    for name in ("map_start.png", "map_current.png"):
        ok = (out / name).exists() and (out / name).read_bytes()[:4] == b"\x89PNG"
        print(f"campaign_{samples}_{name.replace('.png', '')}: {int(ok)} bool")
    print(f"campaign_{samples}_out: {out} path")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", nargs="?", default="rate", choices=("rate", "thousand"))
    ap.add_argument("runs", nargs="?", type=int, default=60, help="runs per executor (rate)")
    ap.add_argument("--samples", type=int, default=1000, help="campaign size (thousand)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2, help="ABBA passes per executor (rate)")
    ap.add_argument("--out", type=Path, help="output directory (thousand)")
    args = ap.parse_args()
    if args.mode == "rate":
        rate(args.runs, args.jobs, args.repeat)
    else:
        thousand(args.samples, args.jobs, args.out)


if __name__ == "__main__":
    main()
