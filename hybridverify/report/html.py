"""The report as one self-contained HTML page: inline CSS, figures as base64 PNG data URIs.

Syntax:   text = render_html(title, blocks)
Nothing external is referenced (no links, scripts or remote images), so the file can be
mailed or archived alone.  Level-2 headings with an anchor make the navigation bar under the
title.  Verdict cells are coloured by their class (``holds``, ``violated``, ``unknown``).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence

from hybridverify.report.blocks import (Block, Bullets, Cell, Code, Details, Figure, Heading,
                                        Paragraph, Table)

__all__ = ["CSS", "render_html"]

CSS = """
body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1200px;
padding:1em 2em;color:#222;line-height:1.4}
h1{border-bottom:2px solid #444;padding-bottom:.2em}h2{border-bottom:1px solid #bbb;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.86em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f2f2f2}tr:nth-child(even) td{background:#fafafa}
.holds{background:#dff0d8 !important;color:#1d5e1d;font-weight:600}
.violated{background:#f8d7da !important;color:#8a1c24;font-weight:600}
.unknown{background:#fff3cd !important;color:#7a5b00;font-weight:600}
.badge{display:inline-block;padding:.15em .7em;border-radius:.3em;font-size:1.1em}
code,pre,.mono{font-family:SFMono-Regular,Consolas,Menlo,monospace;font-size:.9em}
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;white-space:pre-wrap}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.85em;color:#555}nav{font-size:.9em;margin:.5em 0 1em}
.note{color:#555;font-size:.9em}
"""

_e = html.escape


def _cell(c: Cell | str) -> str:
    if isinstance(c, Cell):
        classes = " ".join(x for x in (c.cls, "mono" if c.mono else None) if x)
        attr = f' class="{_e(classes)}"' if classes else ""
        return f"<td{attr}>{_e(c.text)}</td>"
    return f"<td>{_e(str(c))}</td>"


def _table(b: Table) -> list[str]:
    out = ["<table><thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in b.headers)
           + "</tr></thead><tbody>"]
    out += ["<tr>" + "".join(_cell(c) for c in row) + "</tr>" for row in b.rows]
    out.append("</tbody></table>")
    return out


def _figure(b: Figure) -> str:
    data = base64.b64encode(b.png).decode("ascii")
    return (f'<figure id="fig-{_e(b.name)}"><img alt="{_e(b.caption)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{_e(b.caption)}'
            "</figcaption></figure>")


def render_html(title: str, blocks: Sequence[Block]) -> str:
    """Self-contained HTML: inline CSS, figures as base64 PNG data URIs, nothing external."""
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{_e(title)}</title>", f"<style>{CSS}</style></head><body>"]
    nav = [(b.anchor, b.text) for b in blocks
           if isinstance(b, Heading) and b.level == 2 and b.anchor]
    for b in blocks:
        if isinstance(b, Heading):
            ident = f' id="{_e(b.anchor)}"' if b.anchor else ""
            out.append(f"<h{b.level}{ident}>{_e(b.text)}</h{b.level}>")
            if b.level == 1 and nav:
                out.append("<nav>" + " &middot; ".join(
                    f'<a href="#{_e(a)}">{_e(t)}</a>' for a, t in nav) + "</nav>")
        elif isinstance(b, Paragraph):
            out.append(f'<p class="{_e(b.cls)}">{_e(b.text)}</p>' if b.cls
                       else f"<p>{_e(b.text)}</p>")
        elif isinstance(b, Table):
            out += _table(b)
        elif isinstance(b, Figure):
            out.append(_figure(b))
        elif isinstance(b, Code):
            out.append(f"<pre>{_e(b.text)}</pre>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{_e(i)}</li>" for i in b.items) + "</ul>")
        elif isinstance(b, Details):
            out.append(f"<details><summary>{_e(b.summary)}</summary><pre>{_e(b.text)}</pre>"
                       "</details>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
