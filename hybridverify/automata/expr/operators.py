"""The operator table: one row per operator of the expression language.

Every pass reads its operators from :data:`OPERATORS` and nothing else: the tokenizer (the
symbols and words to recognise), the parser (form, precedence, associativity, arity), the
printer (precedence), the type checker (operand and result kinds) and the compiler (the
float implementation, the numpy implementation and, for conditions, the robustness of signal
temporal logic; docs/automata-format.md, "Expressions" and "Properties").  Adding an operator
is one row (a new symbol is tokenized from the table too).

Forms:

- ``prefix``: ``OP x``; ``scalar``/``vector`` take the operand's value (:data:`IDENTITY`
  compiles to the operand itself); ``robustness`` takes the operand's robustness;
- ``infix``: ``x OP y``, left-associative unless ``right_operand`` says otherwise;
- ``chain``: comparisons, ``a < b <= c`` means ``a < b and b <= c``; ``robustness(a, b)``
  is the signed distance to the boundary (``b - a`` for ``<``);
- ``connective``: n-ary ``and``/``or``; ``scalar`` takes the operand *closures* and
  returns one closure, so that evaluation short-circuits (``false and 1/0`` is false, as it
  always was); ``vector`` and ``robustness`` are binary and reduced over the operands;
- ``function``: ``NAME(x, ...)`` with ``arity`` (min, max; None = any number).
"""

from __future__ import annotations

import math
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import reduce
from typing import Any

import numpy as np

from hybridverify.automata.expr.precedence import (
    P_AND, P_ATOM, P_CMP, P_NOT, P_OR, P_POW, P_SUM, P_TERM, P_UNARY,
)

__all__ = [
    "NUM", "BOOL", "ANY", "SAME", "PREFIX_FORM", "INFIX_FORM", "CHAIN_FORM", "CONNECTIVE_FORM",
    "FUNCTION_FORM", "IDENTITY", "BOOL_ROBUSTNESS", "Operator", "OPERATORS", "PREFIX", "INFIX",
    "FUNCTIONS", "FUNCTION_ROWS", "WORDS", "SYMBOLS",
]

#: Kinds of value: a number, a condition, unknown (a name without a declared kind).
NUM, BOOL, ANY = "number", "boolean", "any"
#: Operand kind of ``==`` and ``!=``: both sides of one kind, number or condition.
SAME = "same"

PREFIX_FORM, INFIX_FORM, CHAIN_FORM, CONNECTIVE_FORM, FUNCTION_FORM = (
    "prefix", "infix", "chain", "connective", "function")

#: Robustness of a boolean atom without a numeric companion: +1 when true, -1 when false.
BOOL_ROBUSTNESS = 1.0

Fn = Callable[[Mapping[str, Any]], Any]


def IDENTITY(value: Any) -> Any:  # noqa: N802 - a marker the compiler recognises
    """The value itself; an operator with this implementation compiles to its operand."""
    return value


@dataclass(frozen=True)
class Operator:
    """One operator: how it is written, parsed, typed and computed."""

    symbol: str
    form: str
    precedence: int
    operands: str                       # kind each operand must have: NUM, BOOL or SAME
    result: str                         # kind of the result: NUM or BOOL
    scalar: Callable[..., Any]          # floats and bools (a guard at one sample)
    vector: Callable[..., Any]          # numpy arrays (a whole trace)
    robustness: Callable[..., Any] | None = None   # STL robustness; None: not a condition
    arity: tuple[int, int | None] = (2, 2)
    right_operand: int | None = None    # infix: lowest precedence of the right operand

    @property
    def label(self) -> str:
        """How messages name the operator: ```+```, ``unary `-```, ```sqrt```."""
        if self.form == PREFIX_FORM and not self.symbol.isalpha():
            return f"unary `{self.symbol}`"
        return f"`{self.symbol}`"

    @property
    def right_precedence(self) -> int:
        """Lowest precedence the right operand of an infix operator may have unparenthesised."""
        return self.precedence + 1 if self.right_operand is None else self.right_operand

    @property
    def left_precedence(self) -> int:
        """Lowest precedence of the left operand: one higher for a right-associative one."""
        return self.precedence if self.right_operand is None else self.precedence + 1


# ------------------------------------------------------------------ implementations that check

def _div(a: float, b: float) -> float:
    if b == 0:
        raise ZeroDivisionError("division by zero")
    return a / b


def _vdiv(a: Any, b: Any) -> Any:
    b = np.asarray(b, dtype=float)
    if np.any(b == 0):
        raise ZeroDivisionError("division by zero")
    return np.asarray(a, dtype=float) / b


def _vpow(a: Any, b: Any) -> Any:
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if np.any((a == 0) & (b < 0)):
        raise ValueError("zero to a negative power")
    with np.errstate(invalid="ignore", over="ignore"):
        out = np.power(a, b)
    if np.any(np.isnan(out) & ~np.isnan(a) & ~np.isnan(b)):
        raise ValueError("negative number to a fractional power")
    return out


def _vsqrt(a: Any) -> Any:
    a = np.asarray(a, dtype=float)
    if np.any(a < 0):
        raise ValueError("square root of a negative number")
    return np.sqrt(a)


def _vnorm(*args: Any) -> Any:
    return np.sqrt(sum(np.square(np.asarray(x, dtype=float)) for x in args))


def _min(*args: float) -> float:
    return min(args)


def _max(*args: float) -> float:
    return max(args)


