"""The expression language of guards, invariants, resets, ODE right-hand sides and predicates.

Guards label the edges of a hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23): an edge
(q_e, X_e, V_e, r_e, q_e^new) is enabled when the continuous state is inside X_e, and X_e is
written as an expression over named quantities (thesis section 2.2).  Text from a file is
tokenized and parsed here by our own recursive-descent parser into a small AST; it is never
passed to ``eval``, ``exec``, ``compile`` or ``ast.literal_eval``.

Grammar, lowest precedence first::

    expr       := or_expr
    or_expr    := and_expr ("or" and_expr)*
    and_expr   := not_expr ("and" not_expr)*
    not_expr   := "not" not_expr | comparison
    comparison := sum (("<" | "<=" | ">" | ">=" | "==" | "!=") sum)*     # chains: 0 < x < 1
    sum        := term (("+" | "-") term)*
    term       := unary (("*" | "/") unary)*
    unary      := ("-" | "+") unary | power
    power      := atom ("**" unary)?                                       # right-associative
    atom       := NUMBER | "true" | "false" | NAME
                | FUNC "(" expr ("," expr)* ")" | "(" expr ")"
    FUNC       := abs | min | max | sqrt | sin | cos | atan2 | norm         # norm: Euclidean

Strings, attribute access, subscripts, lambdas, Python keywords and any other function are
rejected with an :class:`~hybridverify.errors.InputError` naming the column.

Three ways to run an AST, each compiled once into nested closures (guards run at every 50 ms
control sample of thousands of runs, so the tree is never re-walked per call):

- :func:`compile_scalar` / :func:`evaluate`: env of floats and bools -> float or bool;
- :func:`compile_vector`: env of numpy arrays (a whole trace) -> array;
- :func:`compile_robustness` / :func:`robustness`: the quantitative semantics of signal
  temporal logic for a condition.  ``a < b`` and ``a <= b`` give ``b - a``; ``a > b`` and
  ``a >= b`` give ``a - b``; ``a == b`` gives ``-|a - b|`` and ``a != b`` gives ``|a - b|``;
  ``and`` is min, ``or`` is max, ``not`` is negation.  A boolean atom (``true``, ``false``, a
  boolean quantity) has no distance of its own: it gets ``+BOOL_ROBUSTNESS`` (1.0) when true
  and ``-BOOL_ROBUSTNESS`` when false, never infinity, *unless* a robustness alias gives it a
  numeric companion (``{"in_safety_zone": "5.0 - dist_rov"}``), in which case the alias value
  is used, clipped to the side the boolean is on, so the sign always agrees with the boolean.
  A unit-less +-1 caps the margin of a conjunction that contains it, so declare aliases for
  every boolean quantity whose margin matters.
"""

from __future__ import annotations

import keyword
import math
import operator
import re
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import reduce
from typing import Any, ClassVar, NoReturn

import numpy as np

from hybridverify.errors import InputError, did_you_mean

__all__ = [
    "BOOL_ROBUSTNESS", "FUNCTIONS", "RESERVED", "EvaluationError", "Node", "Num", "Bool", "Name",
    "Unary", "Binary", "Compare", "BoolOp", "Call", "Parser", "parse", "free_names",
    "numbers_in", "infer_type", "check_type", "compile_scalar", "compile_vector",
    "compile_robustness", "evaluate", "robustness", "walk", "is_identifier",
]

#: Robustness of a boolean atom without a numeric companion: +1 when true, -1 when false.
BOOL_ROBUSTNESS = 1.0

#: Allowed functions and their arity (min, max; None = any number of arguments).
FUNCTIONS: dict[str, tuple[int, int | None]] = {
    "abs": (1, 1), "min": (1, None), "max": (1, None), "sqrt": (1, 1), "sin": (1, 1),
    "cos": (1, 1), "atan2": (2, 2), "norm": (1, None),
}
KEYWORDS = frozenset({"and", "or", "not", "true", "false"})
#: Words of the property language (:mod:`hybridverify.automata.properties`); reserved everywhere.
TEMPORAL_KEYWORDS = frozenset({"always", "eventually", "until", "after", "enter", "in_mode"})
#: Names a file may not declare (as a variable, constant, event or quantity).
RESERVED = frozenset(KEYWORDS | TEMPORAL_KEYWORDS | set(FUNCTIONS) | {"t", "t_mode"}
                     | set(keyword.kwlist) | {"None", "True", "False"})

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def is_identifier(name: str) -> bool:
    """True when ``name`` is a plain ASCII identifier that does not start with ``__``."""
    return bool(_IDENT.match(name)) and not name.startswith("__")


