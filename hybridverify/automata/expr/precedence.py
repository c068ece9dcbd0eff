"""Precedence levels of the expression and property languages, lowest binding first.

Shared by the operator table, the parser and the printer; ``P_UNTIL`` and ``P_AFTER`` belong
to the property language (:mod:`hybridverify.automata.properties`).
"""

from __future__ import annotations

__all__ = ["P_AFTER", "P_OR", "P_AND", "P_UNTIL", "P_NOT", "P_CMP", "P_SUM", "P_TERM",
           "P_UNARY", "P_POW", "P_ATOM"]

P_AFTER, P_OR, P_AND, P_UNTIL, P_NOT, P_CMP, P_SUM, P_TERM, P_UNARY, P_POW, P_ATOM = range(11)
