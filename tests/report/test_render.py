"""The safety report: self-contained HTML, Markdown with PNGs, JSON, atomic replacement."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from hybridverify.automata.properties import Counterexample, PropertyResult
from hybridverify.cli.cmd_check import summary_table
from hybridverify.errors import InputError
from hybridverify.check.report_data import report_data, tube_geometry
from hybridverify.report import atomic, render
from hybridverify.report import figures as F
from hybridverify.report.blocks import figures_of
from hybridverify.report.render import parse_formats, write_report
from hybridverify.report.sections.cases import case_series
from hybridverify.report.sections.certificate_summary import summary_blocks

from report_helpers import make_result

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def rendered(problem1_result, tmp_path_factory):
    out = tmp_path_factory.mktemp("reports") / "problem1"
    paths = write_report(problem1_result, out, ("html", "md"))
    return out, paths


def test_writes_what_it_returns(rendered, problem1_result):
    out, paths = rendered
    assert set(paths) == {"html", "md", "json"}
    for p in paths.values():
        assert Path(p).is_file()
    assert problem1_result.report_paths == {}         # the input is left alone
    assert problem1_result.certificate_path is None


def test_html_is_self_contained(rendered):
    out, _ = rendered
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "data:image/png;base64," in text
    assert 'src="http' not in text and "src='http" not in text
    assert "<link" not in text and "<script" not in text and "url(" not in text
    imgs = re.findall(r'<img [^>]*src="([^"]*)"', text)
    assert imgs and all(src.startswith("data:image/png;base64,") for src in imgs)


def test_html_has_verdicts_first_and_case_rows(rendered, problem1_result):
    out, _ = rendered
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "Safety report: problem1" in text
    c = problem1_result.cases[0]
    assert c.status == "holds"
    assert '<td class="holds">holds</td>' in text
    # the case row: number, expected and outcome, dock time and final distance
    row = re.search(r"<tr><td>1</td>.*?</tr>", text)
    assert row is not None
    assert f"{c.dock_time:.2f}" in row.group(0) and f"{c.final_distance:.4f}" in row.group(0)
    assert "docked" in row.group(0)
    for name in c.properties:
        assert name in text
    # order: verdicts, then cases, automaton, certificate, thesis, reproducibility
    marks = ['id="verdicts"', 'id="cases"', 'id="automaton"', 'id="certificate"',
             'id="thesis"', 'id="reproducibility"']
    pos = [text.index(m) for m in marks]
    assert pos == sorted(pos)
    assert "hybridverify check problem1" in text
    assert "0" * 64 in text                      # the input hash


def test_markdown_references_existing_pngs(rendered):
    out, _ = rendered
    md = (out / "report.md").read_text(encoding="utf-8")
    refs = re.findall(r"!\[[^\]]*\]\((figures/[^)]+\.png)\)", md)
    assert len(refs) >= 5               # four case figures and the automaton
    for ref in refs:
        data = (out / ref).read_bytes()
        assert data.startswith(PNG)
    assert "| 1 |" in md and "**holds**" in md
    assert "case1-trajectory.png" in md and "automaton-path1.png" in md


def test_report_json(rendered, problem1_result):
    out, paths = rendered
    data = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert data["problem"] == "problem1"
    assert data["verdict"] == problem1_result.status
    assert data["report"]["format"] == render.REPORT_FORMAT
    assert data["reports"] == paths
    assert data["cases"][0]["dock_time"] == pytest.approx(problem1_result.cases[0].dock_time)
    rows = data["report"]["thesis"]["rows"]
    assert rows[0]["thesis"]["time"] == 49.34


def test_rerender_replaces_atomically(problem1_result, tmp_path):
    out = tmp_path / "rep"
    write_report(problem1_result, out, "md")
    (out / "stale.txt").write_text("from an older run")
    paths = write_report(problem1_result, out, "html")
    assert not (out / "stale.txt").exists()
    assert not (out / "report.md").exists() and not (out / "figures").exists()
    assert Path(paths["html"]).is_file()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]    # no temporary leftovers


def test_interrupted_write_leaves_old_report(problem1_result, tmp_path, monkeypatch):
    out = tmp_path / "rep"
    write_report(problem1_result, out, "html")
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    calls = {"n": 0}
    real_fsync = atomic.os.fsync

    def failing_fsync(fd):
        calls["n"] += 1
        if calls["n"] == 2:
            raise OSError(28, "No space left on device")
        return real_fsync(fd)

    monkeypatch.setattr(atomic.os, "fsync", failing_fsync)
    with pytest.raises(InputError, match="No space left"):   # one line for the CLI, exit 2
        write_report(problem1_result, out, "html")
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rep"]


def test_interrupt_while_drawing_leaves_old_report(problem1_result, tmp_path, monkeypatch):
    out = tmp_path / "rep"
    write_report(problem1_result, out, "html")
    before = (out / "report.html").read_bytes()

    def boom(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(F, "actuation_figure", boom)
    with pytest.raises(KeyboardInterrupt):
        write_report(problem1_result, out, "html")
    assert (out / "report.html").read_bytes() == before


def test_refuses_a_directory_that_is_not_a_report(problem1_result, tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("precious")
    with pytest.raises(InputError, match="not a hybridverify report"):
        write_report(problem1_result, out, "html")
    assert (out / "thesis.tex").read_text() == "precious"
    assert sorted(p.name for p in out.iterdir()) == ["thesis.tex"]


def test_refuses_another_problems_report(problem1_result, tmp_path):
    out = tmp_path / "rep"
    out.mkdir()
    (out / "report.json").write_text(json.dumps({"problem": "problem5"}))
    with pytest.raises(InputError, match="problem5"):
        write_report(problem1_result, out, "html")
    assert json.loads((out / "report.json").read_text()) == {"problem": "problem5"}


def test_refuses_a_file_as_output(problem1_result, tmp_path):
    target = tmp_path / "report"
    target.write_text("a file")
    with pytest.raises(InputError):
        write_report(problem1_result, target, "html")


def test_formats():
    assert parse_formats("html, md") == ("html", "md")
    assert parse_formats(["MD", "md"]) == ("md",)
    with pytest.raises(InputError, match="unknown report format `docx`"):
        parse_formats("html,docx")
    with pytest.raises(InputError, match="did you mean `html`"):
        parse_formats(["htm"])


def test_unknown_format_writes_nothing(problem1_result, tmp_path):
    with pytest.raises(InputError):
        write_report(problem1_result, tmp_path / "rep", ("html", "word"))
    assert not (tmp_path / "rep").exists()


def test_pdf(problem1_result, tmp_path):
    paths = write_report(problem1_result, tmp_path / "rep", ("pdf",))
    assert Path(paths["pdf"]).read_bytes().startswith(b"%PDF")


def _violated(result):
    """A copy of the result with one property violated (with a counterexample)."""
    case = result.cases[0]
    ce = Counterexample(time=12.5, mode="approach", state=np.zeros(12),
                        values={"x_rel": -3.25, "y_rel": 0.5, "dist_dock": 3.29}, index=10)
    bad = PropertyResult("no_collision", "always body_clearance > 0", "violated", -0.2,
                         "body_clearance <= 0 at t = 12.5", ce)
    props = {**case.properties, "no_collision": bad}
    return dataclasses.replace(result, cases=[dataclasses.replace(case, properties=props)])


CERT_SUMMARY = {
    "sha256": "ab" * 32,
    "claims": [
        {"id": "lyapunov.steering", "kind": "lyapunov_lmi", "verdict": "holds", "margin": 1.25,
         "reason": "decay rate", "alpha": 1.25},
        {"id": "sliding.steering", "kind": "sliding_condition", "verdict": "holds",
         "margin": 0.01, "reason": "proved",
         "box": {"names": ["psi", "r"], "lower": [-0.5, -0.02], "upper": [0.5, 0.02]}},
        {"id": "attainability.case1", "kind": "attainability", "verdict": "holds",
         "margin": 0.01, "reason": "inside",
         "series": {"t": [60.0, 61.0, 62.0], "margin": [0.2, 0.05, 0.01]}},
    ],
    "informational": {"regulation.matching": {"status": "violated", "margin": -1.0,
                                              "reason": "unmatched", "details": {}}},
}


def test_counterexample_and_certificate_summary(problem1_result, tmp_path):
    result = dataclasses.replace(_violated(problem1_result), certificate_summary=CERT_SUMMARY,
                                 report_paths={})
    assert result.status == "violated"
    paths = write_report(result, tmp_path / "rep", ("html", "md"))
    text = Path(paths["html"]).read_text(encoding="utf-8")
    assert '<td class="violated">violated</td>' in text
    ce = text[text.index("Counterexamples"):text.index('id="cases"')]
    assert "12.50" in ce and "approach" in ce and "x_rel=-3.25" in ce
    cert = text[text.index('id="certificate"'):text.index('id="thesis"')]
    assert "alpha" in cert and "1.25" in cert
    assert "psi ∈ [-0.5, 0.5]" in cert
    assert "regulation.matching" in cert and "unmatched" in cert
    assert "data:image/png;base64," in cert          # the attainability margin over time
    md = Path(paths["md"]).read_text(encoding="utf-8")
    assert "figures/certificate-attainability.case1.png" in md
    assert (tmp_path / "rep" / "figures" / "certificate-attainability.case1.png").is_file()


def test_ode_automaton_report(tmp_path):
    result = make_result("thermostat")
    assert "states" in result.cases[0].series
    paths = write_report(result, tmp_path / "thermostat", ("html", "md"))
    md = Path(paths["md"]).read_text(encoding="utf-8")
    assert "figures/case1-states.png" in md or re.search(r"figures/case[^)]*-states\.png", md)
    assert "trajectory" not in md and "actuation" not in md
    assert "The thesis has no results for these cases." in md
    # issue 12 item 7: a thermostat's case table has its own property columns, no dock columns
    cases = md[md.index("### Cases"):md.index("### Properties checked")]
    assert "in_band" in cases and "Dock time" not in cases and "Final distance" not in cases
    assert not result.drives_vehicles
    assert "dock t" not in summary_table(result) and "in_band=holds" in summary_table(result)
    html = Path(paths["html"]).read_text(encoding="utf-8")
    assert "data:image/png;base64," in html and "Safety report: thermostat" in html


def test_reach_tube_cone_on_the_plots(tmp_path):
    """problem4 case 5 starts inside the tube: its cone is drawn from the tube's boundary."""
    result = make_result("problem4", 4, with_tube=True)
    c = result.cases[0]
    tube = result.tubes[str(c.case)]
    geom = tube_geometry(tube)
    assert len(geom["fill"]) == len(tube.slices)
    outer = geom["fill"][0]
    assert outer.shape[1] == 2 and outer[:, 0].max() <= tube.slices[0].xs.max() + 1e-9
    # the t = -T slice reaches furthest back from the dock, a few metres at most
    assert -6.0 < outer[:, 0].min() < 0.0
    data = report_data(result)
    cs = case_series(data, data.cases[0])
    assert cs is not None and len(cs.tube_fill) == len(tube.slices)
    assert cs.inside_brs is not None and cs.inside_brs.any()
    assert F.final_approach_figure(cs).startswith(PNG)
    assert tube_geometry(None) == {"fill": [], "outer": []}