class EvaluationError(ValueError):
    """An expression could not be evaluated (division by zero, sqrt of a negative, no value)."""


# --------------------------------------------------------------------------------------- AST

# Precedence levels, used by to_text() to put back only the parentheses that are needed.
P_AFTER, P_OR, P_AND, P_UNTIL, P_NOT, P_CMP, P_SUM, P_TERM, P_UNARY, P_POW, P_ATOM = range(11)


class Node:
    """Base of every AST node (frozen dataclasses; ``col`` is the 1-based source column)."""

    prec: ClassVar[int] = P_ATOM

    def children(self) -> tuple[Node, ...]:
        return ()

    def to_text(self) -> str:  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    def precedence(self) -> int:
        return self.prec

    def __str__(self) -> str:
        return self.to_text()


def _wrap(node: Node, min_prec: int) -> str:
    text = node.to_text()
    return f"({text})" if node.precedence() < min_prec else text


def _fmt_number(value: float) -> str:
    if math.isfinite(value) and value == int(value) and abs(value) < 1e16:
        return str(int(value))
    return repr(float(value))


@dataclass(frozen=True)
class Num(Node):
    value: float
    col: int = field(default=0, compare=False, repr=False)

    def precedence(self) -> int:
        return P_UNARY if self.value < 0 else P_ATOM

    def to_text(self) -> str:
        return _fmt_number(self.value)


@dataclass(frozen=True)
class Bool(Node):
    value: bool
    col: int = field(default=0, compare=False, repr=False)

    def to_text(self) -> str:
        return "true" if self.value else "false"


@dataclass(frozen=True)
class Name(Node):
    id: str
    col: int = field(default=0, compare=False, repr=False)

    def to_text(self) -> str:
        return self.id


@dataclass(frozen=True)
class Unary(Node):
    op: str  # "-", "+", "not"
    operand: Node
    col: int = field(default=0, compare=False, repr=False)

    def precedence(self) -> int:
        return P_NOT if self.op == "not" else P_UNARY

    def children(self) -> tuple[Node, ...]:
        return (self.operand,)

    def to_text(self) -> str:
        if self.op == "not":
            return "not " + _wrap(self.operand, P_NOT)
        return self.op + _wrap(self.operand, P_UNARY)


_BIN_PREC = {"+": P_SUM, "-": P_SUM, "*": P_TERM, "/": P_TERM, "**": P_POW}


@dataclass(frozen=True)
class Binary(Node):
    op: str  # "+", "-", "*", "/", "**"
    left: Node
    right: Node
    col: int = field(default=0, compare=False, repr=False)

    def precedence(self) -> int:
        return _BIN_PREC[self.op]

    def children(self) -> tuple[Node, ...]:
        return (self.left, self.right)

    def to_text(self) -> str:
        if self.op == "**":
            return f"{_wrap(self.left, P_ATOM)} ** {_wrap(self.right, P_UNARY)}"
        p = _BIN_PREC[self.op]
        right_min = P_TERM if p == P_SUM else P_UNARY
        return f"{_wrap(self.left, p)} {self.op} {_wrap(self.right, right_min)}"


@dataclass(frozen=True)
class Compare(Node):
    ops: tuple[str, ...]
    operands: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_CMP

    def children(self) -> tuple[Node, ...]:
        return self.operands

    def to_text(self) -> str:
        parts = [_wrap(self.operands[0], P_SUM)]
        for op, operand in zip(self.ops, self.operands[1:]):
            parts += [op, _wrap(operand, P_SUM)]
        return " ".join(parts)


@dataclass(frozen=True)
class BoolOp(Node):
    op: str  # "and", "or"
    operands: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)

    def precedence(self) -> int:
        return P_AND if self.op == "and" else P_OR

    def children(self) -> tuple[Node, ...]:
        return self.operands

    def to_text(self) -> str:
        p = self.precedence()
        return f" {self.op} ".join(_wrap(o, p + 1) for o in self.operands)


