"""Flat chains (`a + b - c ...`, `a * b / c ...`) of any length: one Series node, every pass.

A chain of left-associative operators of one precedence level is not nesting (it was accepted
before the nesting bound, and must stay so): it parses into one flat
:class:`~hybridverify.automata.expr.Series`, means the nested form ``((a + b) - c)``, prints as
it did, and no pass recurses along it.  The passes run under a lowered recursion limit, so a
pass that recursed once per operand would fail.  Evaluation errors are input errors naming
where the expression was written and the time.
"""

from __future__ import annotations

import operator
import sys
from functools import reduce
from pathlib import Path

import numpy as np
import pytest

from hybridverify.automata import loads, simulate_ode_automaton
from hybridverify.automata.expr import (
    MAX_DEPTH, Binary, EvaluationError, Series, check_type, compile_robustness, compile_scalar,
    compile_vector, depth_of, evaluate, free_names, parse, robustness,
)
from hybridverify.errors import InputError

#: Frames a pass may use on a flat chain: a few, whatever its length (no recursion per term).
PASS_FRAMES = 60
PY = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": operator.truediv}
THERMOSTAT = (Path(__file__).resolve().parents[2]
              / "hybridverify/data/examples/thermostat.toml").read_text()


class LowStack:
    """Recursion limit = the current depth + ``frames``."""

    def __init__(self, frames: int) -> None:
        self.frames = frames

    def __enter__(self) -> None:
        self.saved = sys.getrecursionlimit()
        depth, frame = 0, sys._getframe()
        while frame is not None:
            depth, frame = depth + 1, frame.f_back
        sys.setrecursionlimit(depth + self.frames)

    def __exit__(self, *exc: object) -> None:
        sys.setrecursionlimit(self.saved)


def _ops(kind: str, n: int) -> list[str]:
    # n - 1 operators: one kind, or + and - mixed (a + b - c + ...)
    return ["+-"[i % 2] for i in range(n - 1)] if kind == "mixed" else [kind] * (n - 1)


#: Values of v0..v6: powers of two whose product is 1, so that long products stay finite.
V = (2.0, 0.5, 4.0, 0.25, 8.0, 0.125, 1.0)


def _values(n: int) -> list[float]:
    return [V[i % 7] for i in range(n)]


def _chain(ops: list[str], n: int) -> str:
    names = [f"v{i % 7}" for i in range(n)]
    return names[0] + "".join(f" {op} {name}" for op, name in zip(ops, names[1:]))


ENV = {f"v{i}": v for i, v in enumerate(V)}


@pytest.mark.parametrize("n", [250, 1000, 5000])
@pytest.mark.parametrize("kind", ["+", "-", "*", "/", "mixed"])
def test_a_flat_chain_runs_every_pass(kind, n):
    ops = _ops(kind, n)
    chain = _chain(ops, n)
    text = f"T >= T_high + ({chain})"
    expected = reduce(lambda acc, step: PY[step[0]](acc, step[1]),
                      zip(ops, _values(n)[1:]), _values(n)[0])   # left to right
    env = {**ENV, "T": 25.0, "T_high": 21.0}
    threshold = 21.0 + expected
    with LowStack(PASS_FRAMES):
        node = parse(text, file="f.toml", location="[[edge]] #1 key `guard`, line 3")
        assert depth_of(node)[0] <= 6
        assert check_type(node, "boolean", {"T": "number", "T_high": "number",
                                            **{k: "number" for k in ENV}}) == "boolean"
        assert free_names(node) == {"T", "T_high", *ENV}
        printed = node.to_text()
        # printed as the nested Binary form was (no parentheses around a product)
        assert printed == (f"T >= T_high + {chain}" if kind in "*/" else text)
        assert parse(printed) == node
        assert evaluate(node, env) == (25.0 >= threshold)
        assert compile_scalar(node)(env) == (25.0 >= threshold)
        vec = compile_vector(node)({**ENV, "T": np.array([25.0, threshold + 1]),
                                    "T_high": 21.0})
        assert list(vec) == [25.0 >= threshold, True]
        assert robustness(node, env) == pytest.approx(25.0 - threshold, rel=1e-12, abs=1e-9)
        compile_robustness(node)({**ENV, "T": np.ones(3), "T_high": 21.0})
        sum_node = parse(chain)
        assert isinstance(sum_node, Series) and len(sum_node.operands) == n
        assert compile_scalar(sum_node)(ENV) == expected    # exactly, same operation order
        hash(node), repr(node)                          # generic dataclass passes too


