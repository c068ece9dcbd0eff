"""check.report_data: one frozen object holds what the report shows; absences are typed."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import pytest

from hybridverify.check.report_data import Absent, ReportData, TubeOutline, report_data
from hybridverify.report.render import write_report

from report_helpers import make_result


def test_gathers_without_touching_the_result(problem1_result):
    before = copy.deepcopy(problem1_result.to_json())
    data = report_data(problem1_result)
    assert problem1_result.to_json() == before
    assert isinstance(data, ReportData)
    with pytest.raises(dataclasses.FrozenInstanceError):
        data.problem = "other"                         # type: ignore[misc]
    assert data.status == problem1_result.status == "holds"
    assert data.result_json == before
    (case,) = data.cases
    assert case.key == "1" and case.result is problem1_result.cases[0]
    assert isinstance(case.tube, Absent) and "no reach tube" in case.tube.reason
    assert isinstance(case.current, tuple) and len(case.current) == 2
    assert data.dot_source.startswith("digraph")
    assert data.vehicle_limits is not None and data.vehicle_limits.thrust_limit > 0
    assert data.dock_radius > 0
    assert data.mode_order == tuple(problem1_result.automaton.mode_names)


def test_no_automaton_is_an_explicit_absence(problem1_result):
    case = dataclasses.replace(problem1_result.cases[0], series={})
    result = dataclasses.replace(problem1_result, cases=[case], automaton=None, tubes={})
    data = report_data(result)
    assert isinstance(data.dot_source, Absent)
    assert data.mode_order == () and data.vehicle_limits is None
    assert isinstance(data.cases[0].tube, Absent) and isinstance(data.cases[0].current, Absent)


def test_a_case_the_automaton_does_not_list_has_no_current(problem1_result):
    case = dataclasses.replace(problem1_result.cases[0], case=99)
    data = report_data(dataclasses.replace(problem1_result, cases=[case]))
    assert data.cases[0].current == Absent("the automaton does not list case 99")


def test_tube_outline_of_a_reach_tube():
    result = make_result("problem4", 4, with_tube=True)
    (case,) = report_data(result).cases
    tube = result.tubes[case.key]
    assert isinstance(case.tube, TubeOutline)
    assert len(case.tube.fill) == len(tube.slices)
    assert case.tube.slice_psi == tube.spec.options.slice_psi


def test_write_report_takes_report_data(problem1_result, tmp_path):
    data = report_data(problem1_result)
    paths = write_report(data, tmp_path / "rep", ("md",))
    assert set(paths) == {"md", "json"}
    md = Path(paths["md"]).read_text(encoding="utf-8")
    assert "# Safety report: problem1" in md and "figures/case1-trajectory.png" in md
