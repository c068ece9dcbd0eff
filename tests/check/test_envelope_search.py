"""The envelope search's judging (hybridverify/check/envelope_search.py): failed runs are never
evidence, undecided runs make `unknown`, a property expected to fail is searched for a hold,
the seed decides the runs; and the problem verdict combines the envelope (docs/check.md)."""

import dataclasses

import pytest

import hybridverify as hv
from hybridverify.check.envelope_search import (EnvelopeResult, PropertySearch, _property_result,
                                                _Search, property_expectations)
from hybridverify.check.run import load_problem, select_cases
from hybridverify.search.falsify import PropertyTarget
from hybridverify.verdicts import Evidence, Status, Verdict

H, V, U = Status.HOLDS, Status.VIOLATED, Status.UNKNOWN


def _search(rows):
    """A search whose runs are ``rows`` (no simulation): the thermostat's envelope."""
    env = load_problem("thermostat").envelope
    s = _Search("thermostat", env, executor=None, timeout=None, progress=None)
    for i, row in enumerate(rows):
        point = {"T": 18.0 + i * 0.5, "K": 0.1}
        key = str(i)
        s.rows[key] = {"phase": "sample" if i % 2 == 0 else "guided:p", "point": point, **row}
        s.order.append(key)
    return s


def _judge(rows, expected=H):
    return _property_result(_search(rows), PropertyTarget("p", expected), 0, "thermostat")


def test_no_counterexample_is_search_evidence_with_the_smallest_margin():
    p = _judge([{"outcome": "cooling", "v_p": H, "m_p": 0.4},
                {"outcome": "cooling", "v_p": H, "m_p": 0.1},
                {"outcome": "cooling", "v_p": H, "m_p": 0.7}])
    assert p.status is H and p.runs == 3 and p.guided_runs == 1 and p.violations == 0
    assert p.min_margin == pytest.approx(0.1) and p.worst_point == {"T": 18.5, "K": 0.1}
    assert p.reason.startswith("no counterexample found in 3 runs (1 optimizer-guided)")
    assert "not a proof" in p.reason and "proved" not in p.reason
    assert p.replay.startswith("hybridverify simulate thermostat --case 1 ")
    v = p.verdict
    assert isinstance(v, Verdict) and v.evidence is Evidence.SEARCH and v.to_dict()[
        "evidence"] == "search"


def test_the_worst_violation_is_the_counterexample():
    p = _judge([{"outcome": "cooling", "v_p": H, "m_p": 0.4},
                {"outcome": "cooling", "v_p": V, "m_p": -0.2},
                {"outcome": "cooling", "v_p": V, "m_p": -0.9}])
    assert p.status is V and p.violations == 2 and p.min_margin == pytest.approx(-0.9)
    assert p.worst_point == {"T": 19.0, "K": 0.1} and "counterexample found" in p.reason


def test_failed_runs_are_never_evidence_and_leave_the_property_unknown():
    p = _judge([{"outcome": "cooling", "v_p": H, "m_p": 0.4},
                {"outcome": "error", "verdict": U, "error": "ValueError: boom"},
                {"outcome": "timeout", "verdict": U, "error": "run exceeded"}])
    assert p.status is U and p.runs == 1 and p.min_margin == pytest.approx(0.4)
    assert "2 runs failed (not evidence)" in p.reason
    p = _judge([{"outcome": "crashed", "verdict": U, "error": "died"}])
    assert p.status is U and p.runs == 0 and p.worst_point is None and p.replay is None


def test_an_undecided_run_is_unknown_but_a_counterexample_still_wins():
    p = _judge([{"outcome": "cooling", "v_p": H, "m_p": 0.4},
                {"outcome": "cooling", "v_p": U, "m_p": None}])
    assert p.status is U and p.unknown_runs == 1 and "1 of 2 runs undecided" in p.reason
    p = _judge([{"outcome": "cooling", "v_p": U, "m_p": None},
                {"outcome": "cooling", "v_p": V, "m_p": -0.3}])
    assert p.status is V


