"""The measured [mismatch] table of docking_sway.toml still covers what the 6-DOF LAUV does.

A small re-run of the 5-state conformance measurement (check/conformance.py, sway_traces: the
6-DOF LAUV from the trimmed flight flying the held pivot-chain law from the held 4-state
operating tube's inside states, under corner currents): every channel's largest residual must
stay within the declared bound.  Measured, not proved; the tube is proved given it.
"""

from __future__ import annotations

import numpy as np

from hybridverify.check.conformance import MODEL_CHANNELS, measure_mismatch
from hybridverify.reach import load_spec


def test_declared_sway_mismatch_covers_a_fresh_measurement():
    spec = load_spec("docking_sway")
    res = measure_mismatch(spec, count=3, histories=2, seed=7)
    declared = np.array(spec.mismatch.bounds("lauv-sway"))
    measured = np.array(res["sway"]["max_residual"])
    assert res["sway"]["channels"] == list(MODEL_CHANNELS["sway"])
    assert res["samples"] > 100
    assert np.all(measured > 0)
    assert np.all(measured <= declared), (measured, declared)
