"""Problem 5 under a strong following current (issue 12 item 5; docs/maneuvers.md, "Start zones").

The envelope search found three starts, currents of about 0.6 m/s along the dock axis, where
the final leg is flown at about 0.4 m/s through the water (0.7 m/s relative to the ROV less a
following drift of about 0.3 m/s): the rudder saturates, the LAUV drifts off the axis, leaves
the reach set 2.5 m out and aborts; from there no escape turn clears the ROV (collision, or
`missed` inside D).  Every escape turn already crosses D 11.8 m out, so the supervisor now
aborts on the glide path when the propeller force shows the following drift
(`following_drift_abort_approach`), while a turn still clears D.  The abort command of these
replays comes after the run has ended, so it plays no part.
"""

import pytest

from hybridverify.check.run import load_problem, run_case, select_cases, with_overrides
from hybridverify.check.tubes import tube_for_case

REPLAYS = {   # start (m), heading (rad), earth current (m/s), abort command (s)
    "a": ((-43.486, -9.529, 0.0), 0.43967287318689957, (0.62905, 0.22121, 0.0), 98.237),
    "b": ((-45.0341, 23.7281, 0.0), 0.33944035957411717, (0.57745, -0.31304, 0.0), 232.639),
    "c": ((-38.641, -18.4924, 0.0), -0.4942423375797543, (0.59951, -0.12618, 0.0), 172.319),
    # found by the 300-run search once the first fix judged the drift from 25 m out only:
    # under 0.43 m/s of drift the turns clear D only 28 to 34 m out
    "d": ((-68.1082, -8.3646, 0.0), -0.35973330278705523, (0.73331, 0.01317, 0.0), 222.016),
}


@pytest.fixture(scope="module")
def problem5():
    return load_problem("problem5")


@pytest.mark.parametrize("name", sorted(REPLAYS))
def test_a_following_drift_aborts_while_a_turn_clears_d(problem5, name):
    position, heading, current, abort_at = REPLAYS[name]
    data = {"auv_position": list(position), "auv_attitude": [0.0, 0.0, heading],
            "current": list(current), "rov_surge": 0.3}
    case = with_overrides(select_cases(problem5, 2)[0], data, [("abort_cmd", abort_at)])
    result = run_case(problem5, case, tube=tube_for_case(problem5, case))
    assert result.outcome == "aborted"
    assert "following_drift_abort_approach" in [j["edge"] for j in result.jumps]
    for prop in ("safe_outcome", "no_collision", "outside_safety_zone", "abort_leaves_zone",
                 "abort_no_collision"):
        assert result.properties[prop].status == "holds", prop
