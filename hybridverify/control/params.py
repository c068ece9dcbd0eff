"""Declared, validated maneuver parameters.

Each maneuver's parameters are a frozen dataclass whose fields are declared with the helpers
below (:func:`number`, :func:`flag`, :func:`choice`, :func:`waypoint_list`, :func:`point`).
The declaration carries the kind and the bounds, so the same checks run when Python code builds
the dataclass and when a supervisor data file names the maneuver: :func:`build_params` rejects
unknown keys (suggesting the close match, as everywhere in hybridverify) and bad values with an
:class:`~hybridverify.errors.InputError`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from hybridverify.control.planning import Waypoint, as_waypoints
from hybridverify.errors import InputError, check_unknown_keys

T = TypeVar("T")

WAYPOINT_SELECTIONS = ("plan", "approach", "final")


def number(default: float | None, *, gt: float | None = None, ge: float | None = None,
           le: float | None = None, lt: float | None = None, optional: bool = False,
           doc: str = "") -> Any:
    """A finite float field with optional bounds (None allowed only when ``optional``)."""
    return dataclasses.field(default=default, metadata={
        "kind": "number", "gt": gt, "ge": ge, "le": le, "lt": lt, "optional": optional,
        "doc": doc})


def flag(default: bool, *, doc: str = "") -> Any:
    """A boolean field (numbers are not accepted as booleans)."""
    return dataclasses.field(default=default, metadata={"kind": "flag", "doc": doc})


def choice(default: str, choices: Sequence[str], *, doc: str = "") -> Any:
    """A string field restricted to ``choices``."""
    return dataclasses.field(default=default, metadata={"kind": "choice",
                                                        "choices": tuple(choices), "doc": doc})


def waypoint_list(default: str | tuple = "plan", *, min_count: int = 1, doc: str = "") -> Any:
    """Waypoints: a selection of the motion plan (plan, approach, final) or a list of
    [x, y], [x, y, z] or [x, y, z, surge] in the ROV frame."""
    return dataclasses.field(default=default, metadata={"kind": "waypoints",
                                                        "min_count": min_count, "doc": doc})


def point(default: str | tuple = "plan", *, doc: str = "") -> Any:
    """A point [x, y] in the ROV frame, or ``plan`` (the first waypoint of the motion plan)."""
    return dataclasses.field(default=default, metadata={"kind": "point", "doc": doc})


def _finite(value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"expected a finite number, got {value!r}")
    return value


def coerce(f: dataclasses.Field, value: Any) -> Any:
    """The field value in canonical form, or ValueError."""
    meta = f.metadata
    kind = meta.get("kind")
    if kind == "number":
        if value is None and meta["optional"]:
            return None
        v = _finite(value)
        for key, ok, text in (("gt", lambda a, b: a > b, ">"), ("ge", lambda a, b: a >= b, ">="),
                              ("lt", lambda a, b: a < b, "<"), ("le", lambda a, b: a <= b, "<=")):
            bound = meta[key]
            if bound is not None and not ok(v, bound):
                raise ValueError(f"must be {text} {bound}, got {v}")
        return v
    if kind == "flag":
        if not isinstance(value, bool):
            raise ValueError(f"expected true or false, got {value!r}")
        return value
    if kind == "choice":
        if not isinstance(value, str) or value not in meta["choices"]:
            raise ValueError(f"expected one of {', '.join(meta['choices'])}, got {value!r}")
        return value
    if kind == "waypoints":
        if isinstance(value, str):
            if value not in WAYPOINT_SELECTIONS:
                raise ValueError(f"expected a waypoint list or one of "
                                 f"{', '.join(WAYPOINT_SELECTIONS)}, got {value!r}")
            return value
        if not isinstance(value, Sequence):
            raise ValueError(f"expected a list of waypoints, got {value!r}")
        wps = as_waypoints(value)
        if len(wps) < meta["min_count"]:
            raise ValueError(f"needs at least {meta['min_count']} waypoint(s), got {len(wps)}")
        return wps
    if kind == "point":
        if isinstance(value, str):
            if value != "plan":
                raise ValueError(f"expected [x, y] or plan, got {value!r}")
            return value
        if isinstance(value, Waypoint):
            return (value.x, value.y)
        if not isinstance(value, Sequence) or len(value) != 2:
            raise ValueError(f"expected [x, y] or plan, got {value!r}")
        return (_finite(value[0]), _finite(value[1]))
    return value


def validate_fields(obj: Any) -> None:
    """Coerce and check every declared field of a frozen params dataclass (in __post_init__)."""
    for f in dataclasses.fields(obj):
        if "kind" not in f.metadata:
            continue
        try:
            value = coerce(f, getattr(obj, f.name))
        except ValueError as exc:
            raise ValueError(f"parameter `{f.name}`: {exc}") from None
        object.__setattr__(obj, f.name, value)


def build_params(cls: type[T], raw: Mapping[str, Any] | None, maneuver: str) -> T:
    """The params dataclass from a mapping (a data file's table); InputError on bad input."""
    location = f"maneuver `{maneuver}`"
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise InputError(f"parameters must be a table of name = value, got {raw!r}",
                         location=location)
    names = [f.name for f in dataclasses.fields(cls)]
    check_unknown_keys(raw, names, file=None, location=location)
    try:
        return cls(**dict(raw))
    except (ValueError, TypeError) as exc:
        raise InputError(str(exc), location=location) from None


def describe(cls: type) -> dict[str, Any]:
    """Parameter names and defaults of a params dataclass (for docs and error hints)."""
    return {f.name: f.default for f in dataclasses.fields(cls)}
