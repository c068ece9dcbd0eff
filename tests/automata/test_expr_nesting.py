"""Deep nesting: refused beyond MAX_DEPTH with a located InputError, fully usable up to it.

The parser bounds nesting (parentheses, prefix operators, operands of operators; a flat chain
``a - b - c ...`` is not nesting, tests/automata/test_expr_chains.py) so that no pass
recursing over an accepted tree (type checking, printing, compiling, the closures themselves,
the property evaluator) can exhaust the Python stack.  The accepted-at-the-limit tests run every pass under a recursion limit lowered by the
frames the callers of a real run may already use, so they fail if a pass gets deeper.
(Structural equality of two deep trees, a dataclass ``__eq__`` that only tests use, is not
one of the passes: the round trips compare the printed text.)
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from hybridverify.automata import evaluate_property, load_automaton, simulate_ode_automaton
from hybridverify.automata.expr import (
    MAX_DEPTH, check_type, compile_robustness, compile_scalar, compile_vector, depth_of,
    evaluate, parse, robustness,
)
from hybridverify.automata.properties import check_formula, parse_formula
from hybridverify.errors import InputError

N = MAX_DEPTH
#: Frames left to the callers of an expression pass (CLI, pipeline, campaign worker, pytest).
CALLER_FRAMES = 300


#: Conditions over x nested k levels deep, one per kind of nesting, and the largest k accepted
#: (MAX_DEPTH counts the levels of the tree and the parentheses around them).
NESTINGS = {
    "parentheses": (lambda k: "(" * k + "x" + ")" * k + " > 0", N - 1),
    "not": (lambda k: "not " * k + "x > 0", N - 2),
    "unary minus": (lambda k: "- " * k + "x < 0", N - 2),
    "unary plus": (lambda k: "+ " * k + "x < 0", N - 2),
    "right operands in parentheses": (lambda k: "x - (" * k + "x" + ")" * k + " < 0", N // 2 - 1),
    "power": (lambda k: " ** ".join(["x"] * k) + " > 0", N - 1),
    "calls": (lambda k: "abs(" * k + "x" + ")" * k + " > 0", N - 2),
    "and in parentheses": (lambda k: "(x > 0 and " * k + "x > 0" + ")" * k, N // 2 - 1),
}


class LowStack:
    """Lower the recursion limit to the current depth + what the passes may use."""

    def __init__(self, frames: int) -> None:
        self.frames = frames

    def __enter__(self) -> None:
        self.saved = sys.getrecursionlimit()
        depth = 0
        frame = sys._getframe()
        while frame is not None:
            depth, frame = depth + 1, frame.f_back
        sys.setrecursionlimit(depth + self.frames)

    def __exit__(self, *exc: object) -> None:
        sys.setrecursionlimit(self.saved)


@pytest.mark.parametrize("kind", sorted(NESTINGS))
def test_every_pass_runs_at_the_limit(kind):
    make, limit = NESTINGS[kind]
    with pytest.raises(InputError, match="nested deeper"):
        parse(make(limit + 1))
    with LowStack(sys.getrecursionlimit() - CALLER_FRAMES):
        node = parse(make(limit))
        assert depth_of(node)[0] <= N
        assert check_type(node, "boolean", {"x": "number"}) == "boolean"
        text = node.to_text()
        assert parse(text).to_text() == text
        expected = evaluate(node, {"x": 1.0})
        assert compile_scalar(node)({"x": 1.0}) == expected
        assert bool(compile_vector(node)({"x": np.ones(3)})[0]) == expected
        assert (robustness(node, {"x": 1.0}) > 0) == expected
        compile_robustness(node)({"x": np.ones(3)})


@pytest.mark.parametrize("kind", sorted(NESTINGS))
@pytest.mark.parametrize("levels", [N + 1, 5000])
def test_deeper_than_the_limit_is_a_located_input_error(kind, levels):
    text = NESTINGS[kind][0](levels)
    with pytest.raises(InputError) as err:
        parse(text, file="f.toml", location="[[edge]] #1 key `guard`, line 3", what="guard")
    e = err.value
    assert f"nested deeper than {N} levels" in e.message
    assert e.file == "f.toml" and e.location.startswith("[[edge]] #1 key `guard`, line 3, column ")
    assert e.hint and "split it" in e.hint
    assert len(e.one_line()) < 500 and "\n" not in e.one_line()   # the text is quoted shortened


def test_the_depth_error_points_at_the_first_level_too_many():
    e = pytest.raises(InputError, parse, "(" * 5000 + "x" + ")" * 5000).value
    assert e.location == f"column {N + 1}"          # the parenthesis that opens level N + 1
    e = pytest.raises(InputError, parse, "- " * 5000 + "x").value
    assert e.location == f"column {2 * N + 1}"      # the `-` that opens level N + 1


@pytest.mark.parametrize("text", [
    "(" * 5000 + "always x > 0" + ")" * 5000,
    "always " * 5000 + "x > 0",
    "not " * 5000 + "eventually x > 0",
    "(x > 0 until " * 5000 + "x > 1" + ")" * 5000,
    "after enter(m): " + "eventually " * 5000 + "x > 0",
])
def test_deep_formulas_are_located_input_errors(text):
    with pytest.raises(InputError, match=f"nested deeper than {N} levels") as err:
        parse_formula(text, file="p.toml", location="[[property]] #1 key `formula`, line 9")
    assert err.value.location.startswith("[[property]] #1 key `formula`, line 9, column ")


@pytest.fixture(scope="module")
def thermo_trace():
    th = load_automaton("thermostat")
    return th, simulate_ode_automaton(th, "start_in_band", sample_time=0.05)


#: A thermostat property wrapped k times, and the largest k accepted.
BASE_FORMULA = "always[0, 5] (T > 10 or in_mode(heating))"
WRAPPINGS = {
    "always": (lambda k: "always " * k + f"({BASE_FORMULA})", N - 5),
    "not not": (lambda k: "not not " * k + f"({BASE_FORMULA})", N // 2 - 3),
    "parentheses": (lambda k: "(" * k + BASE_FORMULA + ")" * k, N - 4),
    "eventually (": (lambda k: "eventually[0, 1] " * k + "(" * k + BASE_FORMULA + ")" * k,
                     N // 2 - 2),
}


@pytest.mark.parametrize("kind", sorted(WRAPPINGS))
def test_formulas_at_the_limit_evaluate_on_a_trace(thermo_trace, kind):
    th, trace = thermo_trace
    make, limit = WRAPPINGS[kind]
    with pytest.raises(InputError, match="nested deeper"):
        parse_formula(make(limit + 1))
    text = make(limit)
    with LowStack(sys.getrecursionlimit() - CALLER_FRAMES):
        node = parse_formula(text)
        modes = [m.name for m in th.modes]
        check_formula(node, {"T": "number"}, events=[], modes=modes)
        assert parse_formula(node.to_text()).to_text() == node.to_text()
        result = evaluate_property(node, trace)
    plain = evaluate_property(parse_formula(BASE_FORMULA), trace)
    assert "cannot evaluate" not in result.reason
    if kind in ("not not", "parentheses"):          # the same formula, nested
        assert (result.status, result.margin) == (plain.status, plain.margin)