def test_the_flat_chain_equals_the_nested_form():
    # Within the nesting limit the parenthesised left-nested form is a tree of Binary nodes;
    # the flat form has the same value, robustness and printed text.
    n = MAX_DEPTH // 2
    ops = _ops("mixed", n)
    names = [f"v{i % 7}" for i in range(n)]
    nested = "(" * (n - 1) + names[0] + "".join(f" {o} {m})" for o, m in zip(ops, names[1:]))
    flat, tree = parse(_chain(ops, n) + " < T"), parse(nested + " < T")
    assert isinstance(tree.operands[0], Binary) and isinstance(flat.operands[0], Series)
    assert tree.to_text() == flat.to_text()
    for env in ({**ENV, "T": 0.0}, {**ENV, "T": 1e3}):
        assert evaluate(flat, env) == evaluate(tree, env)
        assert robustness(flat, env) == robustness(tree, env)


def test_shapes_and_precedence_inside_chains():
    assert isinstance(parse("a + b"), Binary)           # one operator: Binary, as before
    node = parse("a * b + c / d - e * f * g")
    assert isinstance(node, Series) and node.ops == ("+", "-")
    assert [type(o).__name__ for o in node.operands] == ["Binary", "Binary", "Series"]
    assert node.to_text() == "a * b + c / d - e * f * g"
    assert evaluate(parse("10 - 4 - 3 - 2"), {}) == 1
    assert evaluate(parse("64 / 4 / 2 / 2"), {}) == 4
    assert evaluate(parse("2 * 3 ** 2 * 2"), {}) == 36
    assert evaluate(parse("1 - -1 - -1"), {}) == 3
    assert parse("a - (b - c) - d").to_text() == "a - (b - c) - d"
    assert evaluate(parse("10 - (4 - 3) - 2"), {}) == 7


def test_a_type_error_in_a_chain_names_the_operator_and_column():
    with pytest.raises(InputError) as err:
        check_type(parse("1 + 2 - true"), "number", {})
    assert "`-` needs numbers, but `true` is a condition" in err.value.message
    assert err.value.location == "column 9"


@pytest.mark.parametrize("text, hint, no", [
    ("- " * 300 + "x > 0", "prefix operators", "parenthes"),
    ("not " * 300 + "x > 0", "prefix operators", "parenthes"),
    (" ** ".join(["x"] * 300) + " > 0", "`**`", "parenthes"),
    ("(" * 300 + "x" + ")" * 300 + " > 0", "parentheses", "prefix"),
    ("abs(" * 300 + "x" + ")" * 300 + " > 0", "parentheses", "prefix"),
])
def test_the_depth_hint_fits_what_nests(text, hint, no):
    with pytest.raises(InputError, match="nested deeper") as err:
        parse(text)
    assert hint in err.value.hint and no not in err.value.hint
    assert err.value.hint.startswith("split it")


def test_long_chains_in_an_automaton_simulate_as_the_short_form():
    zeros = " + 0" * 2000 + " - 0" * 2000
    long = (THERMOSTAT.replace('"K * (T_heater - T)"', f'"K * (T_heater - T){zeros}"')
            .replace('guard = "T >= T_high"\nreset', f'guard = "T >= T_high{zeros}"\nreset'))
    assert long.count(zeros) == 2
    short = simulate_ode_automaton(loads(THERMOSTAT), "start_in_band", sample_time=0.05)
    trace = simulate_ode_automaton(loads(long), "start_in_band", sample_time=0.05)
    assert np.array_equal(trace.times, short.times)
    assert np.array_equal(trace.states, short.states)
    assert list(trace.mode_index) == list(short.mode_index)


def test_an_evaluation_error_names_the_place_and_the_time():
    node = parse("x / (y - 1)", file="m.toml", location="[[mode]] #1 (a) key `ode.x`, line 7")
    with pytest.raises(EvaluationError) as err:
        compile_scalar(node)({"x": 1.0, "y": 1.0, "t": 2.5})
    e = err.value
    assert isinstance(e, InputError) and isinstance(e, ValueError)
    assert (e.file, e.location) == ("m.toml", "[[mode]] #1 (a) key `ode.x`, line 7")
    assert e.message == "cannot evaluate `x / (y - 1)` at t = 2.5 s: division by zero"
    assert e.hint and "defined in every state" in e.hint
    with pytest.raises(EvaluationError, match="math domain error"):
        compile_scalar(parse("sqrt(-1 - T)", file="m.toml"))({"T": 1.0})
    with pytest.raises(EvaluationError, match="at t = 0 s: math range error"):
        compile_scalar(parse("10 ** (T * 100)", file="m.toml"))({"T": 20.0, "t": 0.0})


def test_without_a_source_the_message_is_as_before():
    e = pytest.raises(EvaluationError, compile_scalar(parse("x / 0")), {"x": 1.0}).value
    assert str(e) == "cannot evaluate `x / 0`: division by zero"
    e = pytest.raises(EvaluationError, compile_vector(parse("x / 0")), {"x": np.ones(2),
                                                                         "t": np.ones(2)}).value
    assert str(e) == "cannot evaluate `x / 0`: division by zero"
