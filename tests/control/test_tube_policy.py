"""The tube-policy maneuver commands the rudder of the tube's certified strategy."""

import numpy as np
import pytest

from hybridverify.control.maneuver import ManeuverContext
from hybridverify.control.registry import make_maneuver

import fake_tube


def FakeTube(inside: bool = True) -> fake_tube.FakeTube:
    return fake_tube.FakeTube(inside, lauv_surge=1.1, rudder0=0.1)


def context(t, x_rel, tube):
    eta_auv = np.array([x_rel, 0.2, 0.0, 0.0, 0.0, 0.1])
    nu_auv = np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.05])
    return ManeuverContext.from_vehicles(t, eta_auv, nu_auv, np.zeros(6), np.zeros(6), tube=tube)


def test_commands_the_certified_rudder_from_the_entry_time():
    tube = FakeTube()
    m = make_maneuver("tube_policy")
    m.reset()
    out0 = m.references(context(10.0, -2.0, tube))
    out1 = m.references(context(10.5, -1.5, tube))
    assert tube.queries == 1                       # one strategy, from the entry state
    assert out0.references.rudder == pytest.approx(0.1)
    assert out1.references.rudder == pytest.approx(0.105)
    assert out1.references.surge == pytest.approx(1.1)
    state, s = tube.policy_obj.calls[1]
    assert s == pytest.approx(0.5) and state[0] == pytest.approx(-1.5) and state[3] == 0.05
    assert not out1.done and m.references(context(11.0, 0.01, tube)).done


def test_without_a_strategy_it_holds_heading_and_says_so():
    m = make_maneuver("tube_policy")
    out = m.references(context(0.0, -2.0, FakeTube(inside=False)))
    assert out.references.rudder is None and out.signals["policy_found"] == 0.0
    with pytest.raises(ValueError):
        make_maneuver("tube_policy").references(context(0.0, -2.0, None))
