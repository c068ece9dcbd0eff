"""The 6-DOF LAUV under the held pivot-chain law from target states the sway tube calls inside.

A small version of the adversarial 6-DOF figure of benchmarks/bench_reach.py (`sway`): states
the full docking_sway tube (measured [mismatch], 20 Hz hold) calls inside at t = -T, flown by
the held certified strategy on the 6-DOF LAUV from the trimmed flight under constant-corner,
bang-bang and random piecewise-constant currents inside the box: no miss, no collision, and
the reduced target distance within rho (docs/reach.md, "Sway as a state").  The tube
certifies no state beyond the target, so every start here already lies in the target
(d <= rho): the test checks that the 6-DOF LAUV keeps the claim and docks from there, not that
it reaches the target from outside (the test asserts the starts are target states, so it is to
be extended when the tube certifies beyond the target).
"""

from __future__ import annotations

from hybridverify.check.conformance import adversarial_6dof, inside_starts
from hybridverify.reach import load_spec
from hybridverify.reach.tube import Tube

BOX = {"x": (-0.75, -0.05), "y": (-0.55, 0.55), "psi": (-0.2, 0.2), "r": (-0.02, 0.02)}


def test_held_pivot_chain_law_docks_the_6dof_lauv_from_target_states():
    """From states in the target that the full tube calls inside: no miss, no collision,
    no claim violation, the worst dock distance inside the 0.5 m mouth."""
    tube = Tube(load_spec("docking_sway"))
    # per state: the 4 constant corners, 1 bang-bang and 1 uniform piecewise-constant history
    res = adversarial_6dof(tube, count=6, seed=5, corners=2, bang_bang=3, uniform=1,
                           box=BOX, initial="trim", batch=150)
    assert res["traces"] == 6 * 6
    assert res["missed"] == 0 and res["collided"] == 0, res
    assert res["claim_violations"] == 0
    assert res["worst_dock_distance"] < 0.5
    # what it claims: the starts are target states (the same draw as adversarial_6dof's)
    starts = inside_starts(tube, 6, 5, BOX, 150)
    assert (tube.model.distance(starts) <= tube.model.rho).all()
