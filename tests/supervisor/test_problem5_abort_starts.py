"""Problem 5 takes problem 4's start zones to the abort (docs/maneuvers.md, "Start zones").

An abort is a new start from wherever the LAUV is.  Commanded 6 m from the ROV on the final leg
of case 2 (0.7 m/s cross current), every full-rudder escape turn crosses D: before the
redesign the escape began at once, entered D and broke (4.29) (`abort_leaves_zone` violated
by 0.33 m).  The abort now waits on the final leg until the LAUV is inside D, and the escape
leaves D for good.
"""

import pytest

from hybridverify.check.run import load_problem, run_case, select_cases, with_overrides
from hybridverify.check.tubes import tube_for_case


@pytest.fixture(scope="module")
def problem5():
    return load_problem("problem5")


def test_an_abort_where_every_turn_crosses_d_waits_until_inside_d(problem5):
    case = with_overrides(select_cases(problem5, 2)[0], None, [("abort_cmd", 58.0)])
    result = run_case(problem5, case, tube=tube_for_case(problem5, case))
    assert result.outcome == "aborted"
    edges = [j["edge"] for j in result.jumps]
    assert "defer_abort_final_approach" in edges and "deferred_abort" in edges
    for name in ("abort_leaves_zone", "abort_no_collision", "no_collision",
                 "outside_safety_zone"):
        assert result.properties[name].status == "holds", name
