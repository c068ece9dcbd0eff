"""The operator table drives every pass: each row is parsed, printed, typed and computed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridverify.automata.expr import (
    NUM, OPERATORS, Operator, check_type, compile_robustness, compile_scalar, compile_vector,
    evaluate, parse,
)
from hybridverify.automata.expr import operators as table
from hybridverify.automata.expr.nodes import Call, Compare, walk
from hybridverify.errors import InputError

#: One use of each row, the row's value on x = 2, y = 3, and the row it must parse to.
USES = {
    ("or", "connective"): ("x > 2 or y > 2", True),
    ("and", "connective"): ("x > 2 and y > 2", False),
    ("not", "prefix"): ("not x > 2.5", True),
    ("<", "chain"): ("x < y", True),
    ("<=", "chain"): ("x <= 2.5", True),
    (">", "chain"): ("x > y", False),
    (">=", "chain"): ("x >= 3", False),
    ("==", "chain"): ("x == 2", True),
    ("!=", "chain"): ("x != 2", False),
    ("+", "infix"): ("x + y", 5.0),
    ("-", "infix"): ("x - y", -1.0),
    ("*", "infix"): ("x * y", 6.0),
    ("/", "infix"): ("y / x", 1.5),
    ("-", "prefix"): ("-x", -2.0),
    ("+", "prefix"): ("+x", 2.0),
    ("**", "infix"): ("x ** y", 8.0),
    ("abs", "function"): ("abs(-y)", 3.0),
    ("min", "function"): ("min(y, x, 4)", 2.0),
    ("max", "function"): ("max(y, x, 4)", 4.0),
    ("sqrt", "function"): ("sqrt(x * 8)", 4.0),
    ("sin", "function"): ("sin(x)", math.sin(2.0)),
    ("cos", "function"): ("cos(x)", math.cos(2.0)),
    ("atan2", "function"): ("atan2(y, x)", math.atan2(3.0, 2.0)),
    ("norm", "function"): ("norm(x, y)", math.hypot(2.0, 3.0)),
}
ENV = {"x": 2.0, "y": 3.0}


def _rows_of(node):
    for n in walk(node):
        if isinstance(n, Compare):
            yield from n.rows
        elif hasattr(n, "row"):
            yield n.row


def test_every_row_has_one_use_here():
    assert {(o.symbol, o.form) for o in OPERATORS} == set(USES)


@pytest.mark.parametrize("row", OPERATORS, ids=lambda o: f"{o.form} {o.symbol}")
def test_each_row_parses_prints_types_and_computes(row):
    text, value = USES[(row.symbol, row.form)]
    node = parse(text)
    assert row in set(_rows_of(node))
    assert parse(node.to_text()) == node
    assert check_type(node, row.result if row.form != "chain" else "boolean",
                      {"x": NUM, "y": NUM}) in (row.result, "boolean")
    assert evaluate(node, ENV) == pytest.approx(value)
    vec = compile_vector(node)({k: np.full(3, v) for k, v in ENV.items()})
    assert np.allclose(np.asarray(vec, dtype=float), float(value))
    if row.robustness is not None:
        r = compile_robustness(node)(ENV)
        assert float(r) >= 0 if value else float(r) <= 0   # == and != are 0 on the boundary


def test_a_new_function_is_one_row(monkeypatch):
    tanh = Operator("tanh", table.FUNCTION_FORM, table.P_ATOM, NUM, NUM, math.tanh, np.tanh,
                    arity=(1, 1))
    with pytest.raises(InputError, match="unknown function `tanh`"):
        parse("tanh(x) < 1")
    monkeypatch.setitem(table.FUNCTION_ROWS, "tanh", tanh)
    monkeypatch.setitem(table.FUNCTIONS, "tanh", tanh.arity)
    node = parse("tanh(x) < 1")
    assert isinstance(node.operands[0], Call) and node.operands[0].row is tanh
    assert node.to_text() == "tanh(x) < 1"
    assert check_type(node, "boolean", {"x": NUM}) == "boolean"
    assert compile_scalar(node.operands[0])(ENV) == math.tanh(2.0)
    assert compile_vector(node.operands[0])({"x": np.array([0.0, 2.0])}).tolist() == \
        [0.0, math.tanh(2.0)]
    with pytest.raises(InputError, match="takes 1 argument"):
        parse("tanh(x, y)")


def test_and_or_short_circuit_in_the_scalar_backend():
    assert evaluate(parse("x > 5 and 1 / (x - 2) > 0"), ENV) is False
    assert evaluate(parse("x < 5 or 1 / (x - 2) > 0"), ENV) is True
    assert evaluate(parse("x > 5 and y > 5 and 1 / (x - 2) > 0"), ENV) is False
