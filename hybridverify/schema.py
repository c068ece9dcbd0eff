"""One schema for every data file: tables as frozen dataclasses with declared, typed fields.

A table of a data file (an automaton's ``[[mode]]``, a reach spec's ``[current]``, a campaign's
``[sampler]``, a docking case's ``data``, a maneuver's parameters) is a frozen dataclass whose
fields are declared with the helpers below.  The declaration carries the kind, the bounds, the
default and a doc string, so the same checks run

* when Python code builds the dataclass: ``__post_init__`` calls :func:`validate_fields`, which
  canonicalises every value and raises :class:`FieldError` (a ``ValueError``) naming the field;
* when a data file is read: :func:`load` rejects unknown keys (suggesting the close match),
  missing required keys, NaN and infinite numbers and values of the wrong kind or out of bounds,
  each as an :class:`~hybridverify.errors.InputError` located by a :class:`Place`: the file,
  the table path, the key and the line (found by :class:`~hybridverify.source_map.SourceMap`).

Field kinds: :func:`number` (bounds ``gt``/``ge``/``lt``/``le``, optional), :func:`integer`,
:func:`flag`, :func:`string`, :func:`choice`, :func:`vector` (n numbers, or any count),
:func:`range_pair` ([lo, hi] with lo <= hi, optional bounds on both ends), :func:`box` (n
range pairs), :func:`strings`,
:func:`table` (a nested declared dataclass), :func:`table_list`, :func:`free_table` (where a
table is genuinely free-form: only finite numbers are enforced), :func:`mapping` (name -> one
declared kind), :func:`value` (any TOML value, checked by its reader, e.g. an expression) and
:func:`custom`.  Checks that relate several fields stay in the dataclass' ``__post_init__``
(raise :class:`FieldError` with ``key`` so that :func:`load` can point at the key).

This module is a leaf: it imports only the standard library, :mod:`hybridverify.errors` and
:mod:`hybridverify.source_map`.  Data files are never evaluated as code.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import tomllib
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from hybridverify.errors import InputError, did_you_mean
from hybridverify.source_map import SourceMap

__all__ = [
    "FieldError", "MISSING", "Place", "Rule", "box", "check_keys", "choice", "construct",
    "custom", "declared_keys",
    "flag", "free_table", "integer", "load", "mapping", "number", "range_pair", "read_toml",
    "show", "string", "strings", "table", "table_list", "validate_fields", "value", "vector",
]

T = TypeVar("T")
MISSING: Any = dataclasses.MISSING
NON_FINITE_HINT = "nan and inf are not allowed; give a finite value"
_COUNT_WORDS = {1: "one", 2: "two", 3: "three", 4: "four"}


class FieldError(ValueError):
    """A bad value: the message, a hint for the fix and the key (field) it belongs to."""

    def __init__(self, message: str, *, key: str | None = None, hint: str | None = None) -> None:
        super().__init__(message if key is None or key in message else f"{key}: {message}")
        self.message = message
        self.key = key
        self.hint = hint


def show(value: Any) -> str:
    """A value as a data file writes it (for messages)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, Mapping):
        return "a table"
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(show(v) for v in value) + "]"
    return repr(value)


# -- places: where a table is, for messages ----------------------------------------------------
def _source_of(file: str) -> SourceMap | None:
    """The line map of ``file``, cached by path, modification time and size (a file written
    again under the same name is read again)."""
    try:
        st = Path(file).stat()
    except OSError:
        return None
    return _source_cached(file, st.st_mtime_ns, st.st_size)


