"""The measured [mismatch] table of docking_6dof.toml still covers what the 6-DOF LAUV does.

A small re-run of the conformance measurement (check/conformance.py: the 6-DOF LAUV flying the
held certified strategy from inside states, started from the trimmed flight, under corner
currents): every channel's largest residual must stay within the declared bound (so a change
of the vehicle, the law or the hold that makes the table stale fails here).  The table is
measured, not proved; the tube is proved given it.
"""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.check.conformance import measure_mismatch
from hybridverify.reach.tube import Tube


@pytest.fixture(scope="module")
def spec():
    return load_spec("docking_6dof")


def test_declared_mismatch_covers_a_fresh_measurement(spec):
    res = measure_mismatch(spec, count=4, histories=2, seed=7)
    declared = np.array(spec.mismatch.bounds())
    measured = np.array(res["max_residual"])
    assert res["samples"] > 100
    assert np.all(measured > 0)
    assert np.all(measured <= declared), (measured, declared)


def test_mismatch_leaves_only_the_target(spec):
    """With the measured bounds the 4-state tube certifies no state outside the target (the
    reason docking_6dof.toml is a file of its own and the model needs the sway)."""
    tube = Tube(spec.with_overrides(current_nominal=(0.0, 0.3), surge=float(np.hypot(1, 0.3))))
    rng = np.random.default_rng(0)
    S = np.column_stack([rng.uniform(-4, 0, 4000), rng.uniform(-1.5, 1.5, 4000),
                         rng.uniform(-0.6, 0.3, 4000), rng.uniform(-0.05, 0.05, 4000)])
    ins, _ = tube.inside_many(S, -5.0)
    outside_target = tube.model.distance(S) > tube.model.rho
    assert not np.any(ins & outside_target)
    assert "measured, not proved" in tube.claim and "0.05 s" in tube.claim
