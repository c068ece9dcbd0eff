"""Best-effort line numbers for TOML tables and keys (for error messages of every data file).

``tomllib`` returns plain dicts with no positions, so error messages find lines by scanning the
raw text: table headers (``[automaton]``, ``[[edge]]``, counted per array so the third
``[[edge]]`` is found) and the first ``key =`` line inside each.  It does not follow keys
inside inline tables or multi-line arrays, nor dotted keys beyond their first part; then the
line of the enclosing key or table header is given instead.  Good enough to point a person at
the right spot; never used for anything but messages.
"""

from __future__ import annotations

import re

__all__ = ["SourceMap"]

_ARRAY_HEADER = re.compile(r"\[\[\s*([^\[\]]+?)\s*\]\]")
_TABLE_HEADER = re.compile(r"\[\s*([^\[\]]+?)\s*\]")
_KEY = re.compile(r"""([A-Za-z0-9_\-]+|"[^"]*"|'[^']*')\s*[.=]""")


def _norm(dotted: str) -> str:
    parts = [p.strip().strip("\"'") for p in dotted.split(".")]
    return ".".join(parts)


class SourceMap:
    """Where tables and keys are in a TOML text (1-based line numbers, or None)."""

    def __init__(self, text: str) -> None:
        self.headers: dict[tuple[str, int | None], int] = {}
        self.keys: dict[tuple[str, int | None, str], int] = {}
        counters: dict[str, int] = {}
        table: tuple[str, int | None] = ("", None)
        in_multiline: str | None = None
        for lineno, raw in enumerate(text.splitlines(), start=1):
            line = raw.strip()
            if in_multiline:
                if line.count(in_multiline) % 2 == 1:
                    in_multiline = None
                continue
            if not line or line.startswith("#"):
                continue
            m = _ARRAY_HEADER.match(line)
            if m:
                name = _norm(m.group(1))
                counters[name] = counters.get(name, -1) + 1
                table = (name, counters[name])
                self.headers.setdefault(table, lineno)
                continue
            m = _TABLE_HEADER.match(line)
            if m:
                name = _norm(m.group(1))
                head = name.split(".")[0]
                table = (name, counters[head]) if head in counters else (name, None)
                self.headers.setdefault(table, lineno)
                continue
            m = _KEY.match(line)
            if m:
                key = m.group(1).strip("\"'")
                self.keys.setdefault((table[0], table[1], key), lineno)
                for quote in ('"""', "'''"):
                    if line.count(quote) % 2 == 1:
                        in_multiline = quote

    def line(self, table: str, index: int | None = None, key: str | None = None) -> int | None:
        """Line of ``key`` in the table (element ``index`` of an array of tables), else of
        the table header, else None."""
        if key is not None:
            first = key.split(".")[0]
            hit = self.keys.get((table, index, first))
            if hit is not None:
                return hit
            if table == "" and index is None:
                hit = self.headers.get((first, None))
                if hit is not None:
                    return hit
        return self.headers.get((table, index))
