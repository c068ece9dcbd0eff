"""The parser: text to nodes by precedence climbing over the operator table.

Grammar, lowest precedence first (each level from
:mod:`hybridverify.automata.expr.operators`)::

    expr       := or_expr
    or_expr    := and_expr ("or" and_expr)*
    and_expr   := not_expr ("and" not_expr)*
    not_expr   := "not" not_expr | comparison
    comparison := sum (("<" | "<=" | ">" | ">=" | "==" | "!=") sum)*     # chains: 0 < x < 1
    sum        := term (("+" | "-") term)*                                 # flat: Series
    term       := unary (("*" | "/") unary)*                               # flat: Series
    unary      := ("-" | "+") unary | power
    power      := atom ("**" unary)?                                       # right-associative
    atom       := NUMBER | "true" | "false" | NAME
                | FUNC "(" expr ("," expr)* ")" | "(" expr ")"

One method, :meth:`Parser.parse_expr`, reads every level: it takes an operand (a prefix
operator and its operand, or an atom) and then every infix operator whose precedence is at
least the level asked for.  A parenthesis costs one level of Python recursion, so nesting can
be bounded exactly: an expression nested deeper than :data:`MAX_DEPTH` levels (parentheses,
call arguments, prefix operators, the right-associative ``**``) is refused with a located
InputError before any pass could exhaust the Python stack, with a hint that fits what nests.
A flat chain is not nesting: ``a - b - c ...`` of any length (and ``a * b / c ...``) is read
in a loop into one :class:`~hybridverify.automata.expr.nodes.Series`, as comparison chains
and ``and``/``or`` are.  Every later pass (type checking, compiling, printing, the property
evaluator) recurses at most a few frames per level of an accepted tree.
"""

from __future__ import annotations

import keyword
from typing import NoReturn

from hybridverify.automata.expr.lexer import TEMPORAL_KEYWORDS, Problem, Token, tokenize
from hybridverify.automata.expr.nodes import (
    Binary, Bool, BoolOp, Call, Compare, Name, Node, Num, Series, Unary, depth_of, located,
)
from hybridverify.automata.expr.operators import (
    CHAIN_FORM, CONNECTIVE_FORM, FUNCTION_ROWS, FUNCTIONS, INFIX, INFIX_FORM, PREFIX, Operator,
)
from hybridverify.automata.expr.precedence import P_NOT, P_OR
from hybridverify.errors import InputError, did_you_mean

__all__ = ["MAX_DEPTH", "Parser", "parse", "input_error", "shortened"]

#: Deepest nesting an expression or property may have (docs/automata-format.md, "Expressions").
MAX_DEPTH = 200

#: The hint of the depth error, by what opens the level too many: a parenthesis (or a call's),
#: a prefix operator, the right operand of ``**``, anything else.
_DEPTH_HINTS = {
    "(": "split it into smaller expressions or remove redundant parentheses",
    "prefix": "split it into smaller expressions or drop doubled prefix operators: "
              "`- -x` is `x`, `not not p` is `p`",
    "**": "split it into smaller expressions: a chain of `**` nests, "
          "`a ** b ** c` is `a ** (b ** c)`",
    None: "split it into smaller expressions",
}
#: Longest expression text quoted whole in an error message.
_MAX_QUOTED = 160


