"""The type checker: every operand has the kind its operator's table row asks for.

Kinds are ``"number"``, ``"boolean"`` and ``"any"`` (a name whose kind is not declared).  A
guard must be a condition, an ODE right-hand side a number (docs/automata-format.md,
"Expressions").  Problems name the column of the offending operand.
"""

from __future__ import annotations

from collections.abc import Mapping

from hybridverify.automata.expr.lexer import Problem
from hybridverify.automata.expr.nodes import Bool, Compare, Name, Node, Num, Series
from hybridverify.automata.expr.operators import ANY, BOOL, NUM, SAME
from hybridverify.automata.expr.parser import input_error
from hybridverify.errors import InputError

__all__ = ["NUM", "BOOL", "ANY", "infer_type", "check_type"]


def _kind(node: Node, types: Mapping[str, str]) -> str:
    # Recursive, at most one frame per level of a tree the parser accepted (MAX_DEPTH).
    if isinstance(node, Num):
        return NUM
    if isinstance(node, Bool):
        return BOOL
    if isinstance(node, Name):
        return types.get(node.id, ANY)
    if isinstance(node, Compare):
        kinds = [_kind(o, types) for o in node.operands]
        for i, row in enumerate(node.rows):
            a, b = kinds[i], kinds[i + 1]
            if row.operands == SAME:
                if ANY not in (a, b) and a != b:
                    raise Problem(node.col, f"`{row.symbol}` compares a {a} with a {b}")
            else:
                for side, kind in ((node.operands[i], a), (node.operands[i + 1], b)):
                    _need(node, side, kind, row.operands, row.label)
        return BOOL
    if isinstance(node, Series):
        # Each operand against the operator before it (the first against the first), in the
        # order the nested Binary form checks them.
        rows = node.rows
        for i, operand in enumerate(node.operands):
            row = rows[max(i - 1, 0)]
            _need(node, operand, _kind(operand, types), row.operands, row.label)
        return rows[0].result
    row = getattr(node, "row", None)
    if row is None:
        raise Problem(getattr(node, "col", 0), f"`{node}` is not an expression of this language")
    for operand in node.children():
        _need(node, operand, _kind(operand, types), row.operands, row.label)
    return row.result


def _need(parent: Node, child: Node, kind: str, want: str, what: str) -> None:
    if kind in (want, ANY):
        return
    col = getattr(child, "col", 0) or getattr(parent, "col", 0)
    if want == NUM:
        raise Problem(col, f"{what} needs numbers, but `{child}` is a condition")
    raise Problem(col, f"{what} needs conditions, but `{child}` is a number",
                  f"compare it, e.g. `{child} > 0`")


def infer_type(node: Node, types: Mapping[str, str]) -> str:
    """``"number"``, ``"boolean"`` or ``"any"``; raises ValueError on a type mismatch.

    ``types`` maps names to ``"number"`` or ``"boolean"``; unknown names are ``"any"``.
    """
    try:
        return _kind(node, types)
    except Problem as problem:
        raise ValueError(f"{problem.message} (column {problem.col})") from None


def check_type(node: Node, expected: str, types: Mapping[str, str], *, text: str | None = None,
               file: str | None = None, location: str | None = None,
               what: str = "expression") -> str:
    """Check ``node`` is well typed and of kind ``expected`` (``"number"``/``"boolean"``).

    Raises InputError with the column of the offending operand.
    """
    text = text if text is not None else node.to_text()
    try:
        kind = _kind(node, types)
    except Problem as problem:
        raise input_error(text, problem, what=what, file=file, location=location) from None
    if kind not in (expected, ANY):
        if expected == BOOL:
            raise InputError(f"{what} `{text}` must be a condition (true or false), but it is "
                             "a number", file=file, location=location,
                             hint=f"compare it, e.g. `{text} > 0`")
        raise InputError(f"{what} `{text}` must be a number, but it is a condition",
                         file=file, location=location)
    return kind
