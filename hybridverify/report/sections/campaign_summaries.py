"""The campaigns given to ``check --campaign DIR``: summary, attainability maps, summary.md.

Left out entirely when no campaign was given.  Each campaign is the mapping of
:func:`hybridverify.report.campaign_output.load_campaign` (dir, summary, markdown, maps).
"""

from __future__ import annotations

from hybridverify.check.report_data import ReportData
from hybridverify.report.blocks import Block, Cell, Details, Figure, Heading, table
from hybridverify.report.value_text import num, value_text

__all__ = ["MAP_CAPTIONS", "blocks"]

MAP_CAPTIONS = {"map_start": "Outcome over the start plane (ROV frame), with the reach-tube cone",
                "map_current": "Fraction docked for each current"}


def _runs(summary: dict) -> str:
    """The number of runs done: ``runs`` is a count, or a table of run counters with ``done``
    (both checked by :func:`~hybridverify.report.campaign_output.check_summary`)."""
    runs = summary.get("runs")
    return str(runs["done"] if isinstance(runs, dict) else runs)


def blocks(data: ReportData) -> list[Block]:
    if not data.campaigns:
        return []
    out: list[Block] = [Heading(2, "Campaigns", "campaigns")]
    for k, camp in enumerate(data.campaigns, 1):
        summ = camp["summary"]
        out.append(Heading(3, f"Campaign {summ.get('campaign', k)}: {_runs(summ)} runs"))
        out.append(table(["runs", "fraction docked", "outcomes", "directory"],
                         [[_runs(summ), num(summ.get("fraction_docked")),
                           value_text(summ.get("outcomes")), Cell(camp["dir"], mono=True)]]))
        for name, png in camp["maps"].items():
            out.append(Figure(f"campaign{k}-{name}", png,
                              MAP_CAPTIONS["map_start"] if name == "map_start"
                              else MAP_CAPTIONS["map_current"]))
        out.append(Details("Campaign summary (summary.md)", camp["markdown"]))
    return out
