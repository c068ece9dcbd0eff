"""The expression language of guards, invariants, resets, ODE right-hand sides and predicates.

Guards label the edges of a hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23): an edge
(q_e, X_e, V_e, r_e, q_e^new) is enabled when the continuous state is inside X_e, and X_e is
written as an expression over named quantities (thesis section 2.2; the language is described
in docs/automata-format.md, "Expressions").  Text from a file is tokenized and parsed here into
a small tree; it is never passed to ``eval``, ``exec``, ``compile`` or ``ast.literal_eval``.

The package, one job per module:

- :mod:`~hybridverify.automata.expr.operators`: the operator table, one row per operator
  (precedence, arity, operand and result kinds, float and numpy implementations, STL
  robustness); every other module reads its operators from it, so adding one is one row;
- :mod:`~hybridverify.automata.expr.nodes`: the nodes (frozen dataclasses; a flat chain
  ``a + b - c`` is one :class:`Series`), printing, walks;
- :mod:`~hybridverify.automata.expr.lexer`: tokens, reserved words, the located problem;
- :mod:`~hybridverify.automata.expr.parser`: text to nodes, with a bound on nesting;
- :mod:`~hybridverify.automata.expr.typecheck`: numbers versus conditions;
- :mod:`~hybridverify.automata.expr.compiler`: nodes to closures (scalar, vector,
  robustness).

Why our own parser and not ``ast.parse(mode="eval")`` with a whitelist visitor: the two
languages differ where it matters.  Properties extend the grammar with ``always[0, 60] p``,
``p until[a, b] q`` and ``after EVENT: p``, which Python cannot parse (or parses as a
subscript and a call), so a hand-written parser would remain for them and the language would
have two parsers with two sets of columns and messages.  ``ast.parse`` accepts what we must
refuse and then explain (``x ^ 2``, ``a & b``, ``1_000``, ``0x10``, ``1j``, ``f"..."``,
``x if c else y``) and raises Python's own SyntaxError wording for the rest (``=``, ``&&``),
where our messages name the fix and the column.  It is itself not safe on deep input: it
raises RecursionError, MemoryError or "too many nested parentheses" depending on the Python
version, so the bound on nesting would still need a pre-scan.  The hand-written parser is one
precedence-climbing method driven by the operator table; it counts nesting as it descends and
refuses more than :data:`MAX_DEPTH` levels with a located InputError (exit 2 in the CLI), which
also bounds the recursion of every later pass; flat chains (``a - b - c ...``, comparisons,
``and``/``or``) are one n-ary node each, so their length is not nesting.

This module re-exports the public API, so ``from hybridverify.automata.expr import ...`` works
as it did when the engine was one module.
"""

from __future__ import annotations

from hybridverify.automata.expr.compiler import (
    Env, EvaluationError, Fn, compile_robustness, compile_scalar, compile_vector, evaluate,
    robustness,
)
from hybridverify.automata.expr.lexer import (
    KEYWORDS, RESERVED, TEMPORAL_KEYWORDS, Problem, Token, is_identifier, tokenize,
)
from hybridverify.automata.expr.nodes import (
    Binary, Bool, BoolOp, Call, Compare, Name, Node, Num, Series, Unary, depth_of, free_names,
    numbers_in, walk,
)
from hybridverify.automata.expr.operators import (
    ANY, BOOL, BOOL_ROBUSTNESS, FUNCTIONS, NUM, OPERATORS, Operator,
)
from hybridverify.automata.expr.parser import MAX_DEPTH, Parser, input_error, parse
from hybridverify.automata.expr.precedence import (
    P_AFTER, P_AND, P_ATOM, P_CMP, P_NOT, P_OR, P_POW, P_SUM, P_TERM, P_UNARY, P_UNTIL,
)
from hybridverify.automata.expr.typecheck import check_type, infer_type

# The names the property parser used when this was one module (hybridverify.automata.properties).
_Problem = Problem
_input_error = input_error

__all__ = [
    "BOOL_ROBUSTNESS", "FUNCTIONS", "RESERVED", "EvaluationError", "Node", "Num", "Bool", "Name",
    "Unary", "Binary", "Series", "Compare", "BoolOp", "Call", "Parser", "parse", "free_names",
    "numbers_in", "infer_type", "check_type", "compile_scalar", "compile_vector",
    "compile_robustness", "evaluate", "robustness", "walk", "is_identifier",
    "MAX_DEPTH", "OPERATORS", "Operator", "Problem", "Token", "tokenize", "input_error",
    "depth_of", "KEYWORDS", "TEMPORAL_KEYWORDS", "NUM", "BOOL", "ANY", "Env", "Fn",
    "P_AFTER", "P_OR", "P_AND", "P_UNTIL", "P_NOT", "P_CMP", "P_SUM", "P_TERM", "P_UNARY",
    "P_POW", "P_ATOM",
]