def _all_of(fs: list[Fn]) -> Fn:
    if len(fs) == 2:
        a, b = fs
        return lambda env: bool(a(env)) and bool(b(env))
    return lambda env: all(f(env) for f in fs)


def _any_of(fs: list[Fn]) -> Fn:
    if len(fs) == 2:
        a, b = fs
        return lambda env: bool(a(env)) or bool(b(env))
    return lambda env: any(f(env) for f in fs)


def _below(a: Any, b: Any) -> Any:
    return b - a


def _above(a: Any, b: Any) -> Any:
    return a - b


def _equal_rob(a: Any, b: Any) -> Any:
    return -np.abs(a - b)


def _unequal_rob(a: Any, b: Any) -> Any:
    return np.abs(a - b)


# ------------------------------------------------------------------------------------ table

_OP = Operator
#: The operators of the language (docs/automata-format.md, "Expressions").
OPERATORS: tuple[Operator, ...] = (
    _OP("or", CONNECTIVE_FORM, P_OR, BOOL, BOOL, _any_of, np.logical_or, np.maximum),
    _OP("and", CONNECTIVE_FORM, P_AND, BOOL, BOOL, _all_of, np.logical_and, np.minimum),
    _OP("not", PREFIX_FORM, P_NOT, BOOL, BOOL, operator.not_, np.logical_not, np.negative,
        arity=(1, 1)),
    _OP("<", CHAIN_FORM, P_CMP, NUM, BOOL, operator.lt, np.less, _below),
    _OP("<=", CHAIN_FORM, P_CMP, NUM, BOOL, operator.le, np.less_equal, _below),
    _OP(">", CHAIN_FORM, P_CMP, NUM, BOOL, operator.gt, np.greater, _above),
    _OP(">=", CHAIN_FORM, P_CMP, NUM, BOOL, operator.ge, np.greater_equal, _above),
    _OP("==", CHAIN_FORM, P_CMP, SAME, BOOL, operator.eq, np.equal, _equal_rob),
    _OP("!=", CHAIN_FORM, P_CMP, SAME, BOOL, operator.ne, np.not_equal, _unequal_rob),
    _OP("+", INFIX_FORM, P_SUM, NUM, NUM, operator.add, np.add),
    _OP("-", INFIX_FORM, P_SUM, NUM, NUM, operator.sub, np.subtract),
    _OP("*", INFIX_FORM, P_TERM, NUM, NUM, operator.mul, np.multiply),
    _OP("/", INFIX_FORM, P_TERM, NUM, NUM, _div, _vdiv),
    _OP("-", PREFIX_FORM, P_UNARY, NUM, NUM, operator.neg, np.negative, arity=(1, 1)),
    _OP("+", PREFIX_FORM, P_UNARY, NUM, NUM, IDENTITY, IDENTITY, arity=(1, 1)),
    _OP("**", INFIX_FORM, P_POW, NUM, NUM, math.pow, _vpow, right_operand=P_UNARY),
    _OP("abs", FUNCTION_FORM, P_ATOM, NUM, NUM, abs, np.abs, arity=(1, 1)),
    _OP("min", FUNCTION_FORM, P_ATOM, NUM, NUM, _min, lambda *a: reduce(np.minimum, a),
        arity=(1, None)),
    _OP("max", FUNCTION_FORM, P_ATOM, NUM, NUM, _max, lambda *a: reduce(np.maximum, a),
        arity=(1, None)),
    _OP("sqrt", FUNCTION_FORM, P_ATOM, NUM, NUM, math.sqrt, _vsqrt, arity=(1, 1)),
    _OP("sin", FUNCTION_FORM, P_ATOM, NUM, NUM, math.sin, np.sin, arity=(1, 1)),
    _OP("cos", FUNCTION_FORM, P_ATOM, NUM, NUM, math.cos, np.cos, arity=(1, 1)),
    _OP("atan2", FUNCTION_FORM, P_ATOM, NUM, NUM, math.atan2, np.arctan2, arity=(2, 2)),
    _OP("norm", FUNCTION_FORM, P_ATOM, NUM, NUM, math.hypot, _vnorm, arity=(1, None)),  # Euclidean
)

#: Operators written before their operand, by symbol.
PREFIX: dict[str, Operator] = {o.symbol: o for o in OPERATORS if o.form == PREFIX_FORM}
#: Operators written between operands (arithmetic, comparisons, connectives), by symbol.
INFIX: dict[str, Operator] = {o.symbol: o for o in OPERATORS
                              if o.form in (INFIX_FORM, CHAIN_FORM, CONNECTIVE_FORM)}
#: The functions, by name.
FUNCTION_ROWS: dict[str, Operator] = {o.symbol: o for o in OPERATORS if o.form == FUNCTION_FORM}
#: Allowed functions and their arity (min, max; None = any number of arguments).
FUNCTIONS: dict[str, tuple[int, int | None]] = {n: o.arity for n, o in FUNCTION_ROWS.items()}
#: Operators spelled as words (``and``, ``or``, ``not``): keywords of the language.
WORDS = frozenset(o.symbol for o in OPERATORS if o.form != FUNCTION_FORM and o.symbol.isalpha())
#: Operators spelled with symbols, longest first (so the tokenizer reads ``**`` before ``*``).
SYMBOLS: tuple[str, ...] = tuple(sorted({o.symbol for o in OPERATORS if not o.symbol.isalpha()},
                                        key=lambda s: (-len(s), s)))