class Parser:
    """Precedence-climbing parser of the grammar in the module docstring.

    The property language subclasses it and overrides the hooks :meth:`parse_prefix` (prefix
    words at the level of ``not``), :meth:`parse_infix` (infix words such as ``until``) and
    :meth:`parse_special_call` (keyword atoms such as ``in_mode(M)``); the base class treats
    the temporal words as errors.  Every sub-expression is read by :meth:`parse_expr`, which
    counts the nesting.
    """

    max_depth: int = MAX_DEPTH

    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = tokenize(text)
        self.pos = 0
        self.depth = 0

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
        raise Problem(tok.col, message, hint)

    def too_deep(self, col: int) -> NoReturn:
        """Refuse nesting deeper than :attr:`max_depth` at ``col``, with the hint that fits
        the token before the current one (what opens the level too many)."""
        raise Problem(col, f"expression nested deeper than {self.max_depth} levels",
                      _DEPTH_HINTS[self._opener(self.pos - 1)])

    def _opener(self, i: int) -> str | None:
        # The key of _DEPTH_HINTS for token i: `(`, `**`, a prefix operator (not preceded by
        # an operand, so `-` in `a - b` is not one), or None.
        if i < 0 or self.tokens[i].kind not in ("op", "kw"):
            return None
        text = self.tokens[i].text
        if text in ("(", "**"):
            return text
        if text in PREFIX or text in TEMPORAL_KEYWORDS:
            before = self.tokens[i - 1] if i > 0 else None
            if (before is None or (before.kind in ("op", "kw") and before.text != ")"
                                   and before.text not in ("true", "false"))):
                return "prefix"
        return None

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
        """The whole text as one expression; refuses trailing text and too deep a tree."""
        node = self.parse_or()
        if self.peek().kind != "end":
            self.unexpected(self.peek(), expected="an operator or the end")
        depth, deepest = depth_of(node, self.max_depth)
        if depth > self.max_depth:
            raise Problem(getattr(deepest, "col", 0) or 1,
                          f"expression nested deeper than {self.max_depth} levels",
                          _DEPTH_HINTS[None])
        return node

    def parse_or(self) -> Node:
        """A full expression (inside parentheses, call arguments, after ``after EVENT:``)."""
        return self.parse_expr(P_OR)

    def parse_not(self) -> Node:
        """An operand of ``not`` (and of ``always``, ``eventually``, ``until``)."""
        return self.parse_expr(P_NOT)

    def parse_expr(self, min_prec: int) -> Node:
        """An expression of operators with precedence >= ``min_prec``, one level deeper."""
        start = self.peek()
        self.depth += 1
        if self.depth > self.max_depth:
            self.too_deep(start.col)
        node = None
        if min_prec <= P_NOT and start.kind == "kw" and start.text not in PREFIX:
            node = self.parse_prefix()
        if node is None:
            node = self._operand(start, min_prec)
        while True:
            tok = self.peek()
            row = INFIX.get(tok.text) if tok.kind in ("op", "kw") else None
            if row is None:
                extended = self.parse_infix(node, min_prec)
                if extended is None:
                    break
                node = extended
                continue
            if row.precedence < min_prec:
                break
            if row.form == CONNECTIVE_FORM:
                operands = [node]
                while self.at(row.symbol):
                    self.advance()
                    operands.append(self.parse_expr(row.right_precedence))
                node = BoolOp(row.symbol, tuple(operands), start.col)
            elif row.form == CHAIN_FORM:
                ops: list[str] = []
                operands = [node]
                link: Operator | None = row
                while link is not None and link.form == CHAIN_FORM:
                    ops.append(self.advance().text)
                    operands.append(self.parse_expr(link.right_precedence))
                    nxt = self.peek()
                    link = INFIX.get(nxt.text) if nxt.kind == "op" else None
                node = Compare(tuple(ops), tuple(operands), start.col)
            elif row.right_operand is None:
                node = self._series(node, row, tok)
            else:
                self.advance()
                node = Binary(row.symbol, node, self.parse_expr(row.right_precedence), tok.col)
        self.depth -= 1
        return node

    def _series(self, first: Node, row: Operator, tok: Token) -> Node:
        # A run of left-associative operators of the level of `row`, read in a loop: one
        # Binary for one operator, a flat Series for more (no nesting, however long).
        symbols: list[str] = []
        terms = [first]
        link: Operator | None = row
        while (link is not None and link.form == INFIX_FORM and link.right_operand is None
               and link.precedence == row.precedence):
            symbols.append(self.advance().text)
            terms.append(self.parse_expr(link.right_precedence))
            nxt = self.peek()
            link = INFIX.get(nxt.text) if nxt.kind == "op" else None
        if len(symbols) == 1:
            return Binary(symbols[0], terms[0], terms[1], tok.col)
        return Series(tuple(symbols), tuple(terms), tok.col)

    def _operand(self, tok: Token, min_prec: int) -> Node:
        # A prefix operator of the table allowed at this level and its operand, or an atom
        # (prefix words of the property language come from parse_prefix).  Parentheses
        # and call arguments recurse straight into parse_expr: two frames per level.
        row = PREFIX.get(tok.text) if tok.kind in ("op", "kw") else None
        if row is not None and row.precedence >= min_prec:
            self.advance()
            return Unary(row.symbol, self.parse_expr(row.precedence), tok.col)
        if tok.kind == "op" and tok.text == "(":
            self.advance()
            if self.at(")"):
                self.fail(self.peek(), "empty parentheses", "tuples are not part of the language")
            node = self.parse_expr(P_OR)
            if self.at(","):
                self.fail(self.peek(), "unexpected `,`", "tuples are not part of the language")
            self.expect(")", "to close the `(`")
        elif tok.kind == "name" and self.peek(1).kind == "op" and self.peek(1).text == "(":
            func = self._function(tok)
            self.advance()
            self.expect("(", "after the function name")
            args: list[Node] = []
            if not self.at(")"):
                args.append(self.parse_expr(P_OR))
                while self.at(","):
                    self.advance()
                    args.append(self.parse_expr(P_OR))
            self.expect(")", f"to close the call of `{tok.text}`")
            node = self._call(tok, func, args)
        else:
            node = self._atom(tok)
        nxt = self.peek()
        if nxt.kind == "op" and nxt.text == "[":
            self.fail(nxt, "subscripts (`[...]`) are not allowed",
                      "lists and subscripts are not part of the language")
        if nxt.kind == "op" and nxt.text == "(":
            self.fail(nxt, "only the functions " + ", ".join(FUNCTIONS) + " can be called")
        return node

    def parse_prefix(self) -> Node | None:
        """Hook for prefix words at the level of ``not`` (``always``, ``eventually``...)."""
        return None

    def parse_infix(self, left: Node, min_prec: int) -> Node | None:
        """Hook for infix words not in the operator table (``until``); None: no such word."""
        return None

    def parse_special_call(self, tok: Token) -> Node | None:
        """Hook for keyword atoms such as ``in_mode(NAME)`` in properties."""
        return None

    def _atom(self, tok: Token) -> Node:
        if tok.kind == "num":
            self.advance()
            return Num(tok.value, tok.col)
        if tok.kind == "kw" and tok.text in ("true", "false"):
            self.advance()
            return Bool(tok.text == "true", tok.col)
        if tok.kind == "kw":
            special = self.parse_special_call(tok)
            if special is not None:
                return special
            if tok.text in TEMPORAL_KEYWORDS:
                self.fail(tok, f"`{tok.text}` is a temporal operator, allowed only in properties")
            self.unexpected(tok)
        if tok.kind == "name":
            self._check_name(tok)
            self.advance()
            return Name(tok.text, tok.col)
        self.unexpected(tok, expected="a number, a name or `(`")

    def _check_name(self, tok: Token) -> None:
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

    def _function(self, tok: Token) -> Operator:
        # The row of the function a name followed by `(` calls.
        self._check_name(tok)
        row = FUNCTION_ROWS.get(tok.text)
        if row is None:
            hint = did_you_mean(tok.text, FUNCTIONS) or "functions: " + ", ".join(FUNCTIONS)
            self.fail(tok, f"unknown function `{tok.text}`", hint)
        return row

    def _call(self, tok: Token, row: Operator, args: list[Node]) -> Node:
        lo, hi = row.arity
        if len(args) < lo or (hi is not None and len(args) > hi):
            want = f"{lo}" if lo == hi else (f"at least {lo}" if hi is None else f"{lo} to {hi}")
            plural = "" if want in ("1", "at least 1") else "s"
            self.fail(tok, f"`{row.symbol}` takes {want} argument{plural}, got {len(args)}")
        return Call(row.symbol, tuple(args), tok.col)


