"""Declared, validated maneuver parameters (the schema of :mod:`hybridverify.schema`).

Each maneuver's parameters are a frozen dataclass whose fields are declared with the schema
helpers (:func:`number`, :func:`flag`, :func:`choice`) and the two maneuver kinds defined here
(:func:`waypoint_list`, :func:`point`).  The declaration carries the kind and the bounds, so
the same checks run when Python code builds the dataclass (``__post_init__`` calls
:func:`validate_fields`) and when a supervisor data file names the maneuver: :func:`build_params`
rejects unknown keys (suggesting the close match) and bad values with an
:class:`~hybridverify.errors.InputError`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any, TypeVar

from hybridverify.control.planning import Waypoint, as_waypoints
from hybridverify.errors import InputError
from hybridverify.schema import FieldError, Place, choice, custom, flag, load, number, show
from hybridverify.schema import validate_fields as validate_fields

__all__ = ["WAYPOINT_SELECTIONS", "build_params", "choice", "describe", "flag", "number",
           "point", "validate_fields", "waypoint_list"]

T = TypeVar("T")

WAYPOINT_SELECTIONS = ("plan", "approach", "final")


def waypoint_list(default: str | tuple = "plan", *, min_count: int = 1, doc: str = "") -> Any:
    """Waypoints: a selection of the motion plan (plan, approach, final) or a list of
    [x, y], [x, y, z] or [x, y, z, surge] in the ROV frame."""
    def check(value: Any, what: str) -> str | tuple[Waypoint, ...]:
        if isinstance(value, str):
            if value not in WAYPOINT_SELECTIONS:
                raise FieldError(f"{what}: expected a waypoint list or one of "
                                 f"{', '.join(WAYPOINT_SELECTIONS)}, got {value!r}")
            return value
        if not isinstance(value, Sequence):
            raise FieldError(f"{what}: expected a list of waypoints, got {show(value)}")
        try:
            wps = as_waypoints(value)
        except FieldError as exc:   # a Waypoint's own field check, named for this field
            raise FieldError(f"{what}: {exc.message}", hint=exc.hint) from None
        if len(wps) < min_count:
            raise FieldError(f"{what} needs at least {min_count} waypoint(s), got {len(wps)}")
        return wps
    return custom("waypoints", check, default, doc=doc)


def point(default: str | tuple = "plan", *, doc: str = "") -> Any:
    """A point [x, y] in the ROV frame, or ``plan`` (the first waypoint of the motion plan)."""
    def check(value: Any, what: str) -> str | tuple[float, float]:
        if isinstance(value, str):
            if value != "plan":
                raise FieldError(f"{what}: expected [x, y] or plan, got {value!r}")
            return value
        if isinstance(value, Waypoint):
            return (value.x, value.y)
        if isinstance(value, (bytes, Mapping)) or not isinstance(value, Sequence) \
                or len(value) != 2:
            raise FieldError(f"{what}: expected [x, y] or plan, got {show(value)}")
        coords = []
        for v in value:
            if isinstance(v, bool) or not isinstance(v, (int, float)) or v != v \
                    or v in (float("inf"), float("-inf")):
                raise FieldError(f"{what}: expected finite numbers, got {show(value)}")
            coords.append(float(v))
        return (coords[0], coords[1])
    return custom("point", check, default, doc=doc)


def build_params(cls: type[T], raw: Mapping[str, Any] | None, maneuver: str) -> T:
    """The params dataclass from a mapping (a data file's table); InputError on bad input."""
    location = f"maneuver `{maneuver}`"
    if raw is None:
        raw = {}
    if not isinstance(raw, Mapping):
        raise InputError(f"parameters must be a table of name = value, got {raw!r}",
                         location=location)
    return load(cls, raw, Place(fixed=location), what="parameters")


def describe(cls: type) -> dict[str, Any]:
    """Parameter names and defaults of a params dataclass (for docs and error hints)."""
    return {f.name: f.default for f in dataclasses.fields(cls)}
