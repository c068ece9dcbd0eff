"""Problem 4: a start inside D beside the ROV, heading at its hull (issue 12 item 5;
docs/maneuvers.md, "Start zones").

The 300-run envelope search (seed 0), once the roundabout was fixed, found a start 4.9 m
abeam of the dock entry heading -71 deg, towards the hull.  ``move_away`` turned away from the
ROV the way ``turn_away_heading`` says (to starboard), along the ROV's side, and touched the
body at 4.6 s; the turn to port escapes it (the envelope's ``turn_clear_of_hull`` rule admits
the heading for that escape).  Now ``move_away`` makes its first turn inside D on a side whose
escape clears the hull (``hull_turns``, :func:`hybridverify.control.hull_clearance.
hull_turn_heading`).
"""

import math

import numpy as np
import pytest

from hybridverify.check.run import load_problem
from hybridverify.control.hull_clearance import (PORT, STARBOARD, escape_clearances,
                                                 escape_clearances_by_side, hull_turn_heading)
from problem4_replays import replay, assert_docks_with_every_claim

#: start (m), heading (rad), earth current (m/s): the replays found by the envelope search
REPLAYS = {
    "beside-the-entry": ((-0.2438, 4.9362, 0.0), -1.236742053292434, (0.00738, -0.01012, 0.0)),
}
BODY = (2.1, 1.6, 0.575)   # ROV body length and width, the LAUV's hull reach (m)


@pytest.fixture(scope="module")
def problem4():
    return load_problem("problem4")


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_a_start_heading_at_the_hull_turns_the_escaping_way(problem4, name):
    result = replay(problem4, *REPLAYS[name])
    assert_docks_with_every_claim(result)
    assert result.properties["no_collision"].margin > 0.2
    # the first turn went to port (the heading decreased)
    psi = np.unwrap(result.series["psi"][:40])
    assert psi[20] < psi[0] - 0.1


def test_the_hull_turn_picks_the_escaping_side():
    position, heading, current = REPLAYS["beside-the-entry"]
    drift = (current[0] - 0.3, current[1])
    clear = escape_clearances_by_side(position[:2], np.array([heading]), 1.5, drift, *BODY)
    assert clear[STARBOARD][0] < 0.0 < clear[PORT][0]
    assert escape_clearances(position[:2], np.array([heading]), 1.5, drift, *BODY)[0] == \
        pytest.approx(max(float(v[0]) for v in clear.values()))
    # asked to turn to starboard (a quarter turn ahead), it turns to port
    command, side = hull_turn_heading(heading, heading + math.pi / 2, position[:2], 1.5, drift,
                                      *BODY)
    assert side == PORT
    assert command == pytest.approx(heading - math.pi / 2)
    # a small turn is left alone
    assert hull_turn_heading(heading, heading + 0.1, position[:2], 1.5, drift, *BODY) == \
        (pytest.approx(heading + 0.1), None)


def test_a_side_that_escapes_is_kept_even_if_the_other_is_clearer():
    """Far from the ROV both sides escape: the command's own way is flown."""
    command, side = hull_turn_heading(0.0, 2.0, (-4.0, -3.0), 1.5, (-0.3, 0.0), *BODY)
    assert side == STARBOARD and command == 2.0
