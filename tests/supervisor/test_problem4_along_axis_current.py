"""Problem 4 under a current along the dock axis, towards the ROV (issue 12 item 5;
docs/maneuvers.md, "Start zones").

The envelope search found a start 10 m ahead of the bow, heading -35 deg, in a 0.26 m/s current
against the ROV's surge: the water drifts past the ROV at 0.55 m/s.  Before the fix the start
was boxed in, moved away, and the roundabout's first turn went the long way (210 deg to
starboard, away from the ROV astern), which carried it across the symmetry axis; the way round
chosen before the turn (to port) then sent it back across the ROV's bow, and the drift carried
it into the hull at 23.9 s.  The full-rudder circle that cleared the turn said nothing about
that.  Now the way round follows the side the LAUV is on during the first turn, and the
supervisor judges the roundabout by its whole predicted path (``roundabout_path_clearance``).
"""

import math

import numpy as np
import pytest

from hybridverify.check.run import load_problem
from hybridverify.control.roundabout import RoundaboutParams
from hybridverify.control.roundabout_path import roundabout_path_clearance
from hybridverify.control.start_zones import PORT, STARBOARD, turning_circle_clearance
from problem4_replays import replay, assert_docks_with_every_claim

#: start (m), heading (rad), earth current (m/s): the replays found by the envelope search
REPLAYS = {
    "issue-closing-note": ((10.2958, 0.47, 0.0), -0.6065403123115735, (-0.25036, 0.06616, 0.0)),
}

#: the roundabout of problem 4 (its [[mode]] params)
ROUNDABOUT = RoundaboutParams(surge=1.5, surge_frame="water", clear_turns=True)


@pytest.fixture(scope="module")
def problem4():
    return load_problem("problem4")


_run = replay


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_an_along_axis_drift_docks_clear_of_d(problem4, name):
    result = _run(problem4, *REPLAYS[name])
    assert_docks_with_every_claim(result)
    # D (5 m) kept before the final approach with room to spare, not just at the samples
    assert result.min_dist_rov_before_final_approach > 6.0
    assert result.properties["no_collision"].margin > 0.2


def test_the_first_long_turn_no_longer_sends_the_roundabout_across_the_bow(problem4):
    """The fix in the maneuver alone: from where the old run entered the roundabout (after
    moving away), the 6-DOF roundabout now goes round on the side the turn took it to."""
    result = _run(problem4, (15.0204, -0.8836, 0.0), math.radians(-4.55), (-0.25036, 0.06616, 0.0))
    assert result.outcome == "docked"
    rel = result.series["rel"]
    modes = result.series["modes"]
    circling = np.array([m == "roundabout" for m in modes])
    assert circling.any()
    assert np.hypot(rel[circling, 0], rel[circling, 1]).min() > 6.0
    # round the starboard side, where the long first turn took it
    assert rel[circling, 1].max() > 6.0 and rel[circling, 1].min() > -2.0


def test_the_predicted_roundabout_path_matches_the_6dof_run(problem4):
    """The prediction from the roundabout's entry against the run: its clearance to D is the
    run's smallest distance to the ROV in the roundabout less R, within 0.5 m."""
    start, heading, current = (15.0204, -0.8836, 0.0), math.radians(-4.55), (-0.25036, 0.06616, 0.0)
    result = _run(problem4, start, heading, current)
    rel = result.series["rel"]
    circling = np.array([m == "roundabout" for m in result.series["modes"]])
    run = float(np.hypot(rel[circling, 0], rel[circling, 1]).min()) - 5.0
    drift = (current[0] - 0.3, current[1])   # the water past the ROV (heading 0, 0.3 m/s)
    predicted = roundabout_path_clearance(start[:2], heading, 1.5, (-40.0, 0.0), drift,
                                          ROUNDABOUT, los_speed=1.2, radius_band=0.0)
    assert abs(predicted - run) < 0.5
    # over the radius band (what the supervisor reads) it is no larger
    assert roundabout_path_clearance(start[:2], heading, 1.5, (-40.0, 0.0), drift, ROUNDABOUT,
                                     los_speed=1.2) <= predicted


def test_the_prediction_follows_the_roundabout_not_the_first_circle(problem4):
    """12 m ahead of the bow, heading away, 0.3 m/s against the ROV (0.6 m/s of drift): both
    full-rudder circles are carried into D, but the roundabout does not fly a full circle;
    its predicted path clears D, and the 6-DOF run agrees within 0.3 m (the nominal model)."""
    start, current = (12.0, 0.5, 0.0), (-0.3, 0.0, 0.0)
    drift = (current[0] - 0.3, current[1])
    for side in (PORT, STARBOARD):
        assert turning_circle_clearance(start[:2], 0.0, 1.5, side, 5.0, drift=drift) < 0.0
    predicted = roundabout_path_clearance(start[:2], 0.0, 1.5, (-40.0, 0.0), drift, ROUNDABOUT,
                                          los_speed=1.2, radius_band=0.0)
    assert predicted > 2.0
    assert roundabout_path_clearance(start[:2], 0.0, 1.5, (-40.0, 0.0), drift, ROUNDABOUT,
                                     los_speed=1.2) > 1.0   # problem 4's turn_margin
    result = _run(problem4, start, 0.0, current)
    assert result.jumps[0]["edge"] == "start_in_avoidance_zone"
    assert result.outcome == "docked"
    rel = result.series["rel"]
    circling = np.array([m == "roundabout" for m in result.series["modes"]])
    run = float(np.hypot(rel[circling, 0], rel[circling, 1]).min()) - 5.0
    assert abs(predicted - run) < 0.3


def test_a_path_that_never_gets_round_never_passes_a_margin():
    """A drift faster than the LAUV can fly: the roundabout never gets behind the ROV, and
    the prediction is negative (the supervisor would not start it)."""
    value = roundabout_path_clearance((20.0, 0.0), math.pi, 1.5, (-40.0, 0.0), (3.0, 0.0),
                                      ROUNDABOUT, los_speed=1.2, horizon=60.0)
    assert value < 0.0