@functools.lru_cache(maxsize=32)
def _source_cached(file: str, _mtime_ns: int, _size: int) -> SourceMap | None:
    try:
        return SourceMap(Path(file).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None


@dataclass(frozen=True)
class Place:
    """Where a table sits in a data file: file, table path (and array element), line lookup.

    ``table`` is the dotted path as :class:`SourceMap` sees it; ``array``/``index``/``label``
    name an element of an array of tables (``[[edge]] #2 (abort)``); ``prefix`` is the key path
    inside that element for tables nested in it.  ``fixed`` replaces the whole location (a
    mapping given by Python code, e.g. ``maneuver `los```).  Without a ``source`` the file is
    read again, lazily, when a message needs a line.
    """

    file: str | None = None
    source: SourceMap | None = None
    table: str = ""
    array: str | None = None
    index: int | None = None
    label: str | None = None
    prefix: str = ""
    parent: tuple[Place, str] | None = None
    fixed: str | None = None

    @property
    def top_level(self) -> bool:
        return self.fixed is None and not self.table and self.array is None

    def _source(self) -> SourceMap | None:
        if self.source is not None:
            return self.source
        return _source_of(self.file) if self.file and self.file != "<string>" else None

    def line(self, key: str | None = None) -> int | None:
        """The line of ``key`` (or of the table), falling back to the enclosing key."""
        src = self._source()
        if src is None:
            return None
        if key is not None:
            hit = src.keys.get((self.table, self.index, key.split(".")[0].split("[")[0]))
            if hit is not None:
                return hit
        hit = src.line(self.table, self.index, None if self.table else key)
        if hit is not None:
            return hit
        if self.parent is not None:
            return self.parent[0].line(self.parent[1])
        return None

    def head(self) -> str:
        """The table as messages name it: ``[model]``, ``[[case]] #1 (case1)``, ``top level``."""
        if self.fixed is not None:
            return self.fixed
        if self.array is not None:
            return f"[[{self.array}]] #{(self.index or 0) + 1}" + (
                f" ({self.label})" if self.label else "")
        return f"[{self.table}]" if self.table else "top level"

    def where(self, key: str | None = None) -> str:
        """``[[edge]] #1 (abort) key `guard`, line 35``: the location of an InputError."""
        if self.fixed is not None:
            return self.fixed
        text = self.head()
        path = ".".join(p for p in (self.prefix, key or "") if p)
        if path:
            text += f" key `{path}`"
        line = self.line(key)
        if line is not None:
            text += f", line {line}"
        return text

    def error(self, message: str, key: str | None = None, hint: str | None = None) -> InputError:
        """An InputError at ``key`` of this table."""
        return InputError(message, file=self.file, location=self.where(key), hint=hint)

    def child(self, key: str) -> Place:
        """The table under ``key`` (a ``[a.b]`` header or an inline table)."""
        if self.fixed is not None:
            return self
        table = f"{self.table}.{key}" if self.table else key
        prefix = (f"{self.prefix}.{key}" if self.prefix else key) if self.array else ""
        return dataclasses.replace(self, table=table, prefix=prefix, parent=(self, key))

    def element(self, key: str, i: int, label: str | None = None) -> Place:
        """Element ``i`` of the array of tables under ``key``."""
        if self.fixed is not None:
            return self
        table = f"{self.table}.{key}" if self.table else key
        if self.array is None:
            return dataclasses.replace(self, table=table, array=table, index=i, label=label,
                                       prefix="", parent=(self, key))
        prefix = (f"{self.prefix}.{key}" if self.prefix else key) + f"[{i}]"
        return dataclasses.replace(self, table=table, prefix=prefix, parent=(self, key))


# -- rules: the kinds of field -------------------------------------------------------------
@dataclass(frozen=True)
class Rule:
    """How one field is checked: ``check(value, what)`` returns the canonical value or raises
    :class:`FieldError`; ``what`` names the value in messages (``{label}``: the element)."""

    kind: str
    check: Callable[[Any, str], Any] | None = None
    what: str | None = None
    hint: str | None = None
    nested: type | None = None
    optional: bool = False
    label_key: str | None = None
    key: str | None = None
    convert: Callable[[Any], Any] | None = None
    entry: Rule | None = None

    def name(self, key: str, label: str | None = None) -> str:
        if self.what is None:
            return key
        if "{label}" in self.what:
            return self.what.replace("{label}", label) if label else key
        return self.what


def _field(rule: Rule, default: Any = MISSING, *, factory: Callable[[], Any] | None = None,
           doc: str = "", **extra: Any) -> Any:
    meta = {"kind": rule.kind, "rule": rule, "doc": doc, **extra}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _finite(value: Any, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise FieldError(f"{what} must be a number, got {show(value)}")
    if not math.isfinite(value):
        raise FieldError(f"{what} must be finite, got {value}", hint=NON_FINITE_HINT)
    return float(value)


def _fmt(v: float) -> str:
    return str(v) if isinstance(v, int) and not isinstance(v, bool) else f"{v:g}"


def _bounds_text(gt: float | None, ge: float | None, lt: float | None,
                 le: float | None) -> str:
    lo = f"({_fmt(gt)}" if gt is not None else (f"[{_fmt(ge)}" if ge is not None else None)
    hi = f"{_fmt(lt)})" if lt is not None else (f"{_fmt(le)}]" if le is not None else None)
    if lo and hi:
        return f"in {lo}, {hi}"
    if gt == 0:
        return "positive"
    for bound, op in ((gt, ">"), (ge, ">="), (lt, "<"), (le, "<=")):
        if bound is not None:
            return f"{op} {_fmt(bound)}"
    return ""


def _outside(v: float, gt: float | None, ge: float | None, lt: float | None,
             le: float | None) -> bool:
    return ((gt is not None and not v > gt) or (ge is not None and not v >= ge)
            or (lt is not None and not v < lt) or (le is not None and not v <= le))


def _bounded(check_type: Callable[[Any, str], Any], gt: float | None, ge: float | None,
             lt: float | None, le: float | None, optional: bool,
             message: str | None = None) -> Callable[[Any, str], Any]:
    text = _bounds_text(gt, ge, lt, le)

    def check(value: Any, what: str) -> Any:
        if value is None and optional:
            return None
        v = check_type(value, what)
        if _outside(v, gt, ge, lt, le):
            raise FieldError((message or "{what} must be {bounds}, got {value}").format(
                what=what, bounds=text, value=_fmt(v)))
        return v
    return check


def number(default: float | None = MISSING, *, gt: float | None = None,
           ge: float | None = None, lt: float | None = None, le: float | None = None,
           optional: bool = False, what: str | None = None, hint: str | None = None,
           key: str | None = None, convert: Callable[[Any], Any] | None = None,
           message: str | None = None, doc: str = "") -> Any:
    """A finite float with optional bounds (None allowed only when ``optional``).

    ``key``: the data file's name for the field when it differs; ``convert``: applied to the
    file's value after the checks (e.g. degrees to radians); ``message``: the error when a
    bound fails, with ``{what}``, ``{bounds}`` and ``{value}`` filled in (default
    ``"{what} must be {bounds}, got {value}"``)."""
    return _field(Rule("number", _bounded(_finite, gt, ge, lt, le, optional, message), what,
                       hint, optional=optional, key=key, convert=convert), default, doc=doc)


def _int(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise FieldError(f"{what} must be an integer, got {show(value)}")
    return int(value)


def integer(default: int | None = MISSING, *, ge: int | None = None, le: int | None = None,
            optional: bool = False, what: str | None = None, hint: str | None = None,
            doc: str = "") -> Any:
    """An integer (booleans and floats are not integers) with optional bounds."""
    return _field(Rule("integer", _bounded(_int, None, ge, None, le, optional), what, hint,
                       optional=optional), default, doc=doc)


def flag(default: bool = MISSING, *, what: str | None = None, doc: str = "") -> Any:
    """A boolean (numbers are not accepted as booleans)."""
    def check(value: Any, what: str) -> bool:
        if not isinstance(value, bool):
            raise FieldError(f"{what} must be true or false, got {show(value)}")
        return value
    return _field(Rule("flag", check, what), default, doc=doc)


def string(default: str | None = MISSING, *, optional: bool = False, nonempty: bool = False,
           what: str | None = None, hint: str | None = None, doc: str = "") -> Any:
    """A string (``nonempty``: not blank)."""
    def check(value: Any, what: str) -> str | None:
        if value is None and optional:
            return None
        if not isinstance(value, str):
            raise FieldError(f"{what} must be a string, got {show(value)}")
        if nonempty and not value.strip():
            raise FieldError(f"{what} is empty")
        return value
    return _field(Rule("string", check, what, hint, optional=optional), default, doc=doc)


def _choose(value: Any, choices: tuple[str, ...], what: str) -> str:
    if not isinstance(value, str) or value not in choices:
        raise FieldError(f"unknown {what} `{value}`",
                         hint=did_you_mean(str(value), choices) or "one of " + ", ".join(choices))
    return value


def choice(default: str | None, choices: Sequence[str], *, optional: bool = False,
           what: str | None = None, doc: str = "") -> Any:
    """A string restricted to ``choices`` (the message suggests the close match)."""
    options = tuple(choices)

    def check(value: Any, what: str) -> str | None:
        if value is None and optional:
            return None
        return _choose(value, options, what)
    return _field(Rule("choice", check, what, optional=optional), default, doc=doc,
                  choices=options)


def _count(n: int) -> str:
    return _COUNT_WORDS.get(n, str(n))


def vector(default: Sequence[float] | None = MISSING, n: int | None = None, *,
           integers: bool = False, gt: float | None = None, ge: float | None = None,
           lt: float | None = None, le: float | None = None, optional: bool = False,
           what: str | None = None, hint: str | None = None, doc: str = "") -> Any:
    """A list of ``n`` finite numbers (any count when n is None) as a tuple; ``integers``:
    whole numbers; ``gt``/``ge``/``lt``/``le`` bound every entry."""
    entry = _bounded(_int if integers else _finite, gt, ge, lt, le, False)
    kind_text = "integers" if integers else "numbers"

    def check(value: Any, what: str) -> tuple | None:
        if value is None and optional:
            return None
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence) \
                or (n is not None and len(value) != n):
            count = f"{_count(n)} " if n is not None else ""
            raise FieldError(f"{what} must be a list of {count}{kind_text}, got {show(value)}",
                             hint=hint or (f"for example {what} = {[0.0] * n}"
                                           if n is not None and not integers else None))
        try:
            return tuple(entry(v, f"{what} entry") for v in value)
        except FieldError as exc:
            raise FieldError(f"{exc.message}, in {show(value)}", hint=exc.hint) from None
    default_value = tuple(default) if isinstance(default, (list, tuple)) else default
    return _field(Rule("vector", check, what, optional=optional), default_value, doc=doc)


@dataclass(frozen=True)
class _Bounds:
    """Bounds on both ends of a range (``gt``/``ge``/``lt``/``le``; None: unbounded)."""

    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None

    def check(self, lo: float, hi: float, what: str, shown: str) -> None:
        if _outside(lo, self.gt, self.ge, None, None) or _outside(hi, None, None, self.lt,
                                                                 self.le):
            text = _bounds_text(self.gt, self.ge, self.lt, self.le)
            raise FieldError(f"{what} must be {text}, got {shown}")


_UNBOUNDED = _Bounds()


def _pair(value: Any, what: str, scalar: bool, bounds: _Bounds = _UNBOUNDED,
          axis: str | None = None) -> tuple[float, float]:
    """[lo, hi] checked: two finite numbers, lo <= hi, both ends within ``bounds``
    (``scalar``: a number fixes both ends; ``axis``: the pair is that axis of a :func:`box`
    named ``what``)."""
    name = what if axis is None else f"{what} on {axis}"
    if scalar and isinstance(value, (int, float)) and not isinstance(value, bool):
        v = _finite(value, name)
        bounds.check(v, v, name, _fmt(v))
        return (v, v)
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence) \
            or len(value) != 2 or any(isinstance(v, bool) or not isinstance(v, (int, float))
                                      for v in value):
        form = "a number or a range [lo, hi]" if scalar else "[lo, hi]"
        raise FieldError(f"{name} must be {form}, got {show(value)}",
                         hint="for example [-1.0, 1.0]")
    lo, hi = value
    for v in (lo, hi):
        if not math.isfinite(v):
            raise FieldError(f"{name} must be finite, got {v}", hint=NON_FINITE_HINT)
    if lo > hi:
        if axis is None:
            raise FieldError(f"{name} is inverted: [{lo:g}, {hi:g}]",
                             hint=f"write [{hi:g}, {lo:g}]")
        raise FieldError(f"inverted {name}: lo {lo:g} > hi {hi:g}",
                         hint=f"write [{hi:g}, {lo:g}]")
    bounds.check(lo, hi, name, f"[{lo:g}, {hi:g}]")
    return (float(lo), float(hi))


def range_pair(default: tuple[float, float] | None = MISSING, *, scalar: bool = False,
               gt: float | None = None, ge: float | None = None, lt: float | None = None,
               le: float | None = None, optional: bool = False, what: str | None = None,
               doc: str = "") -> Any:
    """A closed interval [lo, hi] with lo <= hi, as a tuple; ``scalar``: a single number
    fixes both ends; ``gt``/``ge`` bound the low end and ``lt``/``le`` the high end (so
    both ends), the message naming the bound."""
    bounds = _Bounds(gt, ge, lt, le)

    def check(value: Any, what: str) -> tuple[float, float] | None:
        if value is None and optional:
            return None
        return _pair(value, what, scalar, bounds)
    return _field(Rule("range", check, what, optional=optional), default, doc=doc)


def box(default: Any = MISSING, n: int = 2, *, axes: str = "xyz", gt: float | None = None,
        ge: float | None = None, lt: float | None = None, le: float | None = None,
        optional: bool = False, what: str | None = None, doc: str = "") -> Any:
    """``n`` intervals [[lo, hi], ...] (one per axis), each checked as a :func:`range_pair`
    (lo <= hi, the bounds on both ends)."""
    bounds = _Bounds(gt, ge, lt, le)

    def check(value: Any, what: str) -> tuple | None:
        if value is None and optional:
            return None
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence) \
                or len(value) != n:
            raise FieldError(f"{what} must be [" + ", ".join(["[lo, hi]"] * n) + "]")
        return tuple(_pair(r, what, False, bounds, axis) for axis, r in zip(axes, value))
    return _field(Rule("box", check, what, optional=optional), default, doc=doc)