def test_renders_without_automaton_or_series(problem1_result, tmp_path):
    """A result rebuilt from JSON has no automaton and no series: tables only, no crash."""
    case = dataclasses.replace(problem1_result.cases[0], series={})
    result = dataclasses.replace(problem1_result, cases=[case], automaton=None, tubes={},
                                 report_paths={})
    paths = write_report(result, tmp_path / "rep", ("html", "md"))
    md = Path(paths["md"]).read_text(encoding="utf-8")
    assert "No trajectory was recorded for this case" in md
    assert "The automaton was not available to draw." in md
    assert "![" not in md
    # still a docking problem without its automaton: the dock columns stay
    assert result.drives_vehicles and "| Dock time (s) | Final distance (m) |" in md
    assert "dock t (s)" in summary_table(result)


def test_check_out_dir_before_the_pipeline(tmp_path):
    render.check_out_dir(tmp_path / "new", "problem1")          # new: fine
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "x.txt").write_text("x")
    with pytest.raises(InputError, match="not a hybridverify report"):
        render.check_out_dir(tmp_path / "other", "problem1")
    (tmp_path / "p5").mkdir()
    (tmp_path / "p5" / "report.json").write_text('{"problem": "problem5"}')
    render.check_out_dir(tmp_path / "p5", "problem5")
    with pytest.raises(InputError, match="report of `problem5`"):
        render.check_out_dir(tmp_path / "p5", "problem1")


def test_a_series_that_disagrees_with_its_claim_is_flagged():
    summary = {"claims": [{"id": "attainability.case1", "kind": "attainability",
                           "verdict": "holds", "margin": 0.01,
                           "series": {"t": [0.0, 1.0], "margin": [-0.5, -0.4]}}]}
    (fig,) = figures_of(summary_blocks(summary))
    assert "is not the claim's margin" in fig.caption
