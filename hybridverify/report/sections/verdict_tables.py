"""The verdicts: the problem's, each case's with its properties, the certificate's
properties, the counterexamples and the static-check findings."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from hybridverify.check.report_data import ReportData
from hybridverify.check.results import judged
from hybridverify.report.blocks import Block, Bullets, Cell, Heading, Paragraph, table
from hybridverify.report.value_text import num, short, verdict_cell
from hybridverify.verdicts import Status

__all__ = ["blocks", "state_text"]

_STATE_KEYS = ("x_rel", "y_rel", "z_rel", "psi_rel", "dist_dock", "dist_rov", "dock_offset",
               "closing_speed", "body_clearance", "brs_margin")


def _prop_cell(p: Any) -> Cell:
    """verdict (margin) of one property, styled by its contribution to the case verdict."""
    if p is None:
        return Cell("–")
    if getattr(p, "vacuous", False):
        detail = "vacuous"
    else:
        detail = num(p.margin, ".3g") if p.margin is not None else ""
    text = p.status + (f" ({detail})" if detail else "")
    if p.expected != Status.HOLDS:
        text += f", expected {p.expected}"
    return Cell(text, cls=judged(p))


def state_text(ce: Mapping[str, Any]) -> str:
    """The counterexample's state: the ROV-frame quantities when present, else the vector."""
    values = ce.get("values") or {}
    picked = [(k, values[k]) for k in _STATE_KEYS if k in values]
    if not picked and isinstance(values, Mapping):
        picked = [(k, v) for k, v in values.items()
                  if isinstance(v, (int, float)) and not isinstance(v, bool)][:8]
    if picked:
        return ", ".join(f"{k}={num(v, '.4g')}" for k, v in picked)
    state = ce.get("state")
    if isinstance(state, (list, tuple)) and state:
        head = ", ".join(num(x, ".4g") for x in state[:12])
        return f"[{head}{', …' if len(state) > 12 else ''}]"
    return "–"


def _case_rows(data: ReportData) -> tuple[list[str], list[list[Any]]]:
    prop_names: list[str] = []
    for c in data.cases:
        for name in c.result.properties:
            if name not in prop_names:
                prop_names.append(name)
    dock_headers = ["Dock time (s)", "Final distance (m)"] if data.docking else []
    headers = (["Case", "Description", "Expected", "Outcome"] + dock_headers
               + ["Worst margin", "Verdict"] + prop_names)
    rows = []
    for view in data.cases:
        c = view.result
        dock = ([num(c.dock_time, ".2f"), num(c.final_distance, ".4f")] if data.docking
                else [])
        rows.append([str(c.case), short(c.label, 60), str(c.expected_outcome or "–"),
                     Cell(c.outcome, cls=None if c.outcome_as_expected else "violated")]
                    + dock + [num(c.worst_margin, ".3g"), verdict_cell(c.status)]
                    + [_prop_cell(c.properties.get(n)) for n in prop_names])
    return headers, rows


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Verdicts", "verdicts")]
    out.append(table(["Problem", "Verdict", "Cases", "Certificate properties"],
                     [[data.problem, verdict_cell(data.status), str(len(data.cases)),
                       str(len(data.certificate_properties))]]))
    if data.status == Status.UNKNOWN:
        out.append(Paragraph("At least one property could not be decided (unknown). An "
                             "unknown verdict is never rounded up to holds.", "note"))
    headers, rows = _case_rows(data)
    out += [Heading(3, "Cases"), table(headers, rows),
            Paragraph("Each property cell gives its verdict and its robustness margin (the STL "
                      "robustness at t = 0, in the units of its predicates); a property that "
                      "is expected to fail and fails counts as holding.", "note")]
    # what the verdicts rest on between the 20 Hz samples (docs/automata-format.md)
    notes = sorted({p.between_samples.split(". Assumes: ")[1] for c in data.cases
                    for p in c.result.properties.values()
                    if ". Assumes: " in (getattr(p, "between_samples", None) or "")})
    out += [Paragraph(f"Between samples, the case verdicts assume: {n}.", "note") for n in notes]
    a = data.automaton
    if a is not None and a.properties:
        out += [Heading(3, "Properties checked on every case"),
                table(["Property", "Formula", "Expected", "Meaning"],
                      [[p.name, Cell(p.text, mono=True), p.expect, p.description or "–"]
                       for p in a.properties])]
    if data.certificate_properties:
        out += [Heading(3, "Certificate properties"),
                table(["Property", "Verdict", "Margin", "Reason"],
                      [[p.name, verdict_cell(p.status), num(p.margin, ".4g"), p.reason]
                       for p in data.certificate_properties])]
    out.append(Heading(3, "Counterexamples"))
    if not data.counterexamples:
        out.append(Paragraph("None: no property is violated."))
    else:
        out.append(table(
            ["Case", "Property", "Verdict", "Time (s)", "Mode", "State", "Reason"],
            [[str(ce.get("case", "–")), str(ce.get("property", "–")),
              verdict_cell(ce.get("verdict")), num(ce.get("time"), ".2f"),
              str(ce.get("mode") or "–"), Cell(state_text(ce), mono=True),
              str(ce.get("reason", ""))] for ce in data.counterexamples]))
    if data.findings:
        out += [Heading(3, "Static-check findings"), Bullets(tuple(data.findings))]
    return out
