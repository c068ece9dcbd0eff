"""Direct dock flies the tube's certified strategy, sampled at the control period and held."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridverify.control.dock import DirectDockManeuver, DirectDockParams
from hybridverify.control.maneuver import ManeuverContext
from hybridverify.control.tube_policy import reach_state

import fake_tube


def FakeTube(inside: bool = True) -> fake_tube.FakeTube:
    return fake_tube.FakeTube(inside, lauv_surge=1.04, rudder0=0.02, hold_period=0.05)


def context(t, x_rel, tube, phi=0.0):
    eta_auv = np.array([x_rel, 0.2, 0.0, phi, 0.0, -0.2])
    nu_auv = np.array([1.0, 0.0, 0.0, 0.0, 0.01, 0.05])
    return ManeuverContext.from_vehicles(t, eta_auv, nu_auv, np.zeros(6), np.zeros(6), tube=tube)


def test_inside_the_tube_direct_dock_commands_the_held_certified_rudder():
    tube = FakeTube()
    m = DirectDockManeuver(DirectDockParams(surge=0.7))
    out0 = m.references(context(3.0, -2.0, tube))
    # a sample taken 1e-9 s early is still sample 10: the strategy time is k h exactly
    out1 = m.references(context(3.5 - 1e-9, -1.6, tube))
    assert tube.queries == 1
    assert out0.references.rudder == pytest.approx(0.02)
    assert tube.policy_obj.calls[1][1] == 0.5
    assert out1.references.rudder == pytest.approx(0.025)
    assert out1.references.surge == pytest.approx(1.04)   # the reach model's U, through water
    assert not out1.done and m.references(context(4.0, 0.01, tube)).done


def test_the_reach_state_uses_the_euler_heading_rate():
    ctx = context(0.0, -2.0, FakeTube(), phi=0.2)
    z = reach_state(ctx)
    assert z[:3] == pytest.approx([-2.0, 0.2, -0.2])
    assert z[3] == pytest.approx(0.01 * math.sin(0.2) + 0.05 * math.cos(0.2))


@pytest.mark.parametrize("tube, law", [(FakeTube(inside=False), "tube"), (None, "tube"),
                                       (FakeTube(), "los")])
def test_outside_the_tube_or_by_choice_it_steers_by_line_of_sight(tube, law):
    m = DirectDockManeuver(DirectDockParams(surge=0.7, law=law))
    out = m.references(context(0.0, -2.0, tube))
    assert out.references.rudder is None
    if tube is not None and law == "los":
        assert tube.queries == 0
