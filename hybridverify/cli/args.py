"""Parsers for CLI flag values: each bad value is a one-line InputError (exit code 2)."""

from __future__ import annotations

import math
import re
from collections.abc import Collection, Sequence

from hybridverify.errors import InputError

#: A value that begins with a minus and a digit (``-60,25,-8``, ``-1e3``, ``-.5``): a negative
#: number or a vector whose first component is negative, never an option name.
NEGATIVE_VALUE = re.compile(r"^-\.?\d")


def attach_negative_values(tokens: Sequence[str], value_flags: Collection[str]) -> list[str]:
    """Join ``--flag -60,25,-8`` into ``--flag=-60,25,-8`` for the flags that take one value.

    argparse reads a token that starts with a minus as an option unless it is a plain negative
    number, so ``--auv-position -60,25,-8`` fails with "expected one argument".  Only a token
    that follows a value-taking flag (or an unambiguous ``--`` prefix of one) is joined;
    positional arguments and the tokens after ``--`` are left to argparse.
    """
    out: list[str] = []
    tokens = list(tokens)
    i = 0
    while i < len(tokens):
        token = tokens[i]
        if token == "--":
            return out + tokens[i:]
        flag = token
        if token.startswith("--") and token not in value_flags:
            matches = [f for f in value_flags if f.startswith(token)]
            flag = matches[0] if len(matches) == 1 else token
        if (flag in value_flags and i + 1 < len(tokens)
                and NEGATIVE_VALUE.match(tokens[i + 1])):
            out.append(f"{token}={tokens[i + 1]}")
            i += 2
            continue
        out.append(token)
        i += 1
    return out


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
