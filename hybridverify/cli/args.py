"""Parsers for CLI flag values: each bad value is a one-line InputError (exit code 2)."""

from __future__ import annotations

import math

from hybridverify.errors import InputError


def floats(text: str, count: int, flag: str) -> list[float]:
    """``count`` finite comma-separated numbers, e.g. ``--current 0,0.3,0``."""
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != count or not all(math.isfinite(v) for v in values):
        example = ",".join(["0"] * count)
        raise InputError(f"{flag} needs {count} finite comma-separated numbers, got `{text}`",
                         hint=f"for example {flag} {example}")
    return values


def number(text: str, flag: str, minimum: float | None = None) -> float:
    """One finite number, at least ``minimum``."""
    value = floats(text, 1, flag)[0]
    if minimum is not None and value < minimum:
        raise InputError(f"{flag} must be at least {minimum}, got {value}")
    return value


def count(text: str, flag: str, minimum: int = 1) -> int:
    """A whole number, at least ``minimum`` (e.g. ``--jobs 2``)."""
    try:
        value = int(str(text).strip())
    except ValueError:
        raise InputError(f"{flag} needs a whole number, got `{text}`",
                         hint=f"for example {flag} {max(minimum, 2)}") from None
    if value < minimum:
        raise InputError(f"{flag} must be at least {minimum}, got {value}")
    return value
