"""The report as Markdown, figures referenced as ``figures/NAME.png`` (written beside it).

Syntax:   text = render_markdown(blocks)
Verdict cells are bold, monospace cells in backticks; a folded block is an HTML
``<details>`` element (GitHub and most viewers show it folded).
"""

from __future__ import annotations

import html
from collections.abc import Sequence

from hybridverify.report.blocks import (Block, Bullets, Cell, Code, Details, Figure, Heading,
                                        Paragraph, Table, cell_text)
from hybridverify.report.value_text import VERDICTS

__all__ = ["FIGURE_DIR", "render_markdown"]

FIGURE_DIR = "figures"


def _cell(c: Cell | str) -> str:
    text = cell_text(c).replace("|", "\\|").replace("\n", " ")
    if isinstance(c, Cell) and c.cls in VERDICTS and text:
        return f"**{text}**"
    if isinstance(c, Cell) and c.mono and text:
        return f"`{text}`"
    return text


def render_markdown(blocks: Sequence[Block], figure_dir: str = FIGURE_DIR) -> str:
    """Markdown; figures referenced as ``figures/NAME.png`` (written alongside)."""
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out += ["#" * b.level + " " + b.text, ""]
        elif isinstance(b, Paragraph):
            out += [b.text, ""]
        elif isinstance(b, Table):
            out.append("| " + " | ".join(_cell(h) for h in b.headers) + " |")
            out.append("|" + "|".join("---" for _ in b.headers) + "|")
            out += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in b.rows]
            out.append("")
        elif isinstance(b, Figure):
            out += [f"![{b.caption}]({figure_dir}/{b.name}.png)", "", f"*{b.caption}*", ""]
        elif isinstance(b, Code):
            out += ["```", b.text, "```", ""]
        elif isinstance(b, Bullets):
            out += [f"- {i}" for i in b.items] + [""]
        elif isinstance(b, Details):
            out += [f"<details><summary>{html.escape(b.summary)}</summary>", "", "```", b.text,
                    "```", "", "</details>", ""]
    return "\n".join(out).rstrip() + "\n"
