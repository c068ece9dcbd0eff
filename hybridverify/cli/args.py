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


def _shown(value: float) -> str:
    """A number as the messages show it: ``-1000`` for a whole float, else its repr."""
    return str(int(value)) if float(value).is_integer() else repr(float(value))


def floats(text: str, n: int, flag: str) -> list[float]:
    """``n`` finite comma-separated numbers, e.g. ``--current 0,0.3,0`` (the one vector parser).

    One message form for every vector flag: ``--query needs 4 comma-separated finite numbers,
    got `0,0,0``` (``needs a finite number`` when ``n`` is 1).
    """
    parts = [p.strip() for p in str(text).split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != n or not all(math.isfinite(v) for v in values):
        wanted = "a finite number" if n == 1 else f"{n} comma-separated finite numbers"
        example = ",".join(["0"] * n)
        raise InputError(f"{flag} needs {wanted}, got `{text}`",
                         hint=f"for example {flag} {example}")
    return values


def number(text: str, flag: str, minimum: float | None = None) -> float:
    """One finite number, at least ``minimum`` (e.g. ``--timeout 60``, ``--radius 0.5``)."""
    value = floats(text, 1, flag)[0]
    if minimum is not None and value < minimum:
        raise InputError(f"{flag} must be at least {_shown(minimum)}, got {_shown(value)}")
    return value


def count(text: str, flag: str, minimum: int = 1) -> int:
    """A whole number, at least ``minimum`` (e.g. ``--jobs 2``; ``1e3`` reads as 1000).

    ``1.5``, ``x``, ``nan`` and ``inf`` are refused with "needs a whole number".
    """
    raw = str(text).strip()
    try:
        value = int(raw)
    except ValueError:
        try:
            real = float(raw)
        except ValueError:
            real = math.nan
        if not (math.isfinite(real) and real.is_integer()):
            raise InputError(f"{flag} needs a whole number, got `{text}`",
                             hint=f"for example {flag} {max(minimum, 2)}") from None
        value = int(real)
    if value < minimum:
        raise InputError(f"{flag} must be at least {minimum}, got {value}")
    return value