def strings(default: Sequence[str] = (), *, choices: Sequence[str] | None = None,
            unique: bool = False, what: str | None = None, hint: str | None = None,
            doc: str = "") -> Any:
    """A list of strings as a tuple (``choices``: each one of them; ``unique``: no repeats)."""
    options = None if choices is None else tuple(choices)

    def check(value: Any, what: str) -> tuple[str, ...]:
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence) \
                or not all(isinstance(v, str) for v in value):
            raise FieldError(f"{what} must be an array of strings, got {show(value)}")
        if options is not None:
            for v in value:
                _choose(v, options, what)
        if unique:
            for i, v in enumerate(value):
                if v in value[:i]:
                    raise FieldError(f"`{v}` is listed twice in {what}")
        return tuple(value)
    return _field(Rule("strings", check, what, hint), tuple(default), doc=doc)


def _finite_tree(value: Any, what: str) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        raise FieldError(f"{what} contains the non-finite number {value}",
                         hint="nan and inf are not allowed")
    if isinstance(value, Mapping):
        for k, v in value.items():
            _finite_tree(v, f"{what}.{k}")
    if isinstance(value, (list, tuple)):
        for v in value:
            _finite_tree(v, what)
    return value


def free_table(*, what: str | None = None, optional: bool = False, doc: str = "") -> Any:
    """A free-form table (only where it genuinely is: metadata, expressions by name, case
    data read by another layer); non-finite numbers anywhere in it are rejected."""
    def check(value: Any, what: str) -> dict | None:
        if value is None and optional:
            return None
        if not isinstance(value, Mapping):
            raise FieldError(f"{what} must be a table, got {show(value)}")
        return dict(_finite_tree(value, what))
    return _field(Rule("free table", check, what, optional=optional),
                  None if optional else MISSING, factory=None if optional else dict, doc=doc)


