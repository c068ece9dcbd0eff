"""The 6-DOF LAUV flies the held certified strategy (small version of bench_reach.py's
adversarial evaluation) and problem 4 case 5 docks from the start that collided before."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import pytest

from hybridverify.reach import load_spec
from hybridverify.check.conformance import adversarial_6dof
from hybridverify.reach.tube import Tube

CASE5 = dict(current_nominal=(0.0, 0.3), surge=math.hypot(1.0, 0.3))


def test_inside_states_of_the_held_tube_dock_on_the_6dof_vehicle():
    spec = dataclasses.replace(load_spec("docking_6dof"), mismatch=None).with_overrides(**CASE5)
    res = adversarial_6dof(Tube(spec), count=3, seed=11, corners=4, bang_bang=1, uniform=1)
    assert res["traces"] == 18
    assert res["missed"] == 0 and res["collided"] == 0 and res["docked"] == 18
    assert res["worst_dock_distance"] < 0.5


# (-2.23, -0.78, psi -0.04) collided under the line-of-sight law when the continuous-time tube
# called it inside; the held tube problem 4 reads now (docking_held.toml) leaves it outside
# (margin -0.058 m), so it is no direct-dock start any more.  Case 5's own start is inside the
# held tube: it docks flying the held certified law.
@pytest.mark.parametrize("position, attitude", [("-2.0,0.0,0", "0,0,-0.29")])
def test_problem4_case5_docks_flying_the_held_certified_law(position, attitude, tmp_path):
    p = subprocess.run([sys.executable, "-m", "hybridverify", "simulate", "problem4", "--case",
                        "5", f"--auv-position={position}", f"--auv-attitude={attitude}",
                        "--json"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["modes"][:2] == ["direct_dock", "docked"], out["modes"]
    assert out["outcome"] == "docked" and out["final_distance"] < 0.5, out
