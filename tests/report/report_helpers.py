"""Helpers for the report tests: a small CheckResult built by hand from a real run."""

from __future__ import annotations

from hybridverify.check.problem_result import CheckResult
from hybridverify.check.run import load_problem, run_case
from hybridverify.check.tubes import tube_for_case


def make_result(problem: str, case_index: int = 0, *, with_tube: bool = False,
                **overrides) -> CheckResult:
    """Run one case of a problem and wrap it in a CheckResult by hand."""
    automaton = load_problem(problem)
    case = automaton.cases[case_index]
    tube = tube_for_case(automaton, case) if with_tube else None
    res = run_case(automaton, case, tube=tube)
    key = str(res.case)
    fields = dict(
        problem=automaton.name, file=str(automaton.source), description=automaton.description,
        cases=[res], certificate_properties=[], certificate_path=None, certificate_summary={},
        reach={}, findings=[], hashes={"automaton": "0" * 64}, timings={"simulate": 0.5},
        command=f"hybridverify check {problem}", versions={"hybridverify": "test"},
        automaton=automaton, tubes={key: tube} if tube is not None else {})
    fields.update(overrides)
    return CheckResult(**fields)
