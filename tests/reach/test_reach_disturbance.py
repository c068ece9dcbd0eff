"""Named per-channel disturbance terms (disturbance.py) and the spec tables that set them."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach import load_spec, parse_spec
from hybridverify.reach.disturbance import TERM_NAMES, disturbance_terms
from hybridverify.reach.dynamics import DockingModel
from hybridverify.reach.membership import Enclosure
from hybridverify.reach.reach_spec import HoldSpec, MismatchSpec
from hybridverify.reach.strategy import ChainStrategy, default_poles


def _data(**extra):
    d = {"model": {"dynamics": "lauv-yaw", "surge": 1.0, "rov_surge": 0.3},
         "current": {"nominal": [0.0, 0.0], "bound": [0.1, 0.1]}}
    d.update(extra)
    return d


def test_pure_spec_has_zero_mismatch_and_hold_terms():
    spec = load_spec("docking")
    assert spec.mismatch is None and spec.hold is None
    dist = disturbance_terms(DockingModel.from_spec(spec), 3)
    assert [t.name for t in dist.terms] == list(TERM_NAMES)
    assert dist.term("mismatch").zero and dist.term("hold").zero
    assert dist.chain_bound.tolist() == [0.1, 0.0, 0.0] and dist.along_bound == 0.1
    assert "mismatch" not in spec.problem_dict() and "hold" not in spec.problem_dict()


def test_mismatch_and_hold_tables_set_their_channels():
    spec = parse_spec(_data(mismatch={"x": 0.02, "y": 0.03, "yaw": 0.01, "safety_factor": 1.5},
                            hold={"period": 0.05, "rudder_step_deg": 2.0}))
    model = DockingModel.from_spec(spec)
    dist = disturbance_terms(model, 3)
    assert dist.along_bound == pytest.approx(0.12)
    b = dist.chain_bound
    assert b[0] == pytest.approx(0.13) and b[1] == 0.0
    assert b[2] == pytest.approx(model.U * 0.01 + model.U * abs(model.b) * np.radians(2.0))
    # the digest and the round trip see the tables
    assert spec.digest() != parse_spec(_data()).digest()
    again = type(spec).from_dict(spec.to_dict())
    assert again.mismatch == spec.mismatch and again.hold == spec.hold
    assert again.digest() == spec.digest()


def test_mismatch_widens_the_envelope_on_every_direction():
    spec = load_spec("docking")
    wide = dataclasses.replace(spec, mismatch=MismatchSpec(y=0.02, yaw=0.01))
    enc = []
    for s in (spec, wide):
        model = DockingModel.from_spec(s)
        enc.append(Enclosure.build(ChainStrategy.from_poles(model, default_poles(model.kind)),
                                   s.horizon, s.options.step))
    assert np.all(enc[1].delta[1:] > enc[0].delta[1:])


@pytest.mark.parametrize("bad, needle", [
    ({"mismatch": {"y": -0.1}}, "y"),
    ({"mismatch": {"sway": 0.1}}, "sway"),
    ({"hold": {"period": 0.03}}, "period"),
    ({"hold": {"period": 0.05}, "model": {"dynamics": "kinematic"}}, "hold"),
])
def test_bad_tables_are_input_errors(bad, needle):
    data = _data(**{k: v for k, v in bad.items() if k != "model"})
    if "model" in bad:
        data["model"] = bad["model"]
    with pytest.raises(InputError, match=needle):
        parse_spec(data, file="x.toml")


def test_hold_spec_defaults():
    h = HoldSpec()
    assert h.period == 0.05 and h.control_step == pytest.approx(np.radians(1.0))
