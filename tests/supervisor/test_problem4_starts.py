"""Problem 4's start zones by the turning circle (issue 12 item 5, docs/maneuvers.md).

The counterexample of issue 12 and a handful of starts that failed the start-zone search
(``tests/supervisor/problem4_search.toml``) before the redesign: each now docks, never touches
the ROV, and enters D only in the modes allowed there.
"""

import math

import pytest

from hybridverify.check.run import load_problem
from problem4_replays import replay

#: (x, y, heading_deg, vcy): the issue's counterexample, then starts from the search
#: (seed 12) that collided or entered D before the redesign, with what they did then.
STARTS = [
    (3.4916, -8.3836, math.degrees(1.1626877331303145), 0.0),   # approach, D entered by 4.1 m
    (18.5684, 19.0016, -17.9036, -0.16),     # approach, collided
    (19.5703, 10.5979, -41.6239, 0.06),      # approach, collided
    (25.4621, -9.6689, 57.5354, -0.10),      # approach, D entered by 3.1 m
    (-1.6813, 7.0586, -87.2148, -0.19),      # approach, D entered by 0.7 m
    (1.7513, 5.2991, -171.5027, -0.07),      # approach, D entered by 0.03 m
]


@pytest.fixture(scope="module")
def problem4():
    return load_problem("problem4")


def _run(problem4, x, y, heading_deg, vcy):
    return replay(problem4, (x, y, 0.0), math.radians(heading_deg), (0.0, vcy, 0.0))


def test_the_issue_counterexample_docks_without_entering_d(problem4):
    x, y, h, vcy = STARTS[0]
    result = _run(problem4, x, y, h, vcy)
    assert result.outcome == "docked"
    props = result.properties
    assert props["outside_safety_zone"].status == "holds"
    assert props["no_collision"].status == "holds"
    # classified by its path: not a line-of-sight start, although its segment clears D
    assert result.jumps[0]["edge"] != "start_in_los_zone"
    assert result.min_dist_rov_before_final_approach > 5.0


@pytest.mark.parametrize("start", STARTS[1:], ids=lambda s: f"{s[0]:.1f},{s[1]:.1f}")
def test_starts_that_failed_the_search_now_keep_clear(problem4, start):
    result = _run(problem4, *start)
    assert result.outcome == "docked"
    for name in ("no_collision", "outside_safety_zone", "roundabout_keeps_clear"):
        assert result.properties[name].status == "holds", name


def test_the_path_prediction_is_computed_only_where_a_guard_reads_it(problem4):
    from hybridverify.automata.system import INITIAL_PSEUDO_MODE
    from hybridverify.sim.docking_system import DockingSystem
    system = DockingSystem(problem4)
    reads = {mode: names for mode, names in system._path_reads.items() if names}
    paths = {"roundabout_path_clearance", "los_path_clearance"}
    assert reads == {INITIAL_PSEUDO_MODE.name: paths,
                     "move_away": paths,
                     "roundabout": {"los_path_clearance"}}
    assert system._path_reads_everywhere == frozenset()
