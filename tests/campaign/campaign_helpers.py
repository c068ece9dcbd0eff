"""Helpers of the campaign tests: a small, fast spec (starts just behind problem 3's glide
path, about 0.5 s a run) and a helper that runs the real CLI in a subprocess."""

from __future__ import annotations

import subprocess
import sys

PY = sys.executable

SMALL = {
    "campaign": {"name": "small", "base_case": 1},
    "start": {"x": [-50.0, -42.0], "y": [-4.0, 4.0]},
    "current": {"vcy": [-0.2, 0.2]},
    "sampler": {"method": "sobol", "seed": 5, "samples": 4},
}

SMALL_TOML = """
[campaign]
name = "small"
base_case = 1

[start]
x = [-50.0, -42.0]
y = [-4.0, 4.0]

[current]
vcy = [-0.2, 0.2]

[sampler]
method = "sobol"
seed = 5
samples = 4
"""


def cli(*args: str, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """Run `hybridverify ARGS...` in a subprocess."""
    return subprocess.run([PY, "-m", "hybridverify", *args], capture_output=True, text=True,
                          timeout=timeout)


def comparable(rows):
    """Rows without what differs between identical runs (wall and CPU time), in key order."""
    drop = {"wall_time", "cpu_time"}
    return sorted(({k: v for k, v in r.items() if k not in drop} for r in rows),
                  key=lambda r: r["run"])
