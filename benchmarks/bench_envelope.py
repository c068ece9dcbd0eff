"""Speed of supervised runs, as an envelope search makes them (issue 12, "Fast runs").

Prints one figure per line, `name: value unit`:
- the real-time factor of problem 3 case 1 and problem 5 case 2 on one core (simulated time over
  the wall time of `run_case`, the run and its judgement; median of repeated runs in one warm
  process, so start-up and the one-time compilation are excluded), and the same over CPU time
  (steadier on a shared machine);
- supervised runs per minute on 2 cores: a local pool of 2 worker processes running a fixed,
  seeded set of problem 4 and problem 5 envelope runs (starts, headings and currents drawn from
  the problems' envelopes, currents up to 0.3 m/s), after one warm-up run per worker; each run
  builds its own tube's certificate inside the clock, as `check`'s envelope runs do
  (``tube_for_case(..., cache=False)``, check/run_task.py; ``tube_warmup`` times the tubes of
  the runs with the disk cache, before the clock).

  The same over the workers' CPU time (``supervised_runs_per_cpu_minute_...``: what as many
  unloaded cores would do, the pool's own overhead left out; steadier on a shared machine).

With ``--grid-tubes`` every run gets the tube of its current's grid cell instead of its own
(``tube_for_case(..., grid=True)``), for comparing speeds; ``check`` uses own tubes.
With ``--check`` it also times ``hybridverify check problem5 --no-report --jobs J`` (its
default 300-run envelope search) in a fresh process: ``check_problem5_wall``.

Run: python benchmarks/bench_envelope.py [--runs N] [--jobs J] [--grid-tubes] [--check]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

SEED = 12


def envelope_tasks(n: int, seed: int = SEED) -> list[tuple[str, int, dict]]:
    """n runs, alternately problem 4 (annulus 2-29 m round the ROV, any heading) and problem 5
    (30-70 m behind the ROV, heading +-30 deg), currents up to 0.3 m/s in any direction."""
    rng = np.random.default_rng(seed)
    tasks = []
    for i in range(n):
        speed, direction = rng.uniform(0.0, 0.3), rng.uniform(-math.pi, math.pi)
        current = [speed * math.cos(direction), speed * math.sin(direction), 0.0]
        if i % 2 == 0:
            r, bearing = rng.uniform(8.0, 28.95), rng.uniform(-math.pi, math.pi)
            pos = [1.05 + r * math.cos(bearing), r * math.sin(bearing), 0.0]
            heading = rng.uniform(-math.pi, math.pi)
            tasks.append(("problem4", 3, {"auv_position": pos, "auv_attitude": [0, 0, heading],
                                          "current": current}))
        else:
            pos = [rng.uniform(-70.0, -30.0), rng.uniform(-30.0, 30.0), 0.0]
            heading = math.radians(rng.uniform(-30.0, 30.0))
            tasks.append(("problem5", 2, {"auv_position": pos, "auv_attitude": [0, 0, heading],
                                          "current": current}))
    return tasks


_PROBLEMS: dict = {}


def run_one(task: tuple[str, int, dict, bool | None]) -> tuple[str, float, float]:
    """One envelope run in a worker: (outcome, simulated seconds, CPU seconds)."""
    from hybridverify.check.run import load_problem, run_case, select_cases, with_overrides
    from hybridverify.check.tubes import tube_for_case
    problem, number, data, grid = task
    if problem not in _PROBLEMS:
        _PROBLEMS[problem] = load_problem(problem)
    a = _PROBLEMS[problem]
    c0 = time.process_time()
    case = with_overrides(select_cases(a, number)[0], data, None)
    # cache=False: as check's envelope runs take their tubes (check/run_task.py: a run that
    # only queries membership builds its tube's certificate, cheaper than loading it)
    result = run_case(a, case, tube=tube_for_case(a, case, cache=False, **_grid(grid)))
    return result.outcome, result.duration, time.process_time() - c0


def _grid(grid: bool | None) -> dict:
    return {} if grid is None else {"grid": grid}


def real_time_factor(problem: str, number: int, repeats: int) -> tuple[float, float]:
    """(simulated / wall, simulated / CPU) of one case, medians over ``repeats`` warm runs."""
    from hybridverify.check.run import load_problem, run_case, select_cases
    from hybridverify.check.tubes import tube_for_case
    a = load_problem(problem)
    case = select_cases(a, number)[0]
    tube = tube_for_case(a, case)
    run_case(a, case, tube=tube)            # warm: compiled functions, designs, tube
    walls, cpus, duration = [], [], 0.0
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        r = run_case(a, case, tube=tube)
        walls.append(time.perf_counter() - w0)
        cpus.append(time.process_time() - c0)
        duration = r.duration
    return duration / statistics.median(walls), duration / statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=40)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--grid-tubes", action="store_true", help="tubes of the current grid's cells")
    ap.add_argument("--check", action="store_true", help="also time `check problem5`")
    args = ap.parse_args()

    for problem, number in (("problem3", 1), ("problem5", 2)):
        wall, cpu = real_time_factor(problem, number, args.repeats)
        print(f"real_time_factor_{problem}_case{number}: {wall:.0f} x")
        print(f"real_time_factor_cpu_{problem}_case{number}: {cpu:.0f} x")

    from hybridverify.check.run import load_problem, select_cases, with_overrides
    from hybridverify.check.tubes import tube_for_case
    grid = True if args.grid_tubes else None
    tasks = [(*t, grid) for t in envelope_tasks(args.runs)]
    t0 = time.perf_counter()
    for problem, number, data, _ in tasks:     # the tubes of the runs, on disk
        a = load_problem(problem)
        tube_for_case(a, with_overrides(select_cases(a, number)[0], data, None), **_grid(grid))
    print(f"tube_warmup: {time.perf_counter() - t0:.1f} s")
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        list(pool.map(run_one, tasks[:args.jobs]))      # start-up and compilation, untimed
        t0 = time.perf_counter()
        results = list(pool.map(run_one, tasks))
        wall = time.perf_counter() - t0
    simulated = sum(d for _, d, _ in results)
    cpu = sum(c for _, _, c in results)
    print(f"supervised_runs_per_minute_{args.jobs}_cores: {len(tasks) / wall * 60.0:.0f} runs/min")
    print(f"supervised_runs_per_cpu_minute_{args.jobs}_cores: "
          f"{len(tasks) / cpu * 60.0 * args.jobs:.0f} runs/min")
    print(f"envelope_runs_simulated_per_wall_second: {simulated / wall:.0f} x")
    outcomes: dict[str, int] = {}
    for o, _, _ in results:
        outcomes[o] = outcomes.get(o, 0) + 1
    print("envelope_outcomes: " + ", ".join(f"{k}={v}" for k, v in sorted(outcomes.items()))
          + " runs")
    if args.check:
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "hybridverify", "check", "problem5",
                               "--no-report", "--jobs", str(args.jobs)],
                              capture_output=True, text=True)
        print(f"check_problem5_wall: {time.perf_counter() - t0:.1f} s")
        print(f"check_problem5_exit: {done.returncode} code")


if __name__ == "__main__":
    main()
