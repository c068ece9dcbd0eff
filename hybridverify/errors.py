"""The one user-facing input error type.

Every malformed input (a bad file, an unknown key, a guard over an undefined name, NaN or
inverted bounds, a case number out of range) raises :class:`InputError`.  The CLI turns it into
a one-line message and exit code 2, with no traceback.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class InputError(Exception):
    """Bad input from a user: carries the file, the place in it and a hint for the fix."""

    def __init__(self, message: str, *, file: str | None = None, location: str | None = None,
                 hint: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.file = file
        self.location = location
        self.hint = hint

    def one_line(self) -> str:
        """The message as the CLI prints it: ``file: location: message (hint)``."""
        parts = []
        if self.file:
            parts.append(str(self.file))
        if self.location:
            parts.append(str(self.location))
        parts.append(self.message)
        text = ": ".join(parts)
        if self.hint:
            text += f" ({self.hint})"
        return " ".join(text.split())

    def __str__(self) -> str:
        return self.one_line()


def did_you_mean(name: str, choices: Iterable[str]) -> str | None:
    """A hint naming the closest valid choice, or None when nothing is close."""
    match = difflib.get_close_matches(name, list(choices), n=1, cutoff=0.6)
    return f"did you mean `{match[0]}`?" if match else None
