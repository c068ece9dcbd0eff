"""The report's opening: title, description, what was checked and the verdict badge."""

from __future__ import annotations

from hybridverify.check.report_data import ReportData
from hybridverify.report.blocks import Block, Heading, Paragraph

__all__ = ["title", "blocks"]


def title(data: ReportData) -> str:
    return f"Safety report: {data.problem}"


def _property_count(data: ReportData) -> int:
    if data.automaton is not None:
        return len(data.automaton.properties or ())
    return len({n for c in data.cases for n in c.result.properties})


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(1, title(data))]
    if data.description:
        out.append(Paragraph(data.description))
    nprops = _property_count(data)
    ncert = len(data.certificate_properties)
    out.append(Paragraph(
        f"Checked: {len(data.cases)} case(s) of {data.file}, {nprops} propert"
        f"{'y' if nprops == 1 else 'ies'} per case, and {ncert} certificate propert"
        f"{'y' if ncert == 1 else 'ies'}."))
    out.append(Paragraph(f"Verdict: {data.status.upper()}", cls=f"badge {data.status}"))
    return out
