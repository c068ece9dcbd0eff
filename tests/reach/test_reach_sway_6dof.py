"""The 6-DOF LAUV flies the held pivot-chain law from states the sway tube calls inside.

A small version of the adversarial 6-DOF figure of benchmarks/bench_reach.py (`sway`): states
the full docking_sway tube (measured [mismatch], 20 Hz hold) calls inside at t = -T, flown by
the held certified strategy on the 6-DOF LAUV from the trimmed flight under constant-corner,
bang-bang and random piecewise-constant currents inside the box: no miss, no collision, and
the reduced target distance within rho (docs/reach.md, "Sway as a state").  Today the tube
certifies no state beyond the target, so these starts are target states (measured there).
"""

from __future__ import annotations

from hybridverify.check.conformance import adversarial_6dof
from hybridverify.reach import load_spec
from hybridverify.reach.tube import Tube

BOX = {"x": (-0.75, -0.05), "y": (-0.55, 0.55), "psi": (-0.2, 0.2), "r": (-0.02, 0.02)}


def test_held_pivot_chain_law_docks_the_6dof_lauv():
    tube = Tube(load_spec("docking_sway"))
    # per state: the 4 constant corners, 1 bang-bang and 1 uniform piecewise-constant history
    res = adversarial_6dof(tube, count=6, seed=5, corners=2, bang_bang=3, uniform=1,
                           box=BOX, initial="trim", batch=150)
    assert res["traces"] == 6 * 6
    assert res["missed"] == 0 and res["collided"] == 0, res
    assert res["claim_violations"] == 0
    assert res["worst_dock_distance"] < 0.5