def mapping(entry: Any, *, what: str | None = None, hint: str | None = None,
            doc: str = "") -> Any:
    """A table of name = value where every value is of the declared kind ``entry`` (a field
    made by one of the helpers, e.g. ``integer(ge=1)``).  Messages name a value by the
    entry's ``what`` when it declares one (the location then names the key), else as
    ``{what} `name```."""
    inner: Rule = entry.metadata["rule"]

    def check(value: Any, what: str) -> dict:
        if not isinstance(value, Mapping):
            raise FieldError(f"{what} must be a table, got {show(value)}", hint=hint)
        return {str(k): inner.check(v, inner.what or f"{what} `{k}`")  # type: ignore[misc]
                for k, v in value.items()}
    return _field(Rule("mapping", check, what, hint, entry=inner), factory=dict, doc=doc)


def value(default: Any = MISSING, *, doc: str = "") -> Any:
    """Any TOML value, checked by the reader that interprets it (e.g. an expression)."""
    return _field(Rule("value", lambda v, what: v), default, doc=doc)


def custom(kind: str, check: Callable[[Any, str], Any], default: Any = MISSING, *,
           what: str | None = None, hint: str | None = None, doc: str = "") -> Any:
    """A field checked by ``check(value, what)`` (raises :class:`FieldError` or ValueError)."""
    def guarded(value: Any, what: str) -> Any:
        try:
            return check(value, what)
        except FieldError:
            raise
        except (TypeError, ValueError) as exc:
            raise FieldError(f"{what}: {exc}") from None
    return _field(Rule(kind, guarded, what, hint), default, doc=doc)


