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


@pytest.mark.parametrize("position, attitude", [("-2.23,-0.78,0", "0,0,-0.04")])
def test_problem4_case5_docks_from_the_start_that_collided(position, attitude, tmp_path):
    p = subprocess.run([sys.executable, "-m", "hybridverify", "simulate", "problem4", "--case",
                        "5", f"--auv-position={position}", f"--auv-attitude={attitude}",
                        "--json"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["outcome"] == "docked", out["outcome"]   # main's line-of-sight law: collided
