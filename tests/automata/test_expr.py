"""The guard-expression language: parser, rejection of non-language text, evaluation, types,
robustness."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

import hybridverify.automata as automata_pkg
from hybridverify.automata.expr import (
    BOOL_ROBUSTNESS, Binary, BoolOp, Compare, EvaluationError, Name, Num, Unary, check_type,
    compile_robustness, compile_scalar, compile_vector, evaluate, free_names, infer_type,
    numbers_in, parse, robustness,
)
from hybridverify.errors import InputError


# ------------------------------------------------------------------------------------ parse

def test_precedence_and_associativity():
    assert evaluate(parse("1 + 2 * 3"), {}) == 7
    assert evaluate(parse("(1 + 2) * 3"), {}) == 9
    assert evaluate(parse("-2 ** 2"), {}) == -4          # unary minus binds looser than **
    assert evaluate(parse("2 ** 3 ** 2"), {}) == 512     # ** is right-associative
    assert evaluate(parse("2 ** -1"), {}) == 0.5
    assert evaluate(parse("10 - 4 - 3"), {}) == 3        # - is left-associative
    assert evaluate(parse("12 / 3 / 2"), {}) == 2
    assert evaluate(parse("not 1 < 2"), {}) is False     # not binds looser than comparisons
    assert evaluate(parse("true or false and false"), {}) is True   # and binds tighter


def test_ast_shapes():
    n = parse("a + b * c")
    assert isinstance(n, Binary) and n.op == "+" and isinstance(n.right, Binary)
    n = parse("not x and y")
    assert isinstance(n, BoolOp) and isinstance(n.operands[0], Unary)
    n = parse("0 < x <= 5")
    assert isinstance(n, Compare) and n.ops == ("<", "<=")
    assert parse("x") == Name("x")
    assert parse("1.5e-3") == Num(1.5e-3)


@pytest.mark.parametrize("text", [
    "-2 ** 2 + abs(x) * (y - 1) / 3 < norm(x, y) and not z or 0 < x <= 5",
    "(a - (b - c)) * -(d + 1) ** 2",
    "a / (b * c) >= max(a, b, c) - min(1, 2)",
    "not (a and b) or (c or d) and e",
    "atan2(y, x) != 0 and sqrt(x ** 2) == abs(x)",
])
def test_to_text_round_trips(text):
    node = parse(text)
    assert parse(node.to_text()) == node


def test_chained_comparison():
    n = parse("0 < x < 5")
    assert evaluate(n, {"x": 3.0}) is True
    assert evaluate(n, {"x": 5.0}) is False
    assert evaluate(n, {"x": -1.0}) is False


def test_functions():
    env = {"x": 3.0, "y": 4.0}
    assert evaluate(parse("norm(x, y)"), env) == 5.0
    assert evaluate(parse("norm(x, y, 12)"), env) == 13.0
    assert evaluate(parse("min(x, y, 1)"), env) == 1.0
    assert evaluate(parse("max(x)"), env) == 3.0
    assert evaluate(parse("abs(-x)"), env) == 3.0
    assert evaluate(parse("atan2(y, x)"), env) == pytest.approx(math.atan2(4, 3))
    assert evaluate(parse("sin(0) + cos(0)"), env) == 1.0
    assert evaluate(parse("sqrt(16)"), env) == 4.0


def test_free_names_and_numbers():
    n = parse("dist_rov < 5 and not in_safety_zone or norm(x_rel, y_rel) > 2.5")
    assert free_names(n) == {"dist_rov", "in_safety_zone", "x_rel", "y_rel"}
    assert set(numbers_in(n)) == {5.0, 2.5}


@pytest.mark.parametrize("text, col, fragment", [
    ("__import__('os').system('true')", 12, "strings are not allowed"),
    ("__import__", 1, "names starting with `__`"),
    ("os.system", 3, "attribute access"),
    ("x.real > 0", 2, "attribute access"),
    ("x[0] > 1", 2, "subscripts"),
    ("[1, 2]", 1, "unexpected `[`"),
    ("lambda: 1", 1, "`lambda` is not part of the expression language"),
    ("x if y else z", 3, "`if` is not part of the expression language"),
    ("'a' == 'a'", 1, "strings are not allowed"),
    ('"a"', 1, "strings are not allowed"),
    ("open(1)", 1, "unknown function `open`"),
    ("eval(1)", 1, "unknown function `eval`"),
    ("x = 1", 3, "`=` is not an operator"),
    ("a && b", 3, "`&` is not an operator"),
    ("a || b", 3, "`|` is not an operator"),
    ("!a", 1, "`!` is not an operator"),
    ("x ^ 2", 3, "`^`"),
    ("x; y", 2, "not a statement"),
    ("{1: 2}", 1, "braces"),
    ("1 +", 4, "unexpected end"),
    ("(1 + 2", 7, "expected `)`"),
    ("2 x", 3, "unexpected name `x`"),
    ("sqrt(1, 2)", 1, "takes 1 argument"),
    ("atan2(1)", 1, "takes 2 arguments"),
    ("min()", 1, "at least 1 argument"),
    ("(1, 2)", 3, "tuples"),
    ("x(1)", 1, "unknown function `x`"),
    ("(x)(1)", 4, "can be called"),
    ("True", 1, "write `true`"),
    ("always x > 0", 1, "allowed only in properties"),
    ("1e999 > x", 1, "out of range"),
    ("x @ y", 3, "`@`"),
])
def test_rejects_text_outside_the_language(text, col, fragment):
    with pytest.raises(InputError) as err:
        parse(text, file="f.toml", location="[[edge]] #1 key `guard`, line 3")
    e = err.value
    assert fragment in e.message + " " + (e.hint or "")
    assert f"column {col}" in e.location
    assert e.location.startswith("[[edge]] #1 key `guard`, line 3")
    assert e.file == "f.toml"


def test_empty_and_non_text():
    with pytest.raises(InputError, match="empty"):
        parse("   ")
    with pytest.raises(InputError, match="must be text"):
        parse(3)  # type: ignore[arg-type]


def test_the_package_never_calls_eval_exec_or_compile():
    """No builtin eval/exec/compile/__import__/literal_eval anywhere in hybridverify.automata."""
    forbidden = {"eval", "exec", "compile", "__import__", "literal_eval"}
    root = Path(automata_pkg.__file__).parent
    for path in root.rglob("*.py"):
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call):
                f = node.func
                if isinstance(f, ast.Name):
                    assert f.id not in forbidden, f"{path.name}:{node.lineno} calls {f.id}"
                if isinstance(f, ast.Attribute):  # re.compile is fine; ast.literal_eval is not
                    assert f.attr != "literal_eval", f"{path.name}:{node.lineno}"


# -------------------------------------------------------------------------------- evaluate

def test_scalar_and_vector_agree_on_random_inputs():
    rng = np.random.default_rng(1)
    exprs = ["x * y - z / 2 + abs(x) ** 2", "norm(x, y, z) + atan2(y, x) - max(x, y) * min(y, z)",
             "sin(x) * cos(y) + sqrt(abs(z))"]
    conds = ["x < y and (z > 0 or not flag)", "0 < x <= y != z", "flag == (x > 0)"]
    xs, ys, zs = rng.normal(size=(3, 200))
    flags = rng.random(200) < 0.5
    vec_env = {"x": xs, "y": ys, "z": zs, "flag": flags}
    for text in exprs + conds:
        node = parse(text)
        f = compile_scalar(node)
        vec = np.asarray(compile_vector(node)(vec_env))
        for i in range(200):
            env = {"x": float(xs[i]), "y": float(ys[i]), "z": float(zs[i]), "flag": bool(flags[i])}
            s = f(env)
            if isinstance(s, bool):
                assert bool(vec[i]) == s, text
            else:
                assert vec[i] == pytest.approx(s, rel=1e-12, abs=1e-12), text


def test_evaluation_errors_are_reported_not_crashes():
    with pytest.raises(EvaluationError, match="division by zero"):
        evaluate(parse("1 / x"), {"x": 0.0})
    with pytest.raises(EvaluationError, match="division by zero"):
        evaluate(parse("1 / x"), {"x": np.float64(0.0)})
    with pytest.raises(EvaluationError, match="no value for `y`"):
        evaluate(parse("x + y"), {"x": 1.0})
    with pytest.raises(EvaluationError):
        evaluate(parse("sqrt(x)"), {"x": -1.0})
    with pytest.raises(EvaluationError):
        evaluate(parse("x ** 0.5"), {"x": -8.0})
    with pytest.raises(EvaluationError, match="division by zero"):
        compile_vector(parse("1 / x"))({"x": np.array([1.0, 0.0])})
    with pytest.raises(EvaluationError):
        compile_vector(parse("sqrt(x)"))({"x": np.array([1.0, -1.0])})


def test_evaluate_returns_python_types():
    assert type(evaluate(parse("x > 0"), {"x": np.float64(1.0)})) is bool
    assert type(evaluate(parse("x + 1"), {"x": np.float64(1.0)})) is float


# ----------------------------------------------------------------------------------- types

def test_type_inference_and_errors():
    types = {"x": "number", "flag": "boolean"}
    assert infer_type(parse("x + 1 > 0 and flag"), types) == "boolean"
    assert infer_type(parse("x * 2"), types) == "number"
    assert infer_type(parse("unknown + 1"), types) == "number"
    with pytest.raises(ValueError, match="needs numbers"):
        infer_type(parse("flag + 1"), types)
    with pytest.raises(ValueError, match="needs conditions"):
        infer_type(parse("x and flag"), types)
    with pytest.raises(ValueError, match="compares a number with a boolean"):
        infer_type(parse("x == flag"), types)
    with pytest.raises(ValueError, match="needs numbers"):
        infer_type(parse("sqrt(flag)"), types)


def test_check_type_expected_kind():
    types = {"h": "number"}
    with pytest.raises(InputError, match="must be a condition") as err:
        check_type(parse("h + 1"), "boolean", types, text="h + 1", file="a.toml", location="L")
    assert err.value.hint and "h + 1 > 0" in err.value.hint
    with pytest.raises(InputError, match="must be a number"):
        check_type(parse("h > 1"), "number", types)
    with pytest.raises(InputError, match="column 6"):
        check_type(parse("h + (h > 1)"), "number", types)


# ------------------------------------------------------------------------------ robustness

def test_robustness_of_comparisons_and_connectives():
    env = {"a": 1.0, "b": 4.0, "c": -2.0}
    assert robustness(parse("a < b"), env) == 3.0
    assert robustness(parse("a <= b"), env) == 3.0
    assert robustness(parse("a > b"), env) == -3.0
    assert robustness(parse("b >= a"), env) == 3.0
    assert robustness(parse("a == b"), env) == -3.0
    assert robustness(parse("a != b"), env) == 3.0
    assert robustness(parse("a < b and c > 0"), env) == -2.0     # min
    assert robustness(parse("a < b or c > 0"), env) == 3.0       # max
    assert robustness(parse("not a < b"), env) == -3.0           # negation
    assert robustness(parse("c < a < b"), env) == 3.0            # chain: min(3, 3)
    assert robustness(parse("0 < a < 1.5"), env) == pytest.approx(0.5)


def test_robustness_sign_agrees_with_truth():
    rng = np.random.default_rng(3)
    node = parse("(x < y and z > -0.5) or not (x + z > 1)")
    f = compile_scalar(node)
    for _ in range(300):
        env = dict(zip("xyz", rng.normal(size=3).tolist()))
        r = robustness(node, env)
        assert (r > 0) == f(env) or r == 0


def test_boolean_robustness_is_plus_minus_one_without_alias():
    assert robustness(parse("flag"), {"flag": True}) == BOOL_ROBUSTNESS
    assert robustness(parse("flag"), {"flag": False}) == -BOOL_ROBUSTNESS
    assert robustness(parse("true"), {}) == 1.0
    assert robustness(parse("not false"), {}) == 1.0
    assert robustness(parse("flag == true"), {"flag": False}) == -1.0


def test_boolean_robustness_from_alias_companion():
    aliases = {"in_safety_zone": parse("5.0 - dist_rov")}
    node = parse("not in_safety_zone")
    assert robustness(node, {"in_safety_zone": False, "dist_rov": 7.5}, aliases) == 2.5
    assert robustness(node, {"in_safety_zone": True, "dist_rov": 3.0}, aliases) == -2.0
    # an inconsistent companion is clipped to the side the boolean is on
    assert robustness(node, {"in_safety_zone": True, "dist_rov": 6.0}, aliases) == 0.0
    vec = compile_robustness(node, aliases)({"in_safety_zone": np.array([False, True]),
                                             "dist_rov": np.array([9.0, 1.0])})
    assert vec.tolist() == [4.0, -4.0]


def test_robustness_rejects_numbers_in_condition_position():
    with pytest.raises(EvaluationError):
        robustness(parse("x"), {"x": 1.0})
