"""Tokens of the expression language, reserved words, and the located problem type.

The operator symbols and words come from the operator table
(:mod:`hybridverify.automata.expr.operators`); anything outside the language (strings,
attribute access, ``=``, ``&&``...) is a :class:`Problem` naming the column and the fix.
"""

from __future__ import annotations

import keyword
import math
import re
from dataclasses import dataclass

from hybridverify.automata.expr.operators import FUNCTIONS, SYMBOLS, WORDS

__all__ = ["KEYWORDS", "TEMPORAL_KEYWORDS", "RESERVED", "Token", "Problem", "tokenize",
           "is_identifier"]

KEYWORDS = frozenset(WORDS | {"true", "false"})
#: Words of the property language (:mod:`hybridverify.automata.properties`); reserved everywhere.
TEMPORAL_KEYWORDS = frozenset({"always", "eventually", "until", "after", "enter", "in_mode"})
#: Names a file may not declare (as a variable, constant, event or quantity).
RESERVED = frozenset(KEYWORDS | TEMPORAL_KEYWORDS | set(FUNCTIONS) | {"t", "t_mode"}
                     | set(keyword.kwlist) | {"None", "True", "False"})

_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def is_identifier(name: str) -> bool:
    """True when ``name`` is a plain ASCII identifier that does not start with ``__``."""
    return bool(_IDENT.match(name)) and not name.startswith("__")


@dataclass(frozen=True)
class Token:
    kind: str  # "num", "name", "kw", "op", "end"
    text: str
    col: int
    value: float = 0.0


#: Punctuation of the grammar that is not an operator (calls, properties' bounds and `after:`).
_PUNCTUATION = ("(", ")", ",", "[", "]", ":")

_TOKEN_RE = re.compile(r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>""" + "|".join(re.escape(s) for s in SYMBOLS + _PUNCTUATION) + ")", re.VERBOSE)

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


class Problem(Exception):
    """A syntax or type problem at a column; turned into InputError by the public functions."""

    def __init__(self, col: int, message: str, hint: str | None = None) -> None:
        super().__init__(message)
        self.col = col
        self.message = message
        self.hint = hint


def tokenize(text: str) -> list[Token]:
    """Split ``text`` into tokens; anything outside the language is a :class:`Problem`."""
    tokens: list[Token] = []
    pos = 0
    words = KEYWORDS | TEMPORAL_KEYWORDS
    while pos < len(text):
        m = _TOKEN_RE.match(text, pos)
        if not m:
            ch = text[pos]
            msg, hint = _BAD_CHARS.get(ch, (f"unexpected character `{ch}`", None))
            if ch == "=" and text.startswith("=>", pos):
                msg, hint = "`=>` is not an operator", "write `>=`"
            raise Problem(pos + 1, msg, hint)
        kind = m.lastgroup
        tok_text = m.group()
        if kind == "num":
            value = float(tok_text)
            if not math.isfinite(value):
                raise Problem(pos + 1, f"number `{tok_text}` is out of range")
            tokens.append(Token("num", tok_text, pos + 1, value))
        elif kind == "name":
            if text.startswith(".", m.end()) and not text[m.end():m.end() + 2][1:].isdigit():
                raise Problem(m.end() + 1, f"attribute access (`{tok_text}.`) is not allowed",
                              "only plain names, numbers and operators")
            tokens.append(Token("kw" if tok_text in words else "name", tok_text, pos + 1))
        elif kind == "op":
            tokens.append(Token("op", tok_text, pos + 1))
        pos = m.end()
    tokens.append(Token("end", "", len(text) + 1))
    return tokens
