"""The block model and its three renderers, on small hand-made documents."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

import hybridverify.report as report_pkg
from hybridverify.report.blocks import (Bullets, Cell, Code, Details, Figure, Heading,
                                        Paragraph, figures_of, table, unique_figure_names)
from hybridverify.report.html import render_html
from hybridverify.report.markdown import render_markdown
from hybridverify.report.pdf import render_text

PNG = b"\x89PNG\r\n\x1a\nfake"

BLOCKS = [
    Heading(1, "Safety report: p"),
    Heading(2, "Verdicts", "verdicts"),
    Paragraph("a < b & c", "note"),
    table(["Name", "Verdict"], [["x|y", Cell("violated", cls="violated")],
                                ["z", Cell("f(x)", mono=True)]]),
    Figure("fig a", PNG, "caption one"),
    Figure("fig a", PNG, "caption two"),
    Code("line 1\nline 2"),
    Bullets(("first", "second")),
    Details("DOT", "digraph {}"),
]


def test_blocks_are_frozen():
    with pytest.raises(dataclasses.FrozenInstanceError):
        BLOCKS[0].text = "other"                       # type: ignore[misc]


def test_figure_names_are_made_safe_and_unique():
    named = unique_figure_names(BLOCKS)
    assert [f.name for f in figures_of(named)] == ["fig_a", "fig_a-2"]
    assert [f.caption for f in figures_of(named)] == ["caption one", "caption two"]
    assert [f.name for f in figures_of(BLOCKS)] == ["fig a", "fig a"]    # input unchanged


def test_html_escapes_styles_and_navigates():
    text = render_html("t <1>", unique_figure_names(BLOCKS))
    assert "<title>t &lt;1&gt;</title>" in text
    assert '<nav><a href="#verdicts">Verdicts</a></nav>' in text
    assert '<p class="note">a &lt; b &amp; c</p>' in text
    assert '<td class="violated">violated</td>' in text
    assert '<td class="mono">f(x)</td>' in text
    assert text.count("data:image/png;base64,") == 2
    assert '<figure id="fig-fig_a-2">' in text
    assert "<details><summary>DOT</summary><pre>digraph {}</pre></details>" in text


def test_markdown_cells_figures_and_details():
    md = render_markdown(unique_figure_names(BLOCKS))
    assert "| x\\|y | **violated** |" in md and "| z | `f(x)` |" in md
    assert "![caption two](figures/fig_a-2.png)" in md
    assert "```\nline 1\nline 2\n```" in md and "- first\n- second" in md
    assert md.startswith("# Safety report: p\n")


def test_text_has_no_figures_and_aligned_tables():
    text = render_text(BLOCKS)
    assert "caption" not in text and "VERDICTS" in text
    lines = text.splitlines()
    header = next(ln for ln in lines if ln.startswith("Name"))
    row = next(ln for ln in lines if ln.startswith("x|y"))
    assert header.index("Verdict") == row.index("violated")


def _report_modules() -> list[Path]:
    return sorted(Path(report_pkg.__file__).parent.rglob("*.py"))


def _reraises(handler: ast.ExceptHandler) -> bool:
    """A handler that cleans up and re-raises what it caught (atomic writing does)."""
    last = handler.body[-1]
    return isinstance(last, ast.Raise) and last.exc is None


def test_report_layer_neither_recomputes_nor_swallows_errors():
    """The report formats the check layer's ReportData: it imports no domain layer (the
    vehicles, their control, simulation or reach tubes) and catches no bare Exception."""
    domain = ("hybridverify.sim", "hybridverify.vehicles", "hybridverify.reach",
              "hybridverify.control")
    assert len(_report_modules()) > 10
    for path in _report_modules():
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module:
                assert not node.module.startswith(domain), f"{path.name} imports {node.module}"
            if isinstance(node, ast.Import):
                for alias in node.names:
                    assert not alias.name.startswith(domain), f"{path.name}: {alias.name}"
            if isinstance(node, ast.ExceptHandler) and not _reraises(node):
                caught = ast.unparse(node.type) if node.type is not None else "everything"
                assert caught not in ("Exception", "BaseException", "everything"), \
                    f"{path.name} line {node.lineno} swallows {caught}"
