"""needs_tube is kept per automaton object (check/tubes.py): the same answer as computed
afresh, and another object (a what-if copy) is asked again."""

from __future__ import annotations

from dataclasses import replace

from hybridverify.check import tubes
from hybridverify.check.run import load_problem


def test_needs_tube_memo_gives_the_fresh_answer_per_object() -> None:
    tubes._NEEDS.clear()
    answers = {}
    for name in ("problem1", "problem3", "problem5"):
        a = load_problem(name)
        answers[name] = tubes._needs_tube(a)
        assert tubes.needs_tube(a) is answers[name]
        assert tubes.needs_tube(a) is answers[name]          # from the memo
        assert tubes._NEEDS[id(a)] == (a, answers[name])
    assert answers["problem5"] is True and answers["problem1"] is False
    a = load_problem("problem5")
    no_reads = replace(a, edges=(), initial_edges=a.initial_edges, properties=(),
                       metadata={})
    assert tubes.needs_tube(a) is True
    assert tubes.needs_tube(no_reads) is tubes._needs_tube(no_reads)
    assert tubes._NEEDS[id(no_reads)][0] is no_reads
