"""The nodes of an expression: frozen dataclasses, their printing, and iterative walks.

An expression is a tree of :class:`Num`, :class:`Bool`, :class:`Name` leaves and operator
applications (:class:`Unary`, :class:`Binary`, :class:`Series`, :class:`Compare`,
:class:`BoolOp`, :class:`Call`) whose ``op``/``ops``/``func`` are keys of the operator table
(:mod:`hybridverify.automata.expr.operators`).  ``col`` is the 1-based source column; it takes
no part in equality.  The walks here use an explicit stack, so they never recurse.

Flat text gives a flat tree: a run of left-associative operators of one precedence level
(``a + b - c + ...``, ``a * b / c``) is one :class:`Series`, as a comparison chain is one
:class:`Compare` and ``a and b and c`` one :class:`BoolOp`.  So the depth of a tree is the
nesting of its text (parentheses, prefix operators, ``**``), which the parser bounds
(docs/automata-format.md, "Expressions"), and no pass recurses along a long chain.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import ClassVar

from hybridverify.automata.expr.operators import FUNCTION_ROWS, INFIX, PREFIX, Operator
from hybridverify.automata.expr.precedence import P_ATOM, P_CMP, P_UNARY

__all__ = [
    "Node", "Num", "Bool", "Name", "Unary", "Binary", "Series", "Compare", "BoolOp",
    "Call", "Source", "located", "source_of", "walk", "free_names", "numbers_in", "depth_of",
]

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

    @property
    def row(self) -> Operator:
        """The operator-table row of ``op``."""
        return PREFIX[self.op]

    def precedence(self) -> int:
        return PREFIX[self.op].precedence

    def children(self) -> tuple[Node, ...]:
        return (self.operand,)

    def to_text(self) -> str:
        row = PREFIX[self.op]
        space = " " if self.op.isalpha() else ""
        return self.op + space + _wrap(self.operand, row.precedence)


@dataclass(frozen=True)
class Binary(Node):
    op: str  # "+", "-", "*", "/", "**"
    left: Node
    right: Node
    col: int = field(default=0, compare=False, repr=False)

    @property
    def row(self) -> Operator:
        """The operator-table row of ``op``."""
        return INFIX[self.op]

    def precedence(self) -> int:
        return INFIX[self.op].precedence

    def children(self) -> tuple[Node, ...]:
        return (self.left, self.right)

    def to_text(self) -> str:
        row = INFIX[self.op]
        return (f"{_wrap(self.left, row.left_precedence)} {self.op} "
                f"{_wrap(self.right, row.right_precedence)}")


@dataclass(frozen=True)
class Series(Node):
    """``a + b - c``: two or more left-associative operators of one precedence level, flat.

    Means ``((a + b) - c)``, evaluated left to right; printed as that nested :class:`Binary`
    would be.  One operator alone is a :class:`Binary`.
    """

    ops: tuple[str, ...]
    operands: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)

    @property
    def rows(self) -> tuple[Operator, ...]:
        """The operator-table rows of ``ops``, one per operator, all of one precedence."""
        return tuple(INFIX[op] for op in self.ops)

    def precedence(self) -> int:
        return INFIX[self.ops[0]].precedence

    def children(self) -> tuple[Node, ...]:
        return self.operands

    def to_text(self) -> str:
        row = INFIX[self.ops[0]]
        parts = [_wrap(self.operands[0], row.left_precedence)]
        for op, operand in zip(self.ops, self.operands[1:]):
            parts += [op, _wrap(operand, row.right_precedence)]
        return " ".join(parts)


@dataclass(frozen=True)
class Compare(Node):
    ops: tuple[str, ...]
    operands: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_CMP

    @property
    def rows(self) -> tuple[Operator, ...]:
        """The operator-table rows of ``ops``, one per link of the chain."""
        return tuple(INFIX[op] for op in self.ops)

    def children(self) -> tuple[Node, ...]:
        return self.operands

    def to_text(self) -> str:
        inner = INFIX[self.ops[0]].right_precedence  # comparisons do not nest unparenthesised
        parts = [_wrap(self.operands[0], inner)]
        for op, operand in zip(self.ops, self.operands[1:]):
            parts += [op, _wrap(operand, inner)]
        return " ".join(parts)


@dataclass(frozen=True)
class BoolOp(Node):
    op: str  # "and", "or"
    operands: tuple[Node, ...]
    col: int = field(default=0, compare=False, repr=False)

    @property
    def row(self) -> Operator:
        """The operator-table row of ``op``."""
        return INFIX[self.op]

    def precedence(self) -> int:
        return INFIX[self.op].precedence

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

    @property
    def row(self) -> Operator:
        """The operator-table row of the function."""
        return FUNCTION_ROWS[self.func]

    def children(self) -> tuple[Node, ...]:
        return self.args

    def to_text(self) -> str:
        return f"{self.func}({', '.join(a.to_text() for a in self.args)})"


@dataclass(frozen=True)
class Source:
    """Where the text of an expression was written: the file and the place in it (the TOML
    table and key, the line), as given to :func:`~hybridverify.automata.expr.parse`."""

    file: str | None
    location: str | None


def located(node: Node, file: str | None, location: str | None) -> Node:
    """``node`` itself, remembering that its text comes from ``file`` at ``location``.

    Kept as an attribute outside the fields (no part in equality, printing or hashing, and
    pickled with the node), so that an expression failing at run time names its place.
    """
    if file is not None or location is not None:
        object.__setattr__(node, "_source", Source(file, location))
    return node


def source_of(node: Node) -> Source | None:
    """Where ``node``'s text was written (:func:`located`), or None when not known."""
    return getattr(node, "_source", None)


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


def depth_of(node: Node, limit: int | None = None) -> tuple[int, Node]:
    """Depth of the tree (a leaf is 1) and its deepest node; stops early beyond ``limit``.

    A :class:`Series`, :class:`Compare` or :class:`BoolOp` is one level however many
    operands it has, so this is the nesting of the text the tree was parsed from.
    """
    deepest, deepest_node = 0, node
    stack = [(node, 1)]
    while stack:
        n, d = stack.pop()
        if d > deepest:
            deepest, deepest_node = d, n
            if limit is not None and d > limit:
                break
        stack.extend((c, d + 1) for c in n.children())
    return deepest, deepest_node
