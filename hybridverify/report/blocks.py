"""The report as a list of blocks: what the sections produce and the format renderers read.

Blocks are frozen dataclasses, in reading order: :class:`Heading`, :class:`Paragraph`,
:class:`Table` (of :class:`Cell` or plain strings), :class:`Figure` (PNG bytes and a caption),
:class:`Code` (preformatted text), :class:`Bullets` and :class:`Details` (a folded text).
Each renderer (:mod:`~hybridverify.report.html`, :mod:`~hybridverify.report.markdown`,
:mod:`~hybridverify.report.pdf`) handles every kind; a new kind is added here and there.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any, Union

__all__ = ["Cell", "Heading", "Paragraph", "Table", "Figure", "Code", "Bullets", "Details",
           "Block", "table", "safe_name", "cell_text", "unique_figure_names", "figures_of"]


@dataclass(frozen=True)
class Cell:
    """A table cell: text with an optional style (a verdict) and monospace flag."""

    text: str
    cls: str | None = None
    mono: bool = False


@dataclass(frozen=True)
class Heading:
    level: int                      # 1 (the title) to 6
    text: str
    anchor: str | None = None       # level-2 headings with an anchor make the HTML navigation


@dataclass(frozen=True)
class Paragraph:
    text: str
    cls: str | None = None          # "note", or "badge <verdict>"


@dataclass(frozen=True)
class Table:
    headers: tuple[str, ...]
    rows: tuple[tuple[Cell | str, ...], ...]


@dataclass(frozen=True)
class Figure:
    name: str                       # file stem: figures/NAME.png in the Markdown report
    png: bytes
    caption: str


@dataclass(frozen=True)
class Code:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Details:
    summary: str
    text: str


Block = Union[Heading, Paragraph, Table, Figure, Code, Bullets, Details]


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]]) -> Table:
    """A :class:`Table` from lists (cells that are not :class:`Cell` are kept as given)."""
    return Table(tuple(headers), tuple(tuple(r) for r in rows))


def safe_name(name: str) -> str:
    """A file-name-safe stem: runs of other characters become ``_``."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "figure"


def cell_text(c: Any) -> str:
    return c.text if isinstance(c, Cell) else str(c)


def unique_figure_names(blocks: Iterable[Block]) -> list[Block]:
    """The blocks with every figure named safely and uniquely (``name``, ``name-2``, ...)."""
    taken: set[str] = set()
    out: list[Block] = []
    for b in blocks:
        if isinstance(b, Figure):
            base = safe_name(b.name)
            unique, k = base, 1
            while unique in taken:
                k += 1
                unique = f"{base}-{k}"
            taken.add(unique)
            b = replace(b, name=unique)
        out.append(b)
    return out


def figures_of(blocks: Iterable[Block]) -> list[Figure]:
    return [b for b in blocks if isinstance(b, Figure)]
