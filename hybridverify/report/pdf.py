"""The report as a PDF: its text on A4 pages (monospace), then one page per figure.

Syntax:   data = render_pdf(title, blocks)       # bytes, starting with %PDF
The text pages are :func:`render_text` (tables as aligned columns, no figures); the figure
pages are the PNGs with their captions (matplotlib's ``PdfPages``, no creation date, so the
same report gives the same bytes).
"""

from __future__ import annotations

import io
import textwrap
from collections.abc import Sequence

from hybridverify.report import figures as F
from hybridverify.report.blocks import (Block, Bullets, Code, Heading, Paragraph, Table,
                                        cell_text, figures_of)

__all__ = ["render_text", "render_pdf"]

LINES_PER_PAGE = 80
MAX_LINE = 150


def _table_lines(b: Table) -> list[str]:
    cols = [[str(h)] + [cell_text(r[i]) if i < len(r) else "" for r in b.rows]
            for i, h in enumerate(b.headers)]
    widths = [min(max(len(x) for x in col), 40) for col in cols]
    return ["  ".join(col[k][:w].ljust(w) for col, w in zip(cols, widths))
            for k in range(len(b.rows) + 1)]


def render_text(blocks: Sequence[Block], width: int = 110) -> str:
    """Plain text of the document without figures (the PDF's summary pages)."""
    out: list[str] = []
    for b in blocks:
        if isinstance(b, Heading):
            out += ["", b.text.upper() if b.level <= 2 else b.text]
        elif isinstance(b, Paragraph):
            out += textwrap.wrap(b.text, width) or [""]
        elif isinstance(b, Table):
            out += _table_lines(b)
        elif isinstance(b, Bullets):
            for i in b.items:
                out += textwrap.wrap(i, width, initial_indent="- ", subsequent_indent="  ")
        elif isinstance(b, Code):
            out += b.text.splitlines()
    return "\n".join(out).strip() + "\n"


def render_pdf(title: str, blocks: Sequence[Block]) -> bytes:
    """A PDF: the text of the report on A4 pages, then one page per figure (PdfPages)."""
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    buf = io.BytesIO()
    lines = [ln if len(ln) <= MAX_LINE else ln[:MAX_LINE - 1] + "…"
             for ln in render_text(blocks).splitlines()]
    with PdfPages(buf, metadata={"Title": title, "CreationDate": None}) as pdf:
        for start in range(0, max(len(lines), 1), LINES_PER_PAGE):
            fig = plt.figure(figsize=(8.27, 11.69))
            fig.text(0.04, 0.97, "\n".join(lines[start:start + LINES_PER_PAGE]), va="top",
                     ha="left", family="monospace", fontsize=6)
            pdf.savefig(fig)
            plt.close(fig)
        for f in figures_of(blocks):
            img = mpimg.imread(io.BytesIO(f.png), format="png")
            h, w = img.shape[:2]
            cap = 0.5
            fig = plt.figure(figsize=(w / F.DPI, h / F.DPI + cap))
            ax = fig.add_axes((0.0, 0.0, 1.0, (h / F.DPI) / (h / F.DPI + cap)))
            ax.imshow(img)
            ax.axis("off")
            fig.text(0.5, 1.0 - 0.1 * cap / (h / F.DPI + cap), textwrap.fill(f.caption, 140),
                     ha="center", va="top", fontsize=7)
            pdf.savefig(fig, dpi=F.DPI)
            plt.close(fig)
    return buf.getvalue()
