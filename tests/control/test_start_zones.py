"""Start zones by the turning circle (hybridverify.control.start_zones, docs/maneuvers.md)."""

import math

import numpy as np
import pytest

from hybridverify.control.maneuver import ManeuverOutput, heading_references
from hybridverify.control.roundabout import Zone, classify_zone, segment_clears_circle
from hybridverify.control.start_zones import (PORT, STARBOARD, TURN_MODEL, TurnModel,
                                              clear_turn_heading, los_path_clearance,
                                              turning_circle_clearance)

from maneuver_sim import run

GOAL = (-40.0, 0.0)
DRIFT = (-0.3, 0.0)          # the water past an ROV that surges at 0.3 m/s, no current
# the issue-12 counterexample: 9 m from the ROV, heading across its bow
COUNTER = ((3.4916, -8.3836), 1.1626877331303145)


class _FullRudder:
    """Asks for a heading 115 deg to starboard of the current one: the rudder saturates."""

    name = "full_rudder"
    signal_names = ()

    def __init__(self, surge: float) -> None:
        self.surge = surge

    def reset(self) -> None:
        pass

    def references(self, ctx) -> ManeuverOutput:
        return ManeuverOutput(heading_references(ctx, ctx.psi + 2.0, 0.0, self.surge))


@pytest.mark.parametrize("surge", [0.9, 1.5])
def test_turn_model_fits_the_6dof_full_rudder_turn(surge):
    r = run(_FullRudder(surge), surge0=surge, duration=30.0)
    xy = r.rel[len(r.rel) // 3:, :2]
    a = np.c_[2 * xy, np.ones(len(xy))]
    cx, cy, k = np.linalg.lstsq(a, (xy ** 2).sum(1), rcond=None)[0]
    radius = math.sqrt(k + cx * cx + cy * cy)
    assert radius == pytest.approx(TURN_MODEL.radius(surge), rel=0.05)
    assert cy > 0                                   # a turn to starboard: centre at +y
    assert cx == pytest.approx(TURN_MODEL.advance, abs=0.3)


def test_turn_model_is_validated_data():
    assert TurnModel().radius(0.1) == TurnModel().radius(0.5)   # bounded below
    with pytest.raises(Exception):
        TurnModel(b=0.0)


def test_turning_circle_clearance_geometry():
    # 10 m to port of the ROV's axis, heading +x at 1.5 m/s: R = 4.55 m, centre 0.9 m ahead
    r = TURN_MODEL.radius(1.5)
    starboard = turning_circle_clearance((0.0, -10.0), 0.0, 1.5, STARBOARD, 5.0)
    port = turning_circle_clearance((0.0, -10.0), 0.0, 1.5, PORT, 5.0)
    # without drift: | |c| - R | - R_D, up to the sampling of the circle (36 points)
    assert starboard == pytest.approx(abs(math.hypot(0.9, 10.0 - r) - r) - 5.0, abs=0.01)
    assert port == pytest.approx(min(10.0, math.hypot(0.9, 10.0 + r) - r) - 5.0, abs=0.01)
    assert starboard < 0 < port          # turning towards the ROV sweeps through D
    # water drifting towards the ROV carries the turn away from it into D: 5.7 m in a turn
    drifted = turning_circle_clearance((0.0, -10.0), 0.0, 1.5, PORT, 5.0, drift=(0.0, 0.3))
    assert drifted < 0.0 < port


def test_los_path_clearance_of_a_straight_path_is_the_segment_distance():
    # P4 case 4: (10, 10) heading at the goal, no drift: the path is the segment
    p = (10.0, 10.0)
    psi = math.atan2(GOAL[1] - p[1], GOAL[0] - p[0])
    d = abs(p[0] * (GOAL[1] - p[1]) - p[1] * (GOAL[0] - p[0])) / math.dist(p, GOAL)
    got = los_path_clearance(p, psi, 1.2, GOAL, 1.2, (0.0, 0.0), 5.0)
    assert got == pytest.approx(d - 5.0, abs=0.05)


def test_the_counterexample_is_in_the_los_zone_but_its_path_is_not():
    (p, psi) = COUNTER
    assert classify_zone(p, GOAL) is Zone.LINE_OF_SIGHT and segment_clears_circle(p, GOAL, 5.0)
    assert los_path_clearance(p, psi, 1.5, GOAL, 1.2, DRIFT, 5.0) < -1.0
    # the short turn (to starboard, across the bow) crosses D, the other does not
    assert turning_circle_clearance(p, psi, 1.5, STARBOARD, 5.0) < 0
    assert turning_circle_clearance(p, psi, 1.5, PORT, 5.0) > 1.0


def test_clear_turn_heading_turns_the_other_way_when_the_short_turn_crosses_d():
    (p, psi) = COUNTER
    to_goal = math.atan2(GOAL[1] - p[1], GOAL[0] - p[0])
    heading, side = clear_turn_heading(psi, to_goal, p, 1.5, 5.0)
    assert side == PORT and heading == pytest.approx(psi - math.pi / 2)
    # remembered: still the port side after the heading has moved on
    heading, side = clear_turn_heading(psi - 0.5, to_goal, p, 1.5, 5.0, side=PORT)
    assert side == PORT
    # far from the ROV the short way is clear and kept; a small turn is never changed
    far = (p[0] * 4, p[1] * 4)
    assert clear_turn_heading(psi, to_goal, far, 1.5, 5.0)[0] == pytest.approx(to_goal)
    assert clear_turn_heading(psi, psi + 0.2, p, 1.5, 5.0) == (pytest.approx(psi + 0.2), None)

