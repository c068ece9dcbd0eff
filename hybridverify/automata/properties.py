"""Temporal properties over a trace: three-valued verdicts and STL robustness margins.

The property language is the expression language of :mod:`hybridverify.automata.expr`
extended with (temporal operators bind like ``not``; ``after`` extends to the end)::

    always φ              always[a, b] φ            φ holds at every time of the window
    eventually φ          eventually[a, b] φ        φ holds at some time of the window
    φ until ψ             φ until[a, b] ψ           ψ holds at some time of the window and φ
                                                    holds at every time before it
    after EVENT: φ                                  φ holds at every occurrence of EVENT
    in_mode(MODE)                                   the run is in MODE

Windows are relative to the time the operator is evaluated at; ``[a, b]`` are seconds with
0 <= a <= b (``inf`` allowed for b); no bounds means [0, inf).  EVENT is an input event name
(``after abort_cmd: ...``: every time the command was *received*, accepted or ignored) or
``enter(MODE)`` (every entry into MODE, including the initial one).  ``after`` may only be the
outermost operator of a property.  Write ``always (p and q)``: ``always p and q`` means
``(always p) and q``.

Semantics on a finite trace (trace points at samples, events and both sides of each jump):

- A trace that ended in a terminal mode is **complete**: the run is over, windows are simply
  cut at its end.  A trace cut at ``t_final`` (or stopped by the Zeno guard) is
  **incomplete**: what happens after its end is *unknown*, and the Kleene three-valued logic
  (true > unknown > false; ``and`` = min, ``or`` = max, ``not`` = negation) carries that
  through.  So on an incomplete trace ``eventually φ`` with no witness is ``unknown``, and an
  unbounded ``always φ`` with no counterexample is ``unknown`` too; ``always[0, 60] φ`` is
  decided when the trace reaches t = 60.  Nothing unknown is rounded to holds.
- ``after EVENT: φ`` with no occurrence of EVENT is **vacuously true**: verdict ``holds`` with
  ``vacuous = True`` and no margin (a check that needs the event to happen says so with a
  separate property such as ``eventually in_mode(abort_escape)``).
- The margin is the STL robustness of the formula at t = 0 (min over occurrences for
  ``after``): predicates as in :func:`hybridverify.automata.expr.compile_robustness` (metres,
  seconds... in the units of the predicate), ``always`` = min, ``eventually`` = max over the
  window, ``until`` = max over j of min(ψ(t_j), min of φ before t_j).  Its sign agrees with a
  decided verdict (zero on a boundary).  It is None when the verdict is unknown or vacuous.
- Between samples: when the trace states what its quantities do between its points
  (``Trace.between``: slopes and curvature bounds, rate bounds, steady quantities; or the older
  ``Trace.rate_bounds``), a formula that holds at the trace points is judged again with, in
  every sample interval, a point where each predicate takes the worst value the bounds allow
  (:mod:`hybridverify.automata.between_samples`: a second-order Hermite bound, a first-order
  one, or none; lowest where the formula needs it high, highest under a ``not``).  It
  ``holds`` only when the margin stays positive that way (the margin is then that smaller,
  bounded one); otherwise it is ``unknown``, with the sampled and the bounded margin and the
  names without a bound in the reason.  A sampled violation or unknown stands (a sample is a
  real point of the run).  Without bounds the trace is judged at its points only.  Every
  result's ``between_samples`` note says which bound each quantity got and what it assumes.
- A violation comes with a counterexample: the trace point that decides it (the first
  violating point of an ``always``, the point of closest approach of a failed
  ``eventually``), with its time, mode, state and quantities.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from hybridverify.automata.expr import (
    P_AFTER, P_ATOM, P_NOT, P_UNTIL, Bool, BoolOp, Call, Compare, EvaluationError, Node, Parser,
    Token, Unary,
    _input_error, _Problem, check_type, compile_robustness, compile_vector, free_names, walk,
)
from hybridverify.automata.between_samples import PredicateBounds
from hybridverify.automata.model import Automaton, Case, Property
from hybridverify.automata.trace import Trace
from hybridverify.errors import InputError, did_you_mean
from hybridverify.verdicts import Status

__all__ = ["Always", "Eventually", "Until", "After", "EventRef", "InMode", "parse_formula",
           "check_formula", "Counterexample", "PropertyResult", "evaluate",
           "evaluate_properties"]

_EPS = 1e-9


def _bounds_text(bounds: tuple[float, float] | None) -> str:
    if bounds is None:
        return ""
    return "[" + ", ".join(_fmt_bound(v) for v in bounds) + "]"


def _fmt_bound(v: float) -> str:
    if math.isinf(v):
        return "inf"
    return str(int(v)) if v == int(v) else repr(v)


@dataclass(frozen=True)
class Always(Node):
    body: Node
    bounds: tuple[float, float] | None = None
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_NOT

    def children(self) -> tuple[Node, ...]:
        return (self.body,)

    def to_text(self) -> str:
        return f"always{_bounds_text(self.bounds)} {_paren(self.body, P_NOT)}"


@dataclass(frozen=True)
class Eventually(Node):
    body: Node
    bounds: tuple[float, float] | None = None
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_NOT

    def children(self) -> tuple[Node, ...]:
        return (self.body,)

    def to_text(self) -> str:
        return f"eventually{_bounds_text(self.bounds)} {_paren(self.body, P_NOT)}"


@dataclass(frozen=True)
class Until(Node):
    left: Node
    right: Node
    bounds: tuple[float, float] | None = None
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_UNTIL

    def children(self) -> tuple[Node, ...]:
        return (self.left, self.right)

    def to_text(self) -> str:
        return (f"{_paren(self.left, P_NOT)} until{_bounds_text(self.bounds)} "
                f"{_paren(self.right, P_NOT)}")


@dataclass(frozen=True)
class EventRef:
    kind: str  # "event" or "enter"
    name: str

    def to_text(self) -> str:
        return f"enter({self.name})" if self.kind == "enter" else self.name


@dataclass(frozen=True)
class After(Node):
    event: EventRef
    body: Node
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_AFTER

    def children(self) -> tuple[Node, ...]:
        return (self.body,)

    def to_text(self) -> str:
        return f"after {self.event.to_text()}: {self.body.to_text()}"


@dataclass(frozen=True)
class InMode(Node):
    mode: str
    col: int = field(default=0, compare=False, repr=False)
    prec: ClassVar[int] = P_ATOM

    def to_text(self) -> str:
        return f"in_mode({self.mode})"


_TEMPORAL = (Always, Eventually, Until, After)


def _paren(node: Node, min_prec: int) -> str:
    text = node.to_text()
    return f"({text})" if node.precedence() < min_prec else text


# ------------------------------------------------------------------------------------ parser

class FormulaParser(Parser):
    """The expression grammar plus ``always``, ``eventually``, ``until``, ``after``, ``in_mode``.

    ::

        and_expr   := until_expr ("and" until_expr)*
        until_expr := not_expr ("until" bounds? not_expr)?
        not_expr   := "not" not_expr | ("always" | "eventually") bounds? not_expr
                    | "after" event ":" or_expr | comparison
        bounds     := "[" NUMBER "," (NUMBER | "inf") "]"
        event      := NAME | "enter" "(" NAME ")"
        atom       := ... | "in_mode" "(" NAME ")"
    """

    def parse_infix(self, left: Node, min_prec: int) -> Node | None:
        if not self.at("until") or min_prec > P_UNTIL:
            return None
        tok = self.advance()
        bounds = self.parse_bounds()
        right = self.parse_not()
        if self.at("until"):
            self.fail(self.peek(), "`until` does not chain", "add parentheses")
        return Until(left, right, bounds, tok.col)

    def parse_prefix(self) -> Node | None:
        tok = self.peek()
        if self.at("always") or self.at("eventually"):
            self.advance()
            bounds = self.parse_bounds()
            body = self.parse_not()
            cls = Always if tok.text == "always" else Eventually
            return cls(body, bounds, tok.col)
        if self.at("after"):
            self.advance()
            event = self.parse_event()
            self.expect(":", "after the event of `after`")
            return After(event, self.parse_or(), tok.col)
        return None

    def parse_bounds(self) -> tuple[float, float] | None:
        if not self.at("["):
            return None
        self.advance()
        lo = self._bound()
        self.expect(",", "between the two time bounds")
        hi = self._bound()
        self.expect("]", "to close the time bounds")
        if math.isinf(lo) or lo > hi:
            self.fail(self.peek(), f"time bounds [{lo:g}, {hi:g}] are inverted or empty",
                      "write [a, b] with 0 <= a <= b")
        return (lo, hi)

    def _bound(self) -> float:
        tok = self.peek()
        if tok.kind == "num":
            self.advance()
            return tok.value
        if tok.kind == "name" and tok.text == "inf":
            self.advance()
            return math.inf
        if tok.kind == "op" and tok.text == "-":
            self.fail(tok, "time bounds cannot be negative")
        self.unexpected(tok, expected="a time bound (seconds)")

    def parse_event(self) -> EventRef:
        tok = self.peek()
        if self.at("enter"):
            self.advance()
            self.expect("(", "after `enter`")
            name = self._mode_name()
            self.expect(")", "to close `enter(`")
            return EventRef("enter", name)
        if tok.kind == "name":
            self.advance()
            return EventRef("event", tok.text)
        self.unexpected(tok, expected="an event name or `enter(MODE)`")

    def _mode_name(self) -> str:
        tok = self.peek()
        if tok.kind != "name":
            self.unexpected(tok, expected="a mode name")
        self.advance()
        return tok.text

    def parse_special_call(self, tok: Token) -> Node | None:
        if tok.text == "in_mode":
            self.advance()
            self.expect("(", "after `in_mode`")
            name = self._mode_name()
            self.expect(")", "to close `in_mode(`")
            return InMode(name, tok.col)
        if tok.text == "enter":
            self.fail(tok, "`enter(MODE)` can only follow `after`",
                      "write `after enter(MODE): ...`, or use `in_mode(MODE)`")
        return None


def parse_formula(text: str, *, file: str | None = None, location: str | None = None) -> Node:
    """Parse a property formula; bad text raises InputError naming the column."""
    if not isinstance(text, str) or not text.strip():
        raise InputError("empty or non-text property formula", file=file, location=location,
                         hint="write e.g. `always not in_safety_zone`")
    try:
        node = FormulaParser(text).parse()
    except _Problem as problem:
        raise _input_error(text, problem, what="property", file=file, location=location) from None
    for n in walk(node):
        if isinstance(n, After) and n is not node:
            raise InputError(f"bad property `{text}`: `after` must be the outermost operator",
                             file=file, location=location,
                             hint="write `after EVENT: ...` at the start of the property")
    return node


def _is_structural(node: Node) -> bool:
    return isinstance(node, _TEMPORAL) or (
        isinstance(node, (BoolOp, Unary)) and any(isinstance(n, _TEMPORAL) for n in walk(node)))


def check_formula(node: Node, types: Mapping[str, str], *, events: Collection[str],
                  modes: Collection[str], known: Collection[str] | None = None,
                  text: str | None = None, file: str | None = None,
                  location: str | None = None) -> None:
    """Check names, event and mode references and types of a parsed formula (InputError)."""
    text = text if text is not None else node.to_text()
    if known is not None:
        for name in sorted(free_names(node)):
            if name not in known:
                raise InputError(f"property `{text}` uses unknown name `{name}`", file=file,
                                 location=location, hint=did_you_mean(name, known))
    for n in walk(node):
        if isinstance(n, After):
            ev = n.event
            if ev.kind == "event" and ev.name not in events:
                raise InputError(f"property `{text}`: `after {ev.name}` names no declared event",
                                 file=file, location=location,
                                 hint=did_you_mean(ev.name, events) or
                                 "declare it in [automaton] events, or use `enter(MODE)`")
            if ev.kind == "enter" and ev.name not in modes:
                raise InputError(f"property `{text}`: `enter({ev.name})` names no mode",
                                 file=file, location=location, hint=did_you_mean(ev.name, modes))
        if isinstance(n, InMode) and n.mode not in modes:
            raise InputError(f"property `{text}`: `in_mode({n.mode})` names no mode", file=file,
                             location=location, hint=did_you_mean(n.mode, modes))
    _check_structure(node, types, text, file, location)


def _check_structure(node: Node, types: Mapping[str, str], text: str, file: str | None,
                     location: str | None) -> None:
    if _is_structural(node):
        for child in node.children():
            _check_structure(child, types, text, file, location)
        return
    for n in walk(node):
        if isinstance(n, _TEMPORAL):
            raise InputError(f"bad property `{text}`: a temporal operator is used inside an "
                             "arithmetic expression or comparison", file=file, location=location,
                             hint="temporal operators combine only with and, or, not")
    check_type(_strip_modes(node), "boolean", types, text=text, file=file, location=location,
               what="property")


def _strip_modes(node: Node) -> Node:
    # in_mode(...) is a boolean atom: type-check a predicate with it replaced by `true`.
    if isinstance(node, InMode):
        return Bool(True, node.col)
    if isinstance(node, Unary):
        return Unary(node.op, _strip_modes(node.operand), node.col)
    if isinstance(node, BoolOp):
        return BoolOp(node.op, tuple(_strip_modes(o) for o in node.operands), node.col)
    if isinstance(node, Compare):
        return Compare(node.ops, tuple(_strip_modes(o) for o in node.operands), node.col)
    if isinstance(node, Call):
        return Call(node.func, tuple(_strip_modes(a) for a in node.args), node.col)
    return node


# --------------------------------------------------------------------------------- results

@dataclass(frozen=True)
class Counterexample:
    """The trace point that decides a violation."""

    time: float
    mode: str
    state: np.ndarray
    values: Mapping[str, Any]
    index: int

    def to_dict(self) -> dict[str, Any]:
        return {"time": self.time, "mode": self.mode,
                "state": [float(v) for v in self.state],
                "values": {k: _json(v) for k, v in sorted(self.values.items())}}


@dataclass(frozen=True)
class PropertyResult:
    """Status (holds / violated / unknown), margin (robustness) and explanation."""

    name: str
    formula: str
    status: Status
    margin: float | None
    reason: str
    counterexample: Counterexample | None = None
    vacuous: bool = False
    expected: Status = Status.HOLDS
    #: how the verdict covers the time between the trace samples: the bound kind of each
    #: quantity it reads and what the bounds assume (None: judged at the samples only)
    between_samples: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "status", Status(self.status))
        object.__setattr__(self, "expected", Status(self.expected))


    @property
    def as_expected(self) -> bool:
        return self.status == self.expected

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "formula": self.formula, "verdict": self.status,
                "margin": self.margin, "reason": self.reason, "vacuous": self.vacuous,
                "expected": self.expected, "between_samples": self.between_samples,
                "counterexample": self.counterexample.to_dict() if self.counterexample else None}


def _json(v: Any) -> Any:
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    v = float(v)
    return v if math.isfinite(v) else None


# ------------------------------------------------------------------------------ evaluation

class _RangeTable:
    """Range-min or range-max queries over an array (sparse table, vectorised queries)."""

    def __init__(self, arr: np.ndarray, fn: Any, empty: float) -> None:
        self.fn, self.empty = fn, empty
        n = len(arr)
        levels = [np.asarray(arr, dtype=float)]
        width = 1
        while 2 * width <= n:
            prev = levels[-1]
            nxt = np.full(n, empty)
            nxt[: n - 2 * width + 1] = fn(prev[: n - 2 * width + 1],
                                          prev[width: n - width + 1])
            levels.append(nxt)
            width *= 2
        self.table = np.vstack(levels) if n else np.zeros((1, 0))

    def query(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        out = np.full(lo.shape, self.empty, dtype=float)
        length = hi - lo
        ok = length > 0
        if np.any(ok):
            k = np.floor(np.log2(length[ok])).astype(int)
            a = self.table[k, lo[ok]]
            b = self.table[k, hi[ok] - (1 << k)]
            out[ok] = self.fn(a, b)
        return out


class _Evaluator:
    def __init__(self, trace: Trace) -> None:
        self.trace = trace
        self.times = np.asarray(trace.times, dtype=float)
        self.n = len(self.times)
        self.complete = trace.complete
        self.t_end = float(self.times[-1]) if self.n else 0.0
        self.env = trace.env()
        self.aliases = dict(trace.robustness_aliases)
        self.cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def sig(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        hit = self.cache.get(id(node))
        if hit is None:
            hit = self._sig(node)
            self.cache[id(node)] = hit
        return hit

    def _full(self, value: Any, dtype: Any) -> np.ndarray:
        return np.broadcast_to(np.asarray(value, dtype=dtype), (self.n,)).copy()

    def _sig(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(node, InMode):
            idx = self.trace.mode_names.index(node.mode)
            val = np.where(self.trace.mode_index == idx, 1.0, -1.0)
            return val, val.copy()
        if isinstance(node, Unary) and node.op == "not" and _is_structural(node):
            v, r = self.sig(node.operand)
            return -v, -r
        if isinstance(node, BoolOp) and _is_structural(node):
            sigs = [self.sig(o) for o in node.operands]
            red = np.minimum if node.op == "and" else np.maximum
            v, r = sigs[0]
            for v2, r2 in sigs[1:]:
                v, r = red(v, v2), red(r, r2)
            return v, r
        if isinstance(node, (Always, Eventually)):
            return self._window_op(node)
        if isinstance(node, Until):
            return self._until(node)
        if isinstance(node, After):
            raise ValueError("`after` is only allowed as the outermost operator")
        return self._predicate(node)

    def _predicate(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        if any(isinstance(n, InMode) for n in walk(node)):
            return self._predicate_with_modes(node)
        b = self._full(compile_vector(node)(self.env), bool)
        r = self._full(compile_robustness(node, self.aliases)(self.env), float)
        return np.where(b, 1.0, -1.0), r

    def _predicate_with_modes(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        # in_mode inside a predicate: evaluate its boolean structure here.
        if isinstance(node, InMode):
            return self._sig(node)
        if isinstance(node, Unary) and node.op == "not":
            v, r = self._predicate_with_modes(node.operand)
            return -v, -r
        if isinstance(node, BoolOp):
            red = np.minimum if node.op == "and" else np.maximum
            sigs = [self._predicate_with_modes(o) for o in node.operands]
            v, r = sigs[0]
            for v2, r2 in sigs[1:]:
                v, r = red(v, v2), red(r, r2)
            return v, r
        return self._predicate(node)

    def windows(self, bounds: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray,
                                                                     np.ndarray]:
        a, b = bounds if bounds is not None else (0.0, math.inf)
        t = self.times
        lo = np.searchsorted(t, t + a - _EPS, side="left")
        hi = (np.full(self.n, self.n) if math.isinf(b)
              else np.searchsorted(t, t + b + _EPS, side="right"))
        trunc = (t + b > self.t_end + _EPS) if not self.complete else np.zeros(self.n, bool)
        return lo, hi, trunc

    def _window_op(self, node: Always | Eventually) -> tuple[np.ndarray, np.ndarray]:
        v, r = self.sig(node.body)
        lo, hi, trunc = self.windows(node.bounds)
        if isinstance(node, Always):
            val = _RangeTable(v, np.minimum, 1.0).query(lo, hi)
            rob = _RangeTable(r, np.minimum, math.inf).query(lo, hi)
            val = np.where(trunc, np.minimum(val, 0.0), val)
        else:
            val = _RangeTable(v, np.maximum, -1.0).query(lo, hi)
            rob = _RangeTable(r, np.maximum, -math.inf).query(lo, hi)
            val = np.where(trunc, np.maximum(val, 0.0), val)
        return val, rob

    def _until(self, node: Until) -> tuple[np.ndarray, np.ndarray]:
        pv, pr = self.sig(node.left)
        qv, qr = self.sig(node.right)
        n = self.n
        beyond = 0.0 if not self.complete else -1.0
        if node.bounds is None or (node.bounds[0] == 0 and math.isinf(node.bounds[1])):
            val = np.empty(n)
            rob = np.empty(n)
            nv, nr = beyond, -math.inf
            for i in range(n - 1, -1, -1):
                nv = max(qv[i], min(pv[i], nv))
                nr = max(qr[i], min(pr[i], nr))
                val[i], rob[i] = nv, nr
            return val, rob
        lo, hi, trunc = self.windows(node.bounds)
        # the witness lies at or after the point itself: with a = 0 the window also starts at
        # an earlier point of the same time (the other side of a jump), which is not "after"
        lo = np.maximum(lo, np.arange(n))
        val = np.full(n, -1.0)
        rob = np.full(n, -math.inf)
        suffix_min = np.minimum.accumulate(pv[::-1])[::-1] if n else pv
        for i in range(n):
            end = max(hi[i], i)
            cmv = np.concatenate(([1.0], np.minimum.accumulate(pv[i:end])))
            cmr = np.concatenate(([math.inf], np.minimum.accumulate(pr[i:end])))
            if hi[i] > lo[i]:
                js = np.arange(lo[i], hi[i])
                val[i] = np.max(np.minimum(qv[js], cmv[js - i]))
                rob[i] = np.max(np.minimum(qr[js], cmr[js - i]))
            if trunc[i]:
                val[i] = max(val[i], min(0.0, suffix_min[i]))
        return val, rob

    # counterexample location
    def witness(self, node: Node, i: int) -> int:
        if isinstance(node, BoolOp) and _is_structural(node):
            vals = [(self.sig(o), o) for o in node.operands]
            if node.op == "and":
                for (v, _), o in vals:
                    if v[i] < 0:
                        return self.witness(o, i)
            else:
                best = max(vals, key=lambda s: s[0][1][i])
                return self.witness(best[1], i)
            return i
        if isinstance(node, Always):
            v, _ = self.sig(node.body)
            lo, hi, _t = self.windows(node.bounds)
            bad = np.nonzero(v[lo[i]:hi[i]] < 0)[0]
            return self.witness(node.body, int(lo[i] + bad[0])) if len(bad) else i
        if isinstance(node, Eventually):
            _, r = self.sig(node.body)
            lo, hi, _t = self.windows(node.bounds)
            return int(lo[i] + np.argmax(r[lo[i]:hi[i]])) if hi[i] > lo[i] else i
        if isinstance(node, Until):
            pv, _ = self.sig(node.left)
            bad = np.nonzero(pv[i:] < 0)[0]
            return int(i + bad[0]) if len(bad) else i
        return i


def _polarities(node: Node, sign: int = 1, out: dict[int, int] | None = None) -> dict[int, int]:
    """id(predicate or in_mode node) -> +1 where the formula needs it high, -1 under a `not`."""
    out = {} if out is None else out
    if isinstance(node, Unary) and node.op == "not" and _is_structural(node):
        _polarities(node.operand, -sign, out)
    elif isinstance(node, (Always, Eventually, Until, After)) or (
            isinstance(node, BoolOp) and _is_structural(node)):
        for child in node.children():
            _polarities(child, sign, out)
    else:
        out[id(node)] = sign
    return out


class _BetweenSamples(_Evaluator):
    """The signals on the trace points plus one point inside every sample interval (at its
    middle), where each predicate takes the worst value its rate bound allows."""

    def __init__(self, trace: Trace, body: Node) -> None:
        super().__init__(trace)
        self.samples = _Evaluator(trace)
        t = self.samples.times
        self.dt = np.diff(t)
        inner = self.dt > 0                              # equal times: the two sides of a jump
        self.pos = np.arange(len(t)) + np.concatenate(([0], np.cumsum(inner)))
        self.inner = np.nonzero(inner)[0]
        self.n = len(t) + len(self.inner)
        self.times = np.empty(self.n)
        self.times[self.pos] = t
        self.times[self.pos[self.inner] + 1] = t[self.inner] + 0.5 * self.dt[self.inner]
        self.polarity = _polarities(body)
        self.bounds = PredicateBounds(trace, self.aliases, self.dt, steady=(InMode,),
                                      sampled=lambda node: self.samples.sig(node)[1])

    def _sig(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        if isinstance(node, InMode):
            return self._worst(node)
        return super()._sig(node)

    def _predicate(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        return self._worst(node)

    def _worst(self, node: Node) -> tuple[np.ndarray, np.ndarray]:
        v, r = self.samples.sig(node)
        lower, upper = self.bounds.bounds(node, r)
        sign = self.polarity.get(id(node), 1)
        worst = (lower if sign > 0 else upper)[self.inner]
        val = np.empty(self.n)
        rob = np.empty(self.n)
        val[self.pos], rob[self.pos] = v, r
        rob[self.pos[self.inner] + 1] = worst
        # the truth there: only what the bound guarantees (true only when surely positive)
        val[self.pos[self.inner] + 1] = (np.where(worst > 0, 1.0, -1.0) if sign > 0
                                          else np.where(worst < 0, -1.0, 1.0))
        return val, rob

    def note(self) -> str:
        """The bound kind of each quantity read, and what the bounds assume."""
        kinds: dict[str, list[str]] = {}
        for name, kind in sorted(self.bounds.kinds.items()):
            kinds.setdefault(kind, []).append(name)
        for text in sorted(self.bounds.missing - set(self.bounds.kinds)):
            kinds.setdefault("none", []).append(text)
        order = ("second-order", "first-order", "steady", "none")
        parts = [f"{k} ({', '.join(kinds[k])})" for k in order if k in kinds]
        between = self.trace.between
        assumes = between.assumes if between is not None and between.assumes else (
            "the stated rate bounds hold over each interval")
        return ("bounds between samples: " + ("; ".join(parts) or "none needed")
                + f". Assumes: {assumes}")


def _between_samples(trace: Trace, body: Node, indices: list[int],
                     sampled: float) -> tuple[bool, float | None, str, str]:
    """Judge a formula that holds at the samples between them too:
    (holds, margin, reason, note)."""
    ev = _BetweenSamples(trace, body)
    v, r = ev.sig(body)
    at = [int(ev.pos[i]) for i in indices]
    margin = float(min(r[i] for i in at))
    note = ev.note()
    if min(float(v[i]) for i in at) > 0 and margin > 0:
        return True, margin, ("holds on the trace and between its samples (margin "
                              f"{sampled:.6g} at the samples, {margin:.6g} with the bounds)"), note
    bound = f"{margin:.6g}" if math.isfinite(margin) else "-inf"
    missing = sorted(ev.bounds.missing)
    why = (f"; no rate bound for {', '.join(f'`{n}`' for n in missing)}"
           if missing else "")
    return False, None, (f"holds at the samples (margin {sampled:.6g}) but not surely between "
                         f"them: with the bounds the margin can fall to {bound}{why}"
                         f"{_switch_note(body)}"), note


def _switch_note(body: Node) -> str:
    """A hint when an `until` switches from a condition to its negation: its dense-time
    robustness is 0 at the crossing, whatever the bound (docs/automata-format.md)."""
    for n in walk(body):
        if isinstance(n, Until):
            left = n.left.to_text()
            if any(isinstance(m, Unary) and m.op == "not" and m.operand.to_text() == left
                   for m in walk(n.right)):
                return (f"; `{left}` until its negation has robustness 0 in dense time (both "
                        "are 0 at the crossing), so only the sampling gave it a margin")
    return ""


def _occurrences(trace: Trace, ref: EventRef) -> list[int]:
    if ref.kind == "event":
        return [e.index for e in trace.events if e.name == ref.name]
    out = [j.index for j in trace.jumps if j.target == ref.name]
    if len(trace) and trace.mode_names[int(trace.mode_index[0])] == ref.name and 0 not in out:
        out.insert(0, 0)
    return out


def _counterexample(trace: Trace, index: int) -> Counterexample:
    p = trace.point(index)
    return Counterexample(p["time"], p["mode"], p["state"], p["quantities"], index)


def evaluate(formula: Node | str | Property, trace: Trace, *, name: str | None = None,
             expected: Status | None = None) -> PropertyResult:
    """Status and margin of a formula (or a :class:`Property`) on a trace."""
    if isinstance(formula, Property):
        node, text = formula.formula, formula.text
        name = name or formula.name
        expected = expected or formula.expect
    elif isinstance(formula, str):
        node, text = parse_formula(formula), formula
    else:
        node, text = formula, formula.to_text()
    name = name or text
    expected = Status(expected or Status.HOLDS)
    if len(trace) == 0:
        return PropertyResult(name, text, Status.UNKNOWN, None, "the trace is empty",
                              expected=expected)
    ev = _Evaluator(trace)
    try:
        if isinstance(node, After):
            indices = _occurrences(trace, node.event)
            if not indices:
                return PropertyResult(name, text, Status.HOLDS, None,
                                      f"vacuous: `{node.event.to_text()}` never happened",
                                      vacuous=True, expected=expected,
                                      between_samples="none needed: vacuous")
            body = node.body
        else:
            indices, body = [0], node
        v, r = ev.sig(body)
    except (EvaluationError, KeyError, ValueError, TypeError) as exc:
        return PropertyResult(name, text, Status.UNKNOWN, None, f"cannot evaluate: {exc}",
                              expected=expected)
    vals = [float(v[i]) for i in indices]
    if min(vals) < 0:
        bad = [i for i in indices if v[i] < 0]
        margin = float(min(r[i] for i in bad))
        w = ev.witness(body, bad[0])
        cx = _counterexample(trace, w)
        return PropertyResult(name, text, Status.VIOLATED,
                              margin if math.isfinite(margin) else None,
                              f"violated at t = {cx.time:.6g} s in mode `{cx.mode}`",
                              counterexample=cx, expected=expected,
                              between_samples="none needed: a trace point (a real point of "
                                              "the run) violates it")
    if min(vals) == 0:
        how = {"t_final": f"was cut at t_final = {trace.t_final:.6g} s",
               "zeno": f"stopped (Zeno) at t = {trace.t_end:.6g} s"}.get(
            trace.end_reason, f"ended at t = {trace.t_end:.6g} s")
        return PropertyResult(name, text, Status.UNKNOWN, None,
                              f"the run {how} before the formula could be decided",
                              expected=expected,
                              between_samples="none: undecided at the trace points")
    margin = float(min(r[i] for i in indices))
    if (trace.rate_bounds or trace.between is not None) and math.isfinite(margin):
        holds, bounded, reason, note = _between_samples(trace, body, indices, margin)
        return PropertyResult(name, text, Status.HOLDS if holds else Status.UNKNOWN, bounded,
                              reason, expected=expected, between_samples=note)
    return PropertyResult(name, text, Status.HOLDS, margin if math.isfinite(margin) else None,
                          "holds on the trace", expected=expected,
                          between_samples="none: judged at the trace points only (the system "
                                          "states no bounds between them)")


def evaluate_properties(automaton: Automaton, trace: Trace,
                        case: Case | None = None) -> dict[str, PropertyResult]:
    """Every declared property on one trace; the case's ``expect`` overrides expectations."""
    out: dict[str, PropertyResult] = {}
    for prop in automaton.properties:
        expected = (case.expect.get(prop.name, prop.expect) if case is not None
                    else prop.expect)
        out[prop.name] = evaluate(prop, trace, expected=expected)  # type: ignore[arg-type]
    return out
