"""What the certificate claims, as issued: its free-form summary as tables and figures.

Plain values become an item/value table; a list of records a table (one per ``kind`` when
they have one); a mapping of flat mappings a table with one row per key; a mapping with a
time axis ``t`` a figure (a margin figure for a margin, which must stay above zero); anything
else nested a sub-section.  Empty containers are left out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.check.report_data import ReportData
from hybridverify.report import figures as F
from hybridverify.report.blocks import Block, Cell, Figure, Heading, Paragraph, table
from hybridverify.report.value_text import (VERDICTS, is_box, is_numeric_list, value_text,
                                            verdict_cell)

__all__ = ["MAX_CERT_FIGURES", "KIND_TITLES", "blocks", "summary_blocks"]

MAX_CERT_FIGURES = 6        # certificate time series drawn

KIND_TITLES = {
    "lyapunov_lmi": "Lyapunov LMIs: common quadratic Lyapunov functions and decay rate alpha",
    "sliding_condition": "Sliding conditions: the state boxes on which reaching is proved",
    "crosstrack_sliding": "Cross-track sliding condition: verified box",
    "matching": "Matching condition (2.92)",
    "attainability": "Attainability (Theorem 6, (5.48)): margin over time",
    "trace": "Trace claims: the properties judged on each simulated case",
}


def _is_series(v: Any) -> bool:
    """A dict with a time axis ``t`` and at least one numeric list of the same length."""
    if not isinstance(v, Mapping) or not is_numeric_list(v.get("t")) or len(v["t"]) < 2:
        return False
    n = len(v["t"])
    return any(k != "t" and is_numeric_list(x) and len(x) == n for k, x in v.items())


def _is_empty(v: Any) -> bool:
    return isinstance(v, (Mapping, list, tuple)) and len(v) == 0


def _is_records(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _is_nested(v: Any) -> bool:
    """A value that gets its own sub-section rather than a table cell."""
    return _is_series(v) or _is_records(v) or (isinstance(v, Mapping) and not is_box(v)
                                                and not _is_empty(v))


def _is_flat(v: Any) -> bool:
    """A mapping of plain values (one table row), e.g. a verdict {status, margin, reason}."""
    return (isinstance(v, Mapping) and not is_box(v) and not _is_series(v) and bool(v)
            and not any(_is_nested(x) for x in v.values()))


def _pretty_kind(kind: str) -> str:
    return KIND_TITLES.get(kind, kind.replace("_", " ").capitalize() + " claims")


def _looks_status(key: str, v: Any) -> bool:
    return key in ("verdict", "status") and v in VERDICTS


class _SummaryBlocks:
    """Collects the blocks of a summary, walking it depth first (at most MAX_CERT_FIGURES
    figures)."""

    def __init__(self) -> None:
        self.blocks: list[Block] = []
        self.figures = 0

    def series(self, name: str, s: Mapping[str, Any], claimed: Any = None) -> None:
        """A time series as a figure; ``claimed`` is the margin its claim states (the plot's
        minimum is compared with it, and a disagreement is said in the caption)."""
        if self.figures >= MAX_CERT_FIGURES:
            return
        n = len(s["t"])
        t = np.asarray(s["t"], dtype=float)
        arrays = {k: np.asarray(x, dtype=float) for k, x in s.items()
                  if k != "t" and is_numeric_list(x) and len(x) == n}
        margins = {k: x for k, x in arrays.items() if "margin" in k}
        self.figures += 1
        fname = f"certificate-{name}"
        if len(margins) == 1:
            (k, m), = margins.items()
            caption = f"{name}: {k} against time (must stay above zero)."
            if isinstance(claimed, (int, float)) and m.size and math.isfinite(claimed) \
                    and abs(float(np.min(m)) - float(claimed)) > 1e-6 * max(1.0, abs(claimed)):
                caption += (f" Note: the minimum of this series ({float(np.min(m)):.4g}) is not "
                            f"the claim's margin ({claimed:.4g}); the series in the summary is "
                            "not the claim's own margin.")
            self.blocks.append(Figure(fname, F.margin_figure(t, m, f"{name}: {k}"), caption))
        else:
            self.blocks.append(Figure(fname, F.series_figure(t, arrays, name),
                                      f"{name}: " + ", ".join(arrays) + " against time."))

    def mapping(self, title: str | None, d: Mapping[str, Any], level: int) -> None:
        if title:
            self.blocks.append(Heading(min(level, 6), title))
            level += 1
        simple = [(k, v) for k, v in d.items() if not _is_nested(v) and not _is_empty(v)]
        if simple:
            self.blocks.append(table(
                ["Item", "Value"],
                [[k, verdict_cell(v) if _looks_status(k, v)
                  else Cell(value_text(v), mono=k in ("sha256", "digest"))] for k, v in simple]))
        nested = [(k, v) for k, v in d.items() if _is_nested(v)]
        flat = [(k, v) for k, v in nested if _is_flat(v)]
        if flat and len(flat) == len(nested) and len(flat) > 1 and not simple:
            self.table(None, [{"name": k, **v} for k, v in flat], level)
            return
        for k, v in nested:
            if _is_series(v):
                self.series(str(k), v)
            elif _is_records(v):
                self.records(str(k), list(v), level)
            elif all(_is_flat(x) for x in v.values()) and len(v) > 0:
                self.table(str(k), [{"name": kk, **vv} for kk, vv in v.items()], level)
            else:
                self.mapping(str(k), v, level)

    def records(self, title: str, rows: list[Mapping[str, Any]], level: int) -> None:
        kinds = [r.get("kind") for r in rows]
        if all(isinstance(k, str) for k in kinds):
            for kind in dict.fromkeys(kinds):
                self.table(_pretty_kind(kind), [r for r in rows if r.get("kind") == kind],
                           level)
        else:
            self.table(title, rows, level)

    def table(self, title: str | None, rows: list[Mapping[str, Any]], level: int) -> None:
        if title:
            self.blocks.append(Heading(min(level, 6), title))
        cols: list[str] = []
        for r in rows:
            for k, v in r.items():
                if k not in cols and k != "kind" and not _is_series(v):
                    cols.append(k)
        cols = [k for k in cols
                if any(r.get(k) is not None and not _is_empty(r.get(k)) for r in rows)]
        self.blocks.append(table(cols, [[verdict_cell(r.get(k)) if _looks_status(k, r.get(k))
                                         else Cell(value_text(r.get(k)), mono=k in ("id", "name"))
                                         for k in cols] for r in rows]))
        for r in rows:
            for k, v in r.items():
                if _is_series(v):
                    self.series(str(r.get("id") or r.get("name") or title), v,
                                r.get("min_margin", r.get("margin")))


def summary_blocks(summary: Mapping[str, Any], level: int = 3) -> list[Block]:
    """A certificate summary as tables (sub-headings from ``level``) and figures."""
    walker = _SummaryBlocks()
    walker.mapping(None, summary, level)
    return walker.blocks


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Certificate", "certificate")]
    if data.certificate_path:
        out.append(Paragraph(f"Certificate file: {data.certificate_path} (check it with "
                             f"`hybridverify verify {data.certificate_path}`)."))
    summary = data.certificate_summary
    if not summary and not data.certificate_properties:
        out.append(Paragraph("No certificate was issued for this check (an ODE automaton, or "
                             "certification was skipped).", "note"))
        return out
    if not summary:
        out.append(Paragraph("The certificate layer gave no summary.", "note"))
        return out
    out.append(Paragraph("What the certificate claims, as issued; `hybridverify verify` "
                         "re-checks every claim with the independent checker.", "note"))
    return out + summary_blocks(summary)
