"""How to reproduce the check: the command, the platform, versions, input hashes, timings.

It comes last: its timings include the time the report's figures took to draw
(``figure_seconds``, measured by :func:`hybridverify.report.render.write_report`).
"""

from __future__ import annotations

import platform

from hybridverify.check.report_data import ReportData
from hybridverify.report.blocks import Block, Cell, Code, Heading, Paragraph, table
from hybridverify.report.value_text import num

__all__ = ["blocks"]


def blocks(data: ReportData, figure_seconds: float) -> list[Block]:
    out: list[Block] = [Heading(2, "Reproducibility", "reproducibility"), Paragraph("Command:"),
                        Code(data.command or "–")]
    out.append(table(["Item", "Value"],
                     [["Automaton file", Cell(str(data.file), mono=True)],
                      ["Certificate", Cell(str(data.certificate_path or "–"), mono=True)],
                      ["Platform", f"{platform.platform()} (Python {platform.python_version()})"]]))
    if data.versions:
        out += [Heading(3, "Package and dependency versions"),
                table(["Package", "Version"], [[k, v] for k, v in data.versions.items()])]
    if data.hashes:
        out += [Heading(3, "Input hashes (sha256)"),
                table(["Input", "sha256"],
                      [[k, Cell(str(v), mono=True)] for k, v in data.hashes.items()])]
    timings = {**data.timings, "report figures": figure_seconds}
    out += [Heading(3, "Timings (s)"),
            table(["Step", "Seconds"], [[k, num(v, ".2f")] for k, v in timings.items()])]
    return out
