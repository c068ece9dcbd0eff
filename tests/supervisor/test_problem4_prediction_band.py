"""Problem 4: path predictions judged over the turning-radius band (issue 12 item 5;
docs/maneuvers.md, "Start zones").

The 300-run envelope search (seed 1) found a start 11.7 m off the starboard bow heading
-119 deg, roughly at the ROV.  It was boxed in and moved away; after 0.36 s the predicted
roundabout path flipped from skimming D (0.13 m) to clearing it by 2.6 m (a branch of the
path: the first turn's side), the supervisor started the roundabout right at the flip, and the
vehicle flew the skimming branch into D by 0.17 m.  The path predictions are now the worst
over the turning radius scaled by 1 -/+ 8 % (``start_zones.RADIUS_BAND``), the model's error
and the neighbouring branch.
"""

import math

import pytest

from hybridverify.check.run import load_problem
from hybridverify.control.roundabout import RoundaboutParams
from hybridverify.control.roundabout_path import roundabout_path_clearance
from hybridverify.control.start_zones import RADIUS_BAND, TURN_MODEL, los_path_clearance
from problem4_replays import replay, assert_docks_with_every_claim

#: start (m), heading (rad), earth current (m/s): the replays found by the envelope search
REPLAYS = {
    "flip-of-the-first-turn": ((9.051, 8.4978, 0.0), -2.074013147388406,
                               (0.13421, -0.0235, 0.0)),
}
ROUNDABOUT = RoundaboutParams(surge=1.5, surge_frame="water", clear_turns=True)


@pytest.fixture(scope="module")
def problem4():
    return load_problem("problem4")


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_the_roundabout_waits_until_both_branches_clear_d(problem4, name):
    result = replay(problem4, *REPLAYS[name])
    assert_docks_with_every_claim(result)
    assert result.min_dist_rov_before_final_approach > 6.0


def test_the_band_sees_the_other_branch():
    """At the pose where the run started the roundabout the nominal model predicts 2.6 m;
    a radius 8 % smaller gives the skimming branch."""
    pose, psi, u = (8.698, 7.974), -2.0101829463875855, 1.4431002199031444
    drift = (0.13421 - 0.3, -0.0235)
    nominal = roundabout_path_clearance(pose, psi, u, (-40.0, 0.0), drift, ROUNDABOUT,
                                        los_speed=1.2, radius_band=0.0)
    banded = roundabout_path_clearance(pose, psi, u, (-40.0, 0.0), drift, ROUNDABOUT,
                                       los_speed=1.2)
    assert nominal > 2.0
    assert banded < 1.0      # below problem 4's turn_margin: not yet


def test_the_los_band_is_the_worst_of_three_models():
    p, psi, drift = (9.3967, 7.8112), math.radians(-26.13), (-0.27, -0.038)
    each = [los_path_clearance(p, psi, 1.5, (-40.0, 0.0), 1.2, drift, 5.0,
                               model=TURN_MODEL.scaled(k), radius_band=0.0)
            for k in (1.0 - RADIUS_BAND, 1.0, 1.0 + RADIUS_BAND)]
    assert los_path_clearance(p, psi, 1.5, (-40.0, 0.0), 1.2, drift, 5.0) == min(each)
    # a start whose nominal LOS path cleared D by 1.2 m and whose run kept 0.09 m
    assert each[1] > 1.0 > min(each)
