"""Wall time of the analyst's main job (issue: `hybridverify check`).

Prints `name: value unit` lines: `check problem5` and `check all --jobs 2`, each as a fresh
process from the command line (reach tubes from the disk cache after a first, warming run,
whose time is printed too).  Targets: problem5 <= 20 s, all five <= 90 s on 2 cores.

Run: python benchmarks/bench_check.py
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import time
from pathlib import Path


def timed(*args: str, cwd: Path) -> tuple[float, int]:
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "hybridverify", *args], cwd=cwd,
                          capture_output=True, text=True)
    return time.perf_counter() - t0, proc.returncode


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        cwd = Path(tmp)
        t, code = timed("check", "problem5", "--quiet", "--jobs", "2", cwd=cwd)
        print(f"check_problem5_first_run_wall_time: {t:.1f} s (exit {code})")
        t, code = timed("check", "problem5", "--quiet", "--jobs", "2", cwd=cwd)
        print(f"check_problem5_wall_time: {t:.1f} s (exit {code})")
        t, code = timed("check", "all", "--quiet", "--jobs", "2", cwd=cwd)
        print(f"check_all_jobs2_wall_time: {t:.1f} s (exit {code})")


if __name__ == "__main__":
    main()
