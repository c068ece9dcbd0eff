"""Our results beside the thesis' Tables 6.2-6.6."""

from __future__ import annotations

import pytest

from hybridverify.report import thesis


def test_tables_load_from_package_data():
    rows = thesis.load_tables()
    assert len(rows) == 16          # Tables 6.2-6.6: 3 + 3 + 4 + 4 + 2 cases
    assert sum(r.docked for r in rows) == 15
    assert {r.problem for r in rows} == {1, 2, 3, 4, 5}
    assert thesis.thesis_mean_distance() == pytest.approx(0.068, abs=5e-4)
    p5c1 = thesis.thesis_case("problem5", 1)
    assert p5c1 is not None and not p5c1.docked and p5c1.distance is None


@pytest.mark.parametrize("name, number", [("problem1", 1), ("problem5", 5), (3, 3),
                                          ("thermostat", None), ("problem", None)])
def test_problem_number(name, number):
    assert thesis.problem_number(name) == number


def test_problem1_rows_have_the_thesis_numbers(problem1_result):
    rows = thesis.compare(problem1_result.cases)
    assert len(rows) == 1
    r = rows[0]
    assert r.thesis is not None and r.thesis.table == "6.2"
    assert (r.thesis.docked, r.thesis.time, r.thesis.distance) == (True, 49.34, 0.0648)
    assert (r.thesis.offset_y, r.thesis.offset_z) == (-0.026, -0.0593)
    c = problem1_result.cases[0]
    assert r.distance == c.final_distance and r.time == c.dock_time
    assert r.distance_delta == pytest.approx(c.final_distance - 0.0648)
    d = r.to_dict()
    assert d["thesis"]["distance"] == 0.0648 and d["ours"]["docked"] is True


def _case(problem, case, docked=True, distance=0.01):
    return {"problem": f"problem{problem}", "case": case, "docked": docked,
            "dock_time": 50.0 if docked else None, "final_distance": distance if docked else None,
            "offset_y": 0.0, "offset_z": distance if docked else None,
            "outcome": "docked" if docked else "aborted", "label": ""}


def test_mean_over_all_fifteen_docking_cases():
    cases = [_case(r.problem, r.case) for r in thesis.load_tables()]
    m = thesis.mean_distance(thesis.compare(cases))
    assert m["cases"] == 15 and m["complete"] and m["missed"] == []
    assert m["ours"] == pytest.approx(0.01)
    assert m["thesis"] == pytest.approx(thesis.thesis_mean_distance())
    assert m["beats_reference"] is True
    assert m["ours_all"] == pytest.approx(0.01) and m["ours_all_cases"] == 16


def test_a_missed_case_is_not_averaged_away():
    cases = [_case(r.problem, r.case, docked=not (r.problem == 3 and r.case == 2))
             for r in thesis.load_tables()]
    m = thesis.mean_distance(thesis.compare(cases))
    assert m["missed"] == ["problem3 case 2"]
    assert m["cases"] == 14 and not m["complete"]
    assert m["beats_reference"] is None and m["beats_thesis_on_these"] is None


def test_cases_not_in_the_thesis():
    rows = thesis.compare([_case(4, 5), {**_case(1, 1), "problem": "thermostat"}])
    assert [r.thesis for r in rows] == [None, None]
    m = thesis.mean_distance(rows)
    assert m["cases"] == 0 and m["ours"] is None and m["ours_all_cases"] == 2
