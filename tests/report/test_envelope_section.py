"""The report's envelope section (hybridverify/report/sections/envelope.py): an ODE automaton
gets its own properties' columns and a map over its inputs, no docking columns; a check
without a search says why there is none."""

from pathlib import Path

import hybridverify as hv
from hybridverify.check.report_data import Absent, EnvelopeReport, report_data
from hybridverify.report.blocks import Figure, Table, cell_text
from hybridverify.report.render import write_report
from hybridverify.report.sections import envelope


def _section(md: str) -> str:
    return md[md.index("\n## Envelope search"):md.index("\n## Cases")]


def test_ode_envelope_section_has_its_own_property_columns(tmp_path):
    result = hv.check_problem("thermostat", envelope_runs=6, jobs=1)
    data = report_data(result)
    assert isinstance(data.envelope, EnvelopeReport) and not data.envelope.docking
    blocks = envelope.blocks(data)
    tables = [b for b in blocks if isinstance(b, Table)]
    worst = next(t for t in tables if t.headers[0] == "Property" and "Mode" in t.headers)
    assert worst.headers[-2:] == ("in_band", "keeps_heating")
    assert not any("Dock time" in h for t in tables for h in t.headers)
    evidence = next(t for t in tables if "Envelope (search)" in t.headers)
    assert [cell_text(r[0]) for r in evidence.rows] == ["in_band", "keeps_heating"]
    figures = {b.name for b in blocks if isinstance(b, Figure)}
    assert "envelope-map" in figures and "envelope-in_band-states" in figures
    md = Path(write_report(result, tmp_path / "r", ("md",))["md"])
    section = _section(md.read_text(encoding="utf-8"))
    assert "no counterexample found in 6 runs" in section and "proved" not in section.lower()
    assert "hybridverify simulate thermostat --case 1 --set=T=" in section


def test_without_a_search_the_section_says_why(problem1_result):
    data = report_data(problem1_result)
    assert isinstance(data.envelope, Absent)
    blocks = envelope.blocks(data)
    assert len(blocks) == 2 and "not searched" in blocks[1].text
