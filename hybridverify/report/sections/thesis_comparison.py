"""Our results beside the thesis' Tables 6.2-6.6 (:mod:`hybridverify.report.thesis`), and the
mean final distance against the thesis' target."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hybridverify.check.report_data import ReportData
from hybridverify.report import thesis
from hybridverify.report.blocks import Block, Heading, Paragraph, table
from hybridverify.report.value_text import num

__all__ = ["blocks", "comparison_json", "mean_text"]

_HEADERS = ["Case", "Table", "Docked", "Thesis docked", "Time (s)", "Thesis time",
            "Distance (m)", "Thesis distance", "Δ distance", "Offset y", "Thesis y",
            "Offset z", "Thesis z"]


def _rows(data: ReportData) -> list[thesis.ComparisonRow]:
    return thesis.compare([c.result for c in data.cases])


def comparison_json(data: ReportData) -> dict[str, Any]:
    """The comparison for report.json: the rows and the mean distances."""
    rows = _rows(data)
    return {"rows": [r.to_dict() for r in rows], "mean": thesis.mean_distance(rows)}


def mean_text(m: Mapping[str, Any]) -> str:
    """One sentence on the mean final distance, ours against the thesis'."""
    if m["cases"] == 0:
        text = "None of these cases docked in both the thesis and our run."
    else:
        text = (f"Mean final distance over the {m['cases']} case(s) both docked: ours "
                f"{m['ours']:.4f} m, the thesis' {m['thesis']:.4f} m.")
    if m["missed"]:
        text += " Not docked here although the thesis docked: " + ", ".join(m["missed"]) + "."
    text += (f" Target: the thesis' mean over its {m['reference_cases']} docking cases, "
             f"{m['reference']:.3f} m")
    if m["complete"]:
        text += " — " + ("beaten." if m["beats_reference"] else "not beaten.")
    else:
        text += f" (this report covers {m['cases']} of them)."
    return text


def _row(r: thesis.ComparisonRow) -> list[str]:
    t = r.thesis
    return [r.case, "–" if t is None else t.table, num(r.docked),
            "not in the thesis" if t is None else num(t.docked),
            num(r.time, ".2f"), "–" if t is None else num(t.time, ".2f"),
            num(r.distance, ".4f"), "–" if t is None else num(t.distance, ".4f"),
            num(r.distance_delta, "+.4f"),
            num(r.offset_y, "+.4f"), "–" if t is None else num(t.offset_y, "+.4f"),
            num(r.offset_z, "+.4f"), "–" if t is None else num(t.offset_z, "+.4f")]


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Beside the thesis (Tables 6.2-6.6)", "thesis")]
    rows = _rows(data)
    if not any(r.in_thesis for r in rows):
        out.append(Paragraph("The thesis has no results for these cases.", "note"))
        return out
    out.append(table(_HEADERS, [_row(r) for r in rows]))
    out.append(Paragraph(mean_text(thesis.mean_distance(rows))))
    return out