def shortened(text: str) -> str:
    """``text``, or its beginning and end when too long to quote whole in a message."""
    if len(text) <= _MAX_QUOTED:
        return text
    return f"{text[:_MAX_QUOTED - 40]} ... {text[-20:]}"


def input_error(text: str, problem: Problem, *, what: str, file: str | None,
                location: str | None) -> InputError:
    """The InputError for a :class:`Problem` in ``text``: message, column, hint."""
    loc = f"{location}, column {problem.col}" if location else f"column {problem.col}"
    return InputError(f"bad {what} `{shortened(text)}`: {problem.message} at column {problem.col}",
                      file=file, location=loc, hint=problem.hint)


def parse(text: str, *, file: str | None = None, location: str | None = None,
          what: str = "expression") -> Node:
    """Parse ``text`` into an AST; bad text raises InputError naming the column.

    The tree remembers ``file`` and ``location`` (:func:`~hybridverify.automata.expr.nodes.
    located`), so that its compiled closures name them when an evaluation fails.
    """
    if not isinstance(text, str):
        raise InputError(f"{what} must be text, got {type(text).__name__}", file=file,
                         location=location)
    if not text.strip():
        raise InputError(f"empty {what}", file=file, location=location,
                         hint="write a condition such as `x > 0`, or `true`")
    try:
        node = Parser(text).parse()
    except Problem as problem:
        raise input_error(text, problem, what=what, file=file, location=location) from None
    return located(node, file, location)