@dataclass(frozen=True)
class Call(Node):
    func: str
    args: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)

    def children(self) -> tuple[Node, ...]:
        return self.args

    def to_text(self) -> str:
        return f"{self.func}({', '.join(a.to_text() for a in self.args)})"


def walk(node: Node) -> Iterator[Node]:
    """Every node of the tree, parents before children."""
    stack = [node]
    while stack:
        n = stack.pop()
        yield n
        stack.extend(reversed(n.children()))


def free_names(node: Node) -> frozenset[str]:
    """The names an expression reads (variables, constants, quantities)."""
    return frozenset(n.id for n in walk(node) if isinstance(n, Name))


def numbers_in(node: Node) -> tuple[float, ...]:
    """The numeric literals of an expression (used to sample near guard thresholds)."""
    return tuple(n.value for n in walk(node) if isinstance(n, Num))


# --------------------------------------------------------------------------------- tokenizer

@dataclass(frozen=True)
class Token:
    kind: str  # "num", "name", "kw", "op", "end"
    text: str
    col: int
    value: float = 0.0


_TOKEN_RE = re.compile(r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>\*\*|<=|>=|==|!=|[-+*/<>(),\[\]:])
""", re.VERBOSE)

_BAD_CHARS = {
    "'": ("strings are not allowed", None),
    '"': ("strings are not allowed", None),
    ".": ("attribute access (`.`) is not allowed", "only plain names, numbers and operators"),
    "=": ("`=` is not an operator", "write `==` to compare"),
    "!": ("`!` is not an operator", "write `not`"),
    "&": ("`&` is not an operator", "write `and`"),
    "|": ("`|` is not an operator", "write `or`"),
    "^": ("`^` is not an operator", "write `**` for a power"),
    "{": ("braces are not allowed", None),
    "}": ("braces are not allowed", None),
    ";": ("`;` is not allowed: an expression is not a statement", None),
    "#": ("comments are not allowed inside an expression", None),
    "%": ("`%` is not an operator", None),
    "@": ("`@` is not an operator", None),
    "\\": ("`\\` is not allowed", None),
}


class _Problem(Exception):
    """A syntax or type problem at a column; turned into InputError by the public functions."""

    def __init__(self, col: int, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.col = col
        self.message = message
        self.hint = hint


def tokenize(text: str) -> list[Token]:
    """Split ``text`` into tokens; anything outside the language is a :class:`_Problem`."""
    tokens: list[Token] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if not m:
            ch = text[pos]
            msg, hint = _BAD_CHARS.get(ch, (f"unexpected character `{ch}`", None))
            if ch == "=" and text.startswith("=>", pos):
                msg, hint = "`=>` is not an operator", "write `>=`"
            raise _Problem(pos + 1, msg, hint)
        kind = m.lastgroup
        tok_text = m.group()
        if kind == "num":
            value = float(tok_text)
            if not math.isfinite(value):
                raise _Problem(pos + 1, f"number `{tok_text}` is out of range")
            tokens.append(Token("num", tok_text, pos + 1, value))
        elif kind == "name":
            if text.startswith(".", m.end()) and not text[m.end():m.end() + 2][1:].isdigit():
                raise _Problem(m.end() + 1, f"attribute access (`{tok_text}.`) is not allowed",
                               "only plain names, numbers and operators")
            tokens.append(Token("kw" if tok_text in KEYWORDS | TEMPORAL_KEYWORDS else "name",
                                tok_text, pos + 1))
        elif kind == "op":
            tokens.append(Token("op", tok_text, pos + 1))
        pos = m.end()
    tokens.append(Token("end", "", len(text) + 1))
    return tokens


# ------------------------------------------------------------------------------------ parser

_CMP_OPS = frozenset({"<", "<=", ">", ">=", "==", "!="})


class Parser:
    """Recursive-descent parser of the grammar in the module docstring.

    The property language subclasses it and overrides :meth:`parse_and_operand`,
    :meth:`parse_prefix` and :meth:`parse_special_call`; the base class treats the temporal
    words as errors.
    """

    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = tokenize(text)
        self.pos = 0

    # token helpers
    def peek(self, k: int = 0) -> Token:
        return self.tokens[min(self.pos + k, len(self.tokens) - 1)]

    def advance(self) -> Token:
        tok = self.tokens[self.pos]
        if tok.kind != "end":
            self.pos += 1
        return tok

    def at(self, text: str) -> bool:
        tok = self.peek()
        return tok.kind in ("op", "kw") and tok.text == text

    def expect(self, text: str, what: str) -> Token:
        if not self.at(text):
            self.unexpected(self.peek(), expected=f"`{text}` {what}")
        return self.advance()

    def fail(self, tok: Token, message: str, hint: str | None = None) -> NoReturn:
        raise _Problem(tok.col, message, hint)

    def unexpected(self, tok: Token, expected: str | None = None) -> NoReturn:
        want = f" (expected {expected})" if expected else ""
        if tok.kind == "end":
            self.fail(tok, f"unexpected end of expression{want}")
        if tok.text == ":":
            self.fail(tok, f"unexpected `:`{want}",
                      "lambdas, slices and dictionaries are not part of the language")
        if tok.text in ("[", "]"):
            self.fail(tok, f"unexpected `{tok.text}`{want}",
                      "lists and subscripts are not part of the language")
        if tok.kind == "name" and (keyword.iskeyword(tok.text) or tok.text == "None"):
            self.fail(tok, f"`{tok.text}` is not part of the expression language",
                      "there are no conditional expressions" if tok.text in ("if", "else")
                      else None)
        if tok.kind == "name":
            self.fail(tok, f"unexpected name `{tok.text}`{want}", "is an operator missing?")
        if tok.kind == "num":
            self.fail(tok, f"unexpected number `{tok.text}`{want}", "is an operator missing?")
        self.fail(tok, f"unexpected `{tok.text}`{want}")

    # grammar
    def parse(self) -> Node:
        node = self.parse_or()
        if self.peek().kind != "end":
            self.unexpected(self.peek(), expected="an operator or the end")
        return node

    def parse_or(self) -> Node:
        col = self.peek().col
        operands = [self.parse_and()]
        while self.at("or"):
            self.advance()
            operands.append(self.parse_and())
        return operands[0] if len(operands) == 1 else BoolOp("or", tuple(operands), col)

    def parse_and(self) -> Node:
        col = self.peek().col
        operands = [self.parse_and_operand()]
        while self.at("and"):
            self.advance()
            operands.append(self.parse_and_operand())
        return operands[0] if len(operands) == 1 else BoolOp("and", tuple(operands), col)

    def parse_and_operand(self) -> Node:
        return self.parse_not()

    def parse_not(self) -> Node:
        tok = self.peek()
        if self.at("not"):
            self.advance()
            return Unary("not", self.parse_not(), tok.col)
        prefix = self.parse_prefix()
        if prefix is not None:
            return prefix
        return self.parse_comparison()

    def parse_prefix(self) -> Node | None:
        """Hook for prefix operators at the level of ``not`` (``always``, ``eventually``...)."""
        return None

    def parse_comparison(self) -> Node:
        col = self.peek().col
        operands = [self.parse_sum()]
        ops: list[str] = []
        while self.peek().kind == "op" and self.peek().text in _CMP_OPS:
            ops.append(self.advance().text)
            operands.append(self.parse_sum())
        if not ops:
            return operands[0]
        return Compare(tuple(ops), tuple(operands), col)

    def parse_sum(self) -> Node:
        node = self.parse_term()
        while self.at("+") or self.at("-"):
            tok = self.advance()
            node = Binary(tok.text, node, self.parse_term(), tok.col)
        return node

    def parse_term(self) -> Node:
        node = self.parse_unary()
        while self.at("*") or self.at("/"):
            tok = self.advance()
            node = Binary(tok.text, node, self.parse_unary(), tok.col)
        return node

    def parse_unary(self) -> Node:
        if self.at("-") or self.at("+"):
            tok = self.advance()
            return Unary(tok.text, self.parse_unary(), tok.col)
        return self.parse_power()

    def parse_power(self) -> Node:
        base = self.parse_atom()
        if self.at("**"):
            tok = self.advance()
            return Binary("**", base, self.parse_unary(), tok.col)
        return base

    def parse_atom(self) -> Node:
        tok = self.peek()
        node = self._atom(tok)
        nxt = self.peek()
        if nxt.kind == "op" and nxt.text == "[":
            self.fail(nxt, "subscripts (`[...]`) are not allowed",
                      "lists and subscripts are not part of the language")
        if nxt.kind == "op" and nxt.text == "(":
            self.fail(nxt, "only the functions " + ", ".join(FUNCTIONS) + " can be called")
        return node

    def _atom(self, tok: Token) -> Node:
        if tok.kind == "num":
            self.advance()
            return Num(tok.value, tok.col)
        if tok.kind == "kw" and tok.text in ("true", "false"):
            self.advance()
            return Bool(tok.text == "true", tok.col)
        if tok.kind == "op" and tok.text == "(":
            self.advance()
            if self.at(")"):
                self.fail(self.peek(), "empty parentheses", "tuples are not part of the language")
            node = self.parse_or()
            if self.at(","):
                self.fail(self.peek(), "unexpected `,`", "tuples are not part of the language")
            self.expect(")", "to close the `(`")
            return node
        if tok.kind == "kw":
            special = self.parse_special_call(tok)
            if special is not None:
                return special
            if tok.text in TEMPORAL_KEYWORDS:
                self.fail(tok, f"`{tok.text}` is a temporal operator, allowed only in properties")
            self.unexpected(tok)
        if tok.kind == "name":
            name = tok.text
            if name.startswith("__"):
                self.fail(tok, f"names starting with `__` are not allowed (`{name}`)")
            if keyword.iskeyword(name) or name == "None":
                hint = None
                if name in ("True", "False"):
                    hint = f"write `{name.lower()}`"
                elif name in ("if", "else"):
                    hint = "there are no conditional expressions"
                self.fail(tok, f"`{name}` is not part of the expression language", hint)
            self.advance()
            if self.at("("):
                return self._call(tok)
            return Name(name, tok.col)
        self.unexpected(tok, expected="a number, a name or `(`")

    def parse_special_call(self, tok: Token) -> Node | None:
        """Hook for keyword atoms such as ``in_mode(NAME)`` in properties."""
        return None

    def _call(self, tok: Token) -> Node:
        name = tok.text
        if name not in FUNCTIONS:
            hint = did_you_mean(name, FUNCTIONS) or "functions: " + ", ".join(FUNCTIONS)
            self.fail(tok, f"unknown function `{name}`", hint)
        self.expect("(", "after the function name")
        args: list[Node] = []
        if not self.at(")"):
            args.append(self.parse_or())
            while self.at(","):
                self.advance()
                args.append(self.parse_or())
        self.expect(")", f"to close the call of `{name}`")
        lo, hi = FUNCTIONS[name]
        if len(args) < lo or (hi is not None and len(args) > hi):
            want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo} to {hi}")
            plural = "" if want in ("1", "at least 1") else "s"
            self.fail(tok, f"`{name}` takes {want} argument{plural}, got {len(args)}")
        return Call(name, tuple(args), tok.col)


def _input_error(text: str, problem: _Problem, *, what: str, file: str | None,
                 location: str | None) -> InputError:
    loc = f"{location}, column {problem.col}" if location else f"column {problem.col}"
    return InputError(f"bad {what} `{text}`: {problem.message} at column {problem.col}",
                      file=file, location=loc, hint=problem.hint)


def parse(text: str, *, file: str | None = None, location: str | None = None,
          what: str = "expression") -> Node:
    """Parse ``text`` into an AST; bad text raises InputError naming the column."""
    if not isinstance(text, str):
        raise InputError(f"{what} must be text, got {type(text).__name__}", file=file,
                         location=location)
    if not text.strip():
        raise InputError(f"empty {what}", file=file, location=location,
                         hint="write a condition such as `x > 0`, or `true`")
    try:
        return Parser(text).parse()
    except _Problem as problem:
        raise _input_error(text, problem, what=what, file=file, location=location) from None


# -------------------------------------------------------------------------------------- types

NUM, BOOL, ANY = "number", "boolean", "any"


def _ty(node: Node, types: Mapping[str, str]) -> str:
    if isinstance(node, Num):
        return NUM
    if isinstance(node, Bool):
        return BOOL
    if isinstance(node, Name):
        return types.get(node.id, ANY)
    if isinstance(node, Unary):
        inner = _ty(node.operand, types)
        if node.op == "not":
            _need(node, node.operand, inner, BOOL, "`not`")
            return BOOL
        _need(node, node.operand, inner, NUM, f"unary `{node.op}`")
        return NUM
    if isinstance(node, Binary):
        for side in (node.left, node.right):
            _need(node, side, _ty(side, types), NUM, f"`{node.op}`")
        return NUM
    if isinstance(node, Compare):
        kinds = [_ty(o, types) for o in node.operands]
        for i, op in enumerate(node.ops):
            a, b = kinds[i], kinds[i + 1]
            if op in ("==", "!="):
                if ANY not in (a, b) and a != b:
                    raise _Problem(node.col, f"`{op}` compares a {a} with a {b}")
            else:
                for side, kind in ((node.operands[i], a), (node.operands[i + 1], b)):
                    _need(node, side, kind, NUM, f"`{op}`")
        return BOOL
    if isinstance(node, BoolOp):
        for o in node.operands:
            _need(node, o, _ty(o, types), BOOL, f"`{node.op}`")
        return BOOL
    if isinstance(node, Call):
        for a in node.args:
            _need(node, a, _ty(a, types), NUM, f"`{node.func}`")
        return NUM
    raise _Problem(getattr(node, "col", 0), f"`{node}` is not an expression of this language")


def _need(parent: Node, child: Node, kind: str, want: str, what: str) -> None:
    if kind in (want, ANY):
        return
    col = getattr(child, "col", 0) or getattr(parent, "col", 0)
    if want == NUM:
        raise _Problem(col, f"{what} needs numbers, but `{child}` is a condition")
    raise _Problem(col, f"{what} needs conditions, but `{child}` is a number",
                   f"compare it, e.g. `{child} > 0`")


def infer_type(node: Node, types: Mapping[str, str]) -> str:
    """``"number"``, ``"boolean"`` or ``"any"``; raises ValueError on a type mismatch.

    ``types`` maps names to ``"number"`` or ``"boolean"``; unknown names are ``"any"``.
    """
    try:
        return _ty(node, types)
    except _Problem as problem:
        raise ValueError(f"{problem.message} (column {problem.col})") from None


def check_type(node: Node, expected: str, types: Mapping[str, str], *, text: str | None = None,
               file: str | None = None, location: str | None = None,
               what: str = "expression") -> str:
    """Check ``node`` is well typed and of kind ``expected`` (``"number"``/``"boolean"``).

    Raises InputError with the column of the offending operand.
    """
    text = text if text is not None else node.to_text()
    try:
        kind = _ty(node, types)
    except _Problem as problem:
        raise _input_error(text, problem, what=what, file=file, location=location) from None
    if kind not in (expected, ANY):
        if expected == BOOL:
            raise InputError(f"{what} `{text}` must be a condition (true or false), but it is "
                             "a number", file=file, location=location,
                             hint=f"compare it, e.g. `{text} > 0`")
        raise InputError(f"{what} `{text}` must be a number, but it is a condition",
                         file=file, location=location)
    return kind


# ----------------------------------------------------------------------------- scalar compile

Env = Mapping[str, Any]
Fn = Callable[[Env], Any]


def _div(a: float, b: float) -> float:
    if b == 0:
        raise ZeroDivisionError("division by zero")
    return a / b


def _pow(a: float, b: float) -> float:
    return math.pow(a, b)


_SCALAR_BIN = {"+": operator.add, "-": operator.sub, "*": operator.mul, "/": _div, "**": _pow}
_CMP = {"<": operator.lt, "<=": operator.le, ">": operator.gt, ">=": operator.ge,
        "==": operator.eq, "!=": operator.ne}
_SCALAR_FUNCS: dict[str, Callable[..., float]] = {
    "abs": abs, "min": min, "max": max, "sqrt": math.sqrt, "sin": math.sin, "cos": math.cos,
    "atan2": math.atan2, "norm": math.hypot,
}


def _scalar(node: Node) -> Fn:
    if isinstance(node, Num):
        v = float(node.value)
        return lambda env: v
    if isinstance(node, Bool):
        b = bool(node.value)
        return lambda env: b
    if isinstance(node, Name):
        n = node.id
        return lambda env: env[n]
    if isinstance(node, Unary):
        f = _scalar(node.operand)
        if node.op == "-":
            return lambda env: -f(env)
        if node.op == "+":
            return f
        return lambda env: not f(env)
    if isinstance(node, Binary):
        op = _SCALAR_BIN[node.op]
        a, b = _scalar(node.left), _scalar(node.right)
        return lambda env: op(a(env), b(env))
    if isinstance(node, Compare):
        fs = [_scalar(o) for o in node.operands]
        ops = [_CMP[o] for o in node.ops]
        if len(ops) == 1:
            op, a, b = ops[0], fs[0], fs[1]
            return lambda env: op(a(env), b(env))

        def chain(env: Env) -> bool:
            left = fs[0](env)
            for op_, f_ in zip(ops, fs[1:]):
                right = f_(env)
                if not op_(left, right):
                    return False
                left = right
            return True
        return chain
    if isinstance(node, BoolOp):
        fs = [_scalar(o) for o in node.operands]
        if len(fs) == 2:
            a, b = fs
            if node.op == "and":
                return lambda env: bool(a(env)) and bool(b(env))
            return lambda env: bool(a(env)) or bool(b(env))
        if node.op == "and":
            return lambda env: all(f(env) for f in fs)
        return lambda env: any(f(env) for f in fs)
    if isinstance(node, Call):
        func = _SCALAR_FUNCS[node.func]
        fs = [_scalar(a) for a in node.args]
        if len(fs) == 1 and node.func not in ("min", "max"):
            f0 = fs[0]
            return lambda env: func(f0(env))
        if len(fs) == 1:
            f0 = fs[0]
            return f0
        return lambda env: func(*[f(env) for f in fs])
    raise TypeError(f"cannot compile node {node!r}")


def _guarded(fn: Fn, node: Node) -> Fn:
    def run(env: Env) -> Any:
        try:
            return fn(env)
        except KeyError as exc:
            raise EvaluationError(f"no value for `{exc.args[0]}` in `{node}`") from None
        except (ZeroDivisionError, ValueError, OverflowError, TypeError) as exc:
            raise EvaluationError(f"cannot evaluate `{node}`: {exc}") from None
    return run


def compile_scalar(node: Node) -> Fn:
    """Compile once into a closure ``env -> float | bool`` (env: name -> float/bool).

    Raises :class:`EvaluationError` at call time for a missing name, a division by zero, the
    square root of a negative number, and the like.
    """
    return _guarded(_scalar(node), node)


_CACHE: dict[int, tuple[Node, Fn]] = {}


def evaluate(node: Node, env: Env) -> float | bool:
    """Value of ``node`` in ``env``; the compiled closure is cached for the node object."""
    hit = _CACHE.get(id(node))
    if hit is None or hit[0] is not node:
        if len(_CACHE) > 4096:
            _CACHE.clear()
        hit = (node, compile_scalar(node))
        _CACHE[id(node)] = hit
    value = hit[1](env)
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    return float(value)


# ----------------------------------------------------------------------------- vector compile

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


_VEC_BIN = {"+": np.add, "-": np.subtract, "*": np.multiply, "/": _vdiv, "**": _vpow}
_VEC_FUNCS: dict[str, Callable[..., Any]] = {
    "abs": np.abs, "min": lambda *a: reduce(np.minimum, a), "max": lambda *a: reduce(np.maximum, a),
    "sqrt": _vsqrt, "sin": np.sin, "cos": np.cos, "atan2": np.arctan2,
    "norm": lambda *a: np.sqrt(sum(np.square(np.asarray(x, dtype=float)) for x in a)),
}
_VEC_CMP = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
            "==": np.equal, "!=": np.not_equal}


def _vector(node: Node) -> Fn:
    if isinstance(node, (Num, Bool)):
        v = node.value
        return lambda env: v
    if isinstance(node, Name):
        n = node.id
        return lambda env: env[n]
    if isinstance(node, Unary):
        f = _vector(node.operand)
        if node.op == "-":
            return lambda env: np.negative(f(env))
        if node.op == "+":
            return f
        return lambda env: np.logical_not(f(env))
    if isinstance(node, Binary):
        op = _VEC_BIN[node.op]
        a, b = _vector(node.left), _vector(node.right)
        return lambda env: op(a(env), b(env))
    if isinstance(node, Compare):
        fs = [_vector(o) for o in node.operands]
        ops = [_VEC_CMP[o] for o in node.ops]

        def chain(env: Env) -> Any:
            vals = [f(env) for f in fs]
            out = ops[0](vals[0], vals[1])
            for i in range(1, len(ops)):
                out = np.logical_and(out, ops[i](vals[i], vals[i + 1]))
            return out
        return chain
    if isinstance(node, BoolOp):
        fs = [_vector(o) for o in node.operands]
        red = np.logical_and if node.op == "and" else np.logical_or
        return lambda env: reduce(red, [f(env) for f in fs])
    if isinstance(node, Call):
        func = _VEC_FUNCS[node.func]
        fs = [_vector(a) for a in node.args]
        return lambda env: func(*[f(env) for f in fs])
    raise TypeError(f"cannot compile node {node!r}")


def compile_vector(node: Node) -> Fn:
    """Compile once into ``env -> array``, env mapping names to numpy arrays (or scalars)."""
    return _guarded(_vector(node), node)


# ------------------------------------------------------------------------- robustness compile

def _is_bool(v: Any) -> bool:
    return isinstance(v, (bool, np.bool_)) or (isinstance(v, np.ndarray) and v.dtype == bool)


def _sign_rob(v: Any) -> Any:
    return np.where(np.asarray(v, dtype=bool), BOOL_ROBUSTNESS, -BOOL_ROBUSTNESS)


def _robust(node: Node, aliases: Mapping[str, Node]) -> Fn:
    if isinstance(node, Bool):
        r = BOOL_ROBUSTNESS if node.value else -BOOL_ROBUSTNESS
        return lambda env: r
    if isinstance(node, Name):
        n = node.id
        if n in aliases:
            companion = _vector(aliases[n])

            def aliased(env: Env) -> Any:
                v = np.asarray(env[n], dtype=bool)
                c = np.asarray(companion(env), dtype=float)
                return np.where(v, np.maximum(c, 0.0), np.minimum(c, 0.0))
            return aliased

        def plain(env: Env) -> Any:
            v = env[n]
            if not _is_bool(v):
                raise TypeError(f"`{n}` is a number where a condition is expected")
            return _sign_rob(v)
        return plain
    if isinstance(node, Unary) and node.op == "not":
        f = _robust(node.operand, aliases)
        return lambda env: np.negative(f(env))
    if isinstance(node, BoolOp):
        fs = [_robust(o, aliases) for o in node.operands]
        red = np.minimum if node.op == "and" else np.maximum
        return lambda env: reduce(red, [f(env) for f in fs])
    if isinstance(node, Compare):
        fs = [_vector(o) for o in node.operands]
        ops = list(node.ops)

        def compare(env: Env) -> Any:
            vals = [f(env) for f in fs]
            out = None
            for i, op in enumerate(ops):
                a, b = vals[i], vals[i + 1]
                if _is_bool(a) or _is_bool(b):
                    r = _sign_rob(_VEC_CMP[op](a, b))
                else:
                    a = np.asarray(a, dtype=float)
                    b = np.asarray(b, dtype=float)
                    if op in ("<", "<="):
                        r = b - a
                    elif op in (">", ">="):
                        r = a - b
                    elif op == "==":
                        r = -np.abs(a - b)
                    else:
                        r = np.abs(a - b)
                out = r if out is None else np.minimum(out, r)
            return out
        return compare
    raise TypeError(f"`{node}` is a number where a condition is expected")


def compile_robustness(node: Node, aliases: Mapping[str, Node] | None = None) -> Fn:
    """Compile a condition into ``env -> robustness`` (STL quantitative semantics).

    Positive when the condition holds, negative when it does not (zero on the boundary); see
    the module docstring for each operator.  ``aliases`` maps boolean quantity names to
    numeric expressions that are positive exactly where the boolean is true.  Works on
    scalars and on numpy arrays alike.
    """
    return _guarded(_robust(node, dict(aliases or {})), node)


def robustness(node: Node, env: Env, aliases: Mapping[str, Node] | None = None) -> float:
    """Robustness of the condition ``node`` in one environment of scalars."""
    return float(compile_robustness(node, aliases)(env))
