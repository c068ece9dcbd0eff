"""The automaton, drawn once per distinct path the cases took, and its DOT source."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from hybridverify.check.report_data import Absent, CaseReport, ReportData
from hybridverify.report import figures as F
from hybridverify.report.blocks import Block, Details, Figure, Heading, Paragraph

__all__ = ["MAX_PATH_FIGURES", "blocks"]

MAX_PATH_FIGURES = 6        # distinct automaton paths drawn; the others are listed


@dataclass(frozen=True)
class _EdgeName:
    name: str


@dataclass(frozen=True)
class _Jump:
    edge: _EdgeName


class _TakenPath:
    """What :func:`hybridverify.automata.draw.draw` reads from a trace: the jumps' edge names
    and the mode sequence (so both the edges and the modes of the path are highlighted)."""

    def __init__(self, edges: Sequence[str], modes: Sequence[str]) -> None:
        self.jumps = [_Jump(_EdgeName(e)) for e in edges]
        self._modes = list(modes)

    def mode_sequence(self) -> list[str]:
        return list(self._modes)


def _paths(cases: Sequence[CaseReport]) -> dict[tuple[str, ...], list[CaseReport]]:
    """The cases grouped by the edges they jumped, in order of first appearance."""
    groups: dict[tuple[str, ...], list[CaseReport]] = {}
    for view in cases:
        groups.setdefault(tuple(j["edge"] for j in view.result.jumps), []).append(view)
    return groups


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Automaton", "automaton")]
    a = data.automaton
    if a is None:
        out.append(Paragraph("The automaton was not available to draw.", "note"))
        return out
    out.append(Paragraph(f"{a.name}: {len(a.modes)} modes, {len(a.edges)} edges. Red: the path "
                         "the run took (modes visited, edges jumped); dashed edges wait for an "
                         "input event."))
    for k, (edges, views) in enumerate(_paths(data.cases).items()):
        keys = ", ".join(v.key for v in views)
        label = "case" + ("s" if len(views) > 1 else "") + " " + keys
        modes = views[0].result.modes
        if k >= MAX_PATH_FIGURES:
            out.append(Paragraph(f"Path of {label}: " + " → ".join(modes)))
            continue
        png = F.automaton_figure(a, _TakenPath(edges, modes), title=f"{a.name}: path of {label}")
        out.append(Figure(f"automaton-path{k + 1}", png,
                          f"The automaton with the path of {label}: " + " → ".join(modes)))
    if not isinstance(data.dot_source, Absent):
        out.append(Details("Graphviz DOT source (also in automaton.dot)", data.dot_source))
    return out