def table(cls: type, *, optional: bool = False, required: bool = False,
          hint: str | None = None, doc: str = "") -> Any:
    """A nested table declared by the dataclass ``cls`` (absent: ``cls()``, None when
    ``optional``, an error when ``required``; ``hint`` for that error)."""
    rule = Rule("table", None, hint=hint, nested=cls, optional=optional)
    if optional:
        return _field(rule, None, doc=doc)
    if required:
        return _field(rule, doc=doc)
    return _field(rule, factory=cls, doc=doc)


def table_list(cls: type, *, label: str | None = "name", doc: str = "") -> Any:
    """An array of tables, each declared by ``cls`` (``[[edge]]``, or ``[{...}, ...]``);
    ``label``: the key whose value names an element in messages."""
    return _field(Rule("tables", None, nested=cls, label_key=label), (), doc=doc)


# -- checking ------------------------------------------------------------------------------
def _rule(f: dataclasses.Field) -> Rule | None:
    return f.metadata.get("rule")


def declared_keys(cls: type) -> tuple[str, ...]:
    """The keys a data file may give for the dataclass ``cls`` (declaration order)."""
    out = []
    for f in dataclasses.fields(cls):
        rule = _rule(f)
        out.append(rule.key if rule is not None and rule.key else f.name)
    return tuple(out)