def test_a_property_expected_to_fail_is_violated_where_it_holds():
    p = _judge([{"outcome": "cooling", "v_p": V, "m_p": -0.5},
                {"outcome": "cooling", "v_p": H, "m_p": 0.2}], expected=V)
    assert p.status is V and p.min_margin == pytest.approx(-0.2)
    assert p.worst_point == {"T": 18.5, "K": 0.1}
    p = _judge([{"outcome": "cooling", "v_p": V, "m_p": -0.5}], expected=V)
    assert p.status is H and p.min_margin == pytest.approx(0.5)


def test_expectations_come_from_the_base_case():
    a = load_problem("thermostat")
    assert property_expectations(a, select_cases(a, 2)[0]) == {"in_band": V,
                                                               "keeps_heating": H}
    assert property_expectations(a, select_cases(a, 1)[0]) == {"in_band": H,
                                                               "keeps_heating": H}


def _envelope_part(result):
    doc = result.to_json()["envelope"]
    return {k: v for k, v in doc.items() if k not in ("wall_seconds", "executor")}


def test_the_seed_decides_the_runs_and_the_problem_verdict_combines_them():
    a = hv.check_problem("thermostat", envelope_runs=8, seed=3, jobs=1)
    b = hv.check_problem("thermostat", envelope_runs=8, seed=3, jobs=1)
    c = hv.check_problem("thermostat", envelope_runs=8, seed=4, jobs=1)
    assert _envelope_part(a) == _envelope_part(b)
    assert [r["T"] for r in a.envelope.rows] == [r["T"] for r in b.envelope.rows]
    assert [r["T"] for r in a.envelope.rows] != [r["T"] for r in c.envelope.rows]
    assert a.envelope.seed == 3 and a.envelope.runs <= 8 and a.status is H
    # a counterexample in the envelope makes the problem violated, whatever the cases say
    bad = dataclasses.replace(a.envelope.properties["in_band"], status=V)
    planted = dataclasses.replace(
        a, envelope=dataclasses.replace(a.envelope, properties={
            **a.envelope.properties, "in_band": bad}))
    assert all(case.status is H for case in planted.cases)
    assert planted.status is V and planted.exit_code() == 1
    assert planted.exit_code(allow_unknown=True) == 1
    undecided = dataclasses.replace(bad, status=U)
    unknown = dataclasses.replace(
        a, envelope=dataclasses.replace(a.envelope, properties={"in_band": undecided}))
    assert unknown.status is U and unknown.exit_code() == 1
    assert unknown.exit_code(allow_unknown=True) == 0


def test_the_api_searches_by_default_and_case_or_envelope_false_do_not():
    assert hv.check_problem("thermostat", case=1).envelope is None
    assert hv.check_problem("thermostat", envelope=False).envelope is None
    from hybridverify.check.pipeline import check_problem
    quiet = check_problem("thermostat")                    # the pipeline's own default: off
    assert quiet.envelope is None and quiet.to_json()["envelope"] is None
    assert isinstance(hv.check_problem("thermostat", envelope_runs=2).envelope,
                      EnvelopeResult)
    assert PropertySearch.__dataclass_fields__.keys() >= {"status", "runs", "guided_runs"}


def test_the_runs_asked_for_are_the_runs_made_when_the_optimizer_converges():
    """On the thermostat's 2-D envelope differential evolution converges before 100 runs
    (it revisits points); the rest of the budget continues the Sobol' coverage."""
    result = hv.check_problem("thermostat", envelope_runs=100, seed=0, jobs=1)
    env = result.envelope
    assert env.runs == 100 and env.budget_note is None
    assert env.guided_runs < 50 < env.sample_runs   # the optimizer stopped early; the rest
                                                    # is coverage beyond its half
