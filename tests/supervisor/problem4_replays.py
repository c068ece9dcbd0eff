"""One way to replay a problem 4 envelope point in the supervisor tests.

A point is case 3 of problem4.toml with its start, heading and earth current replaced and the
ROV at 0.3 m/s, flown with its own current's tube (``check.tubes.tube_for_case``), which is
what ``hybridverify simulate problem4 --case 3 ...`` replays.
"""

from __future__ import annotations

from hybridverify.check.run import run_case, select_cases, with_overrides
from hybridverify.check.tubes import tube_for_case

#: the properties problem 4's envelope claims (its [envelope] `properties`)
CLAIMED = ("docked", "no_collision", "outside_safety_zone", "roundabout_keeps_clear")


def replay(problem4, position, heading: float, current):
    """Case 3 from ``position`` (m, earth frame), ``heading`` (rad) in ``current`` (m/s)."""
    case = with_overrides(select_cases(problem4, 3)[0], {
        "auv_position": list(position), "auv_attitude": [0.0, 0.0, heading],
        "current": list(current), "rov_surge": 0.3}, None)
    return run_case(problem4, case, tube=tube_for_case(problem4, case))


def assert_docks_with_every_claim(result) -> None:
    """Docked, and every claimed property holds."""
    assert result.outcome == "docked"
    for prop in CLAIMED:
        assert result.properties[prop].status == "holds", prop