def validate_fields(obj: Any) -> None:
    """Canonicalise and check every declared field of a frozen dataclass (in __post_init__);
    FieldError (a ValueError) names the field."""
    for f in dataclasses.fields(obj):
        rule = _rule(f)
        if rule is None:
            continue
        v = getattr(obj, f.name)
        try:
            if rule.kind == "table":
                v = _python_table(rule, v, f.name)
            elif rule.kind == "tables":
                v = tuple(_python_table(rule, item, f.name) for item in v)
            elif rule.check is not None:
                v = rule.check(v, rule.name(f.name))
        except FieldError as exc:
            raise FieldError(exc.message, key=exc.key or f.name, hint=exc.hint) from None
        object.__setattr__(obj, f.name, v)


def _python_table(rule: Rule, v: Any, name: str) -> Any:
    assert rule.nested is not None
    if (v is None and rule.optional) or isinstance(v, rule.nested):
        return v
    if isinstance(v, Mapping):
        return rule.nested(**v)
    raise FieldError(f"{name} must be a {rule.nested.__name__} or a table, got {show(v)}")


def load(cls: type[T], raw: Any, place: Place, *, what: str | None = None) -> T:
    """The dataclass ``cls`` from a data file's table ``raw`` at ``place``: every key known,
    every required key given, every value of its declared kind; else a located InputError."""
    if not isinstance(raw, Mapping):
        raise place.error(f"{what or place.head()} must be a table, got {show(raw)}",
                          hint=None)
    fields = {(_rule(f).key if _rule(f) and _rule(f).key else f.name): f  # type: ignore
              for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    check_keys(raw, fields, place)
    values: dict[str, Any] = {}
    for key, f in fields.items():
        rule = _rule(f)
        if key not in raw:
            if f.default is MISSING and f.default_factory is MISSING:  # type: ignore[misc]
                if rule is not None and rule.kind == "table" and place.top_level:
                    raise place.error(f"missing [{key}] table", None,
                                      rule.hint if rule else None)
                noun = (f"`{place.prefix}`" if place.prefix else
                        f"[[{place.array}]]" if place.array else place.head())
                raise place.error(f"{noun} has no `{key}`", None, rule.hint if rule else None)
            continue
        values[f.name] = _load_value(rule, raw[key], place, key) if rule else raw[key]
    return construct(cls, values, place, raw)


def check_keys(raw: Mapping[str, Any], allowed: Collection[str], place: Place, *,
               noun: str | None = None) -> None:
    """Every key of the table ``raw`` at ``place`` is in ``allowed``; else an InputError at
    the key suggesting the close match (``noun``: how the message names an unknown key,
    default ``unknown key``)."""
    for key in raw:
        if key not in allowed:
            noun = noun or ("unknown top-level key" if place.top_level else "unknown key")
            hint = did_you_mean(key, allowed) or "allowed keys: " + ", ".join(allowed)
            raise place.error(f"{noun} `{key}`", key, hint)


def construct(cls: type[T], values: Mapping[str, Any], place: Place,
              given: Mapping[str, Any] | None = None) -> T:
    """``cls(**values)`` with the errors of its checks (``__post_init__``) located at
    ``place``, at the key of the field a :class:`FieldError` names (``given``: the keys the
    file wrote, the others are located at the table)."""
    try:
        return cls(**values)
    except FieldError as exc:
        key = exc.key
        for f in dataclasses.fields(cls):  # type: ignore[arg-type]
            rule = _rule(f)
            if f.name == exc.key and rule is not None and rule.key:
                key = rule.key
        if given is not None and key not in given:
            key = None
        raise place.error(exc.message, key, exc.hint) from None
    except (TypeError, ValueError) as exc:
        raise place.error(str(exc)) from None


def _load_value(rule: Rule, raw: Any, place: Place, key: str) -> Any:
    if rule.kind == "table":
        if raw is None and rule.optional:
            return None
        assert rule.nested is not None
        return load(rule.nested, raw, place.child(key),
                    what=f"`{key}`" if place.array or place.table else f"[{key}]")
    if rule.kind == "tables":
        assert rule.nested is not None
        if isinstance(raw, (str, bytes, Mapping)) or not isinstance(raw, Sequence) \
                or not all(isinstance(v, Mapping) for v in raw):
            if place.top_level:
                raise place.error(f"`{key}` must be an array of tables, written [[{key}]]", key,
                                  f"start every entry with its own [[{key}]] line")
            raise place.error(f"`{key}` must be an array of tables", key,
                              f"write {key} = [{{ ... }}, {{ ... }}]")
        out = []
        for i, item in enumerate(raw):
            label = item.get(rule.label_key) if rule.label_key else None
            out.append(load(rule.nested, item,
                            place.element(key, i, label if isinstance(label, str) else None)))
        return tuple(out)
    if rule.kind == "mapping" and isinstance(raw, Mapping) and rule.entry is not None:
        inner, what, at = rule.entry, rule.name(key, place.label), place.child(key)
        out = {}
        for k, v in raw.items():
            try:
                out[str(k)] = inner.check(v, inner.what or f"{what} `{k}`")  # type: ignore[misc]
            except FieldError as exc:
                raise at.error(exc.message, str(k), exc.hint or rule.hint) from None
        return out
    try:
        v = rule.check(raw, rule.name(key, place.label)) if rule.check else raw
    except FieldError as exc:
        raise place.error(exc.message, key, exc.hint or rule.hint) from None
    return rule.convert(v) if rule.convert is not None and v is not None else v


def read_toml(path: str | Path, *, what: str) -> tuple[dict[str, Any], SourceMap]:
    """A data file's TOML document and its line map; InputError (file, line) when it cannot be
    read or parsed.  ``what`` names the kind of file in messages ("automaton file")."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{what} not found", file=str(p),
                         hint="give a path to a .toml file or a built-in name") from None
    except UnicodeDecodeError:
        raise InputError(f"cannot read {what}: not a text file (not UTF-8)", file=str(p),
                         hint="give a TOML file") from None
    except OSError as exc:
        raise InputError(f"cannot read {what}: {exc.strerror or exc}", file=str(p)) from None
    return parse_toml(text, file=str(p)), SourceMap(text)


def parse_toml(text: str, *, file: str | None) -> dict[str, Any]:
    """``tomllib.loads`` with the syntax error as a located InputError."""
    import re
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        msg = str(exc)
        m = re.search(r"at line (\d+), column (\d+)", msg)
        loc = f"line {m.group(1)}, column {m.group(2)}" if m else None
        raise InputError(f"TOML syntax error: {re.sub(r' [(]at line.*[)]', '', msg)}",
                         file=file, location=loc, hint="see https://toml.io for the syntax"
                         ) from None
