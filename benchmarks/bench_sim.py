"""Simulation speed and accuracy (issue: vehicles, regulation and simulation core).

Prints one figure per line, `name: value unit`:
- the real-time factor of a 100 s closed-loop LAUV run (heading and depth autopilots), on one
  core, for the compiled closed loop and for the general Python loop (LAUV + ROV);
- the final-position difference against the same run at a 10x finer integration step.

Run: python benchmarks/bench_sim.py
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from hybridverify.control.autopilot import LAUVAutopilot, References  # noqa: E402
from hybridverify.control.rov_control import ROVController  # noqa: E402
from hybridverify.sim.closed_loop import autopilot_controller, simulate  # noqa: E402
from hybridverify.sim.compiled import autopilot_step_function, run_autopilot  # noqa: E402
from hybridverify.sim.plant import Plant, initial_state  # noqa: E402

DURATION = 100.0
REFS = References(psi=np.pi / 2, depth=10.0, surge=1.5)


def best_of(fn, repeats=5):
    best = float("inf")
    out = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = LAUVAutopilot()
    x0 = np.zeros(12)
    x0[2] = 5.0
    x0[6] = 1.5
    speed = ap.scheduled_speed(REFS.surge)
    step = autopilot_step_function(ap, 0.05, 4, speed)
    fine_step = autopilot_step_function(ap, 0.05, 40, speed)
    run_autopilot(ap, x0, REFS, 1.0, step=step)  # warm-up
    elapsed, run = best_of(lambda: run_autopilot(ap, x0, REFS, DURATION, step=step))
    fine = run_autopilot(ap, x0, REFS, DURATION, step=fine_step)
    print(f"compiled_closed_loop_realtime_factor: {DURATION / elapsed:.0f} x")
    print(f"compiled_closed_loop_wall_time: {elapsed * 1e3:.1f} ms")
    err = np.linalg.norm(run.x[-1, :3] - fine.x[-1, :3])
    print(f"final_position_difference_vs_10x_finer_step: {err * 100:.2e} cm")

    plant, fine_plant = Plant(substeps=4), Plant(substeps=40)
    xj = initial_state(x0[:6], x0[6:])
    ctrl = autopilot_controller(ap, lambda t, x: REFS)
    loop_time, loop = best_of(lambda: simulate(plant, ctrl, ROVController(), xj, DURATION), 3)
    loop_fine = simulate(fine_plant, ctrl, ROVController(), xj, DURATION)
    print(f"python_loop_realtime_factor_auv_and_rov: {DURATION / loop_time:.0f} x")
    err = np.linalg.norm(loop.x[-1, :3] - loop_fine.x[-1, :3])
    print(f"python_loop_final_position_difference_vs_10x_finer_step: {err * 100:.2e} cm")


if __name__ == "__main__":
    main()
