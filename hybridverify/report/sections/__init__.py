"""The sections of the safety report, in reading order.

Each body section is a function ``blocks(data: ReportData) -> list[Block]``; a new section
(an envelope section, say) is one module here and one entry in :data:`BODY_SECTIONS`.  The
reproducibility section closes the report (:func:`reproducibility.blocks` also takes the
time the body took to draw).
"""

from __future__ import annotations

from collections.abc import Callable

from hybridverify.check.report_data import ReportData
from hybridverify.report.blocks import Block
from hybridverify.report.sections import (automaton_paths, campaign_summaries, cases,
                                          certificate_summary, envelope, overview,
                                          reproducibility, thesis_comparison, verdict_tables)

__all__ = ["Section", "BODY_SECTIONS", "reproducibility"]

Section = Callable[[ReportData], list[Block]]

BODY_SECTIONS: tuple[Section, ...] = (
    overview.blocks,             # title, what was checked, the verdict badge
    verdict_tables.blocks,             # problem, cases, properties, counterexamples
    envelope.blocks,             # the envelope search: map, evidence, worst cases
    cases.blocks,                # each case's facts and figures
    automaton_paths.blocks,      # the automaton with the paths taken, DOT source
    certificate_summary.blocks,  # what the certificate claims
    campaign_summaries.blocks,   # campaigns given to check --campaign (if any)
    thesis_comparison.blocks,    # beside the thesis' Tables 6.2-6.6
)
