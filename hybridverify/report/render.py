"""The safety report of a check: self-contained HTML, Markdown with PNGs, JSON, optional PDF.

Syntax:   paths = write_report(result, Path("reports/problem5"), formats=("html", "md"))
Inputs:   a :class:`~hybridverify.check.problem_result.CheckResult` (or the
          :class:`~hybridverify.check.report_data.ReportData` gathered from one).
Outputs:  the directory ``out_dir`` holding ``report.json`` (always: the result's JSON plus
          a ``report`` block), and as asked ``report.html`` (figures embedded as base64 PNG,
          inline CSS, no external resources), ``report.md`` (figures in ``figures/*.png``),
          ``report.pdf`` (the text on A4 pages, then the figures); also ``automaton.dot`` and,
          when the check issued one, ``certificate.json`` issued for this directory (its input
          paths are relative to the directory it lives in, so that `verify` finds them).
Order:    the sections of :mod:`hybridverify.report.sections`: what was checked and the
          verdicts first; then each case's figures; the automaton with the path taken; the
          certificate summary; campaigns; our results beside the thesis' Tables 6.2-6.6; the
          reproducibility block.
Parts:    the sections turn the report data into blocks (:mod:`~hybridverify.report.blocks`);
          :mod:`~hybridverify.report.html`, :mod:`~hybridverify.report.markdown` and
          :mod:`~hybridverify.report.pdf` turn the blocks into files.
Safety:   the directory is replaced atomically (:func:`hybridverify.report.atomic.
          write_directory`): an interrupted run leaves the old report whole.  A directory that
          holds files but no report, or the report of another problem, is refused (InputError).
          The input is left unchanged; the paths written are returned.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from collections.abc import Iterable
from pathlib import Path

from hybridverify.check.problem_result import CheckResult
from hybridverify.check.report_data import Absent, ReportData, report_data
from hybridverify.check.results import clean_json
from hybridverify.errors import InputError, did_you_mean
from hybridverify.report import sections
from hybridverify.report.atomic import ensure_writable_parent, write_directory
from hybridverify.report.blocks import Block, figures_of, unique_figure_names
from hybridverify.report.campaign_output import load_campaign
from hybridverify.report.html import render_html
from hybridverify.report.markdown import FIGURE_DIR, render_markdown
from hybridverify.report.pdf import render_pdf
from hybridverify.report.sections import overview, thesis_comparison

__all__ = ["FORMATS", "MARKER", "REPORT_FORMAT", "write_report", "check_out_dir",
           "build_blocks", "parse_formats", "load_campaign"]

FORMATS = ("html", "md", "pdf")
MARKER = "report.json"
REPORT_FORMAT = "hybridverify-report/1"


def parse_formats(formats: str | Iterable[str] | None) -> tuple[str, ...]:
    """Normalize ``"html,md"`` or ``("html", "md")``; InputError for an unknown format."""
    if formats is None:
        return ("html", "md")
    items = formats.split(",") if isinstance(formats, str) else list(formats)
    out: list[str] = []
    for f in items:
        if not isinstance(f, str):
            raise InputError(f"report format must be a name, got {f!r}",
                             hint="choose from " + ", ".join(FORMATS))
        name = f.strip().lower()
        if not name:
            continue
        if name not in FORMATS:
            hint = did_you_mean(name, FORMATS) or "choose from " + ", ".join(FORMATS)
            raise InputError(f"unknown report format `{f.strip()}`", hint=hint)
        if name not in out:
            out.append(name)
    return tuple(out)


def build_blocks(data: ReportData) -> list[Block]:
    """The report's blocks in reading order, figures drawn and uniquely named."""
    t0 = time.perf_counter()
    blocks: list[Block] = []
    for section in sections.BODY_SECTIONS:
        blocks += section(data)
    blocks += sections.reproducibility.blocks(data, time.perf_counter() - t0)
    return unique_figure_names(blocks)


# -- the output directory -----------------------------------------------------------------------

def check_out_dir(out_dir: Path | str, problem: str) -> None:
    """InputError unless ``out_dir`` can take the report of ``problem``: it is new, empty, or
    holds that problem's report (a CLI can call this before the long pipeline runs)."""
    out_dir = Path(out_dir)
    ensure_writable_parent(out_dir)
    if out_dir.is_dir() and any(out_dir.iterdir()) and not (out_dir / MARKER).exists():
        raise InputError("the output directory holds files that are not a hybridverify report",
                         file=str(out_dir), hint="choose an empty or new --out directory")
    _check_owner(out_dir, problem)


def _check_owner(out_dir: Path, problem: str) -> None:
    """InputError when ``out_dir`` holds the report of another problem."""
    marker = out_dir / MARKER
    if not marker.is_file():
        return
    try:
        previous = json.loads(marker.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        raise InputError("the output directory holds a report.json that is not a readable "
                         "hybridverify report", file=str(out_dir),
                         hint="choose another --out directory") from None
    other = previous.get("problem") if isinstance(previous, dict) else None
    if other != problem:
        raise InputError(f"the output directory holds the report of `{other}`, not "
                         f"`{problem}`", file=str(out_dir),
                         hint="choose another --out directory, or remove the old report")


# -- writing ------------------------------------------------------------------------------------

def _certificate_file(data: ReportData, out_dir: Path) -> bytes | None:
    """The certificate issued for ``out_dir`` (so that `hybridverify verify` finds the inputs
    again), or None when the check issued none."""
    if data.certificate_for is None:
        return None
    cert = data.certificate_for(out_dir.resolve())
    if cert is None:
        return None
    from hybridverify.certificates.document import certificate_bytes
    return certificate_bytes(cert)


def write_report(result: CheckResult | ReportData, out_dir: Path | str,
                 formats: str | Iterable[str] = ("html", "md")) -> dict[str, str]:
    """Write the safety report of ``result`` into ``out_dir``; returns {kind: path} written.

    Kinds: ``html``, ``md``, ``pdf`` as asked, ``certificate`` when the check issued one, plus
    ``json`` (always; report.json lists the same dict).  The whole directory is replaced
    atomically; a directory holding other files, or another problem's report, is refused
    with InputError, as is an unknown format.  ``result`` is not modified.
    """
    t0 = time.perf_counter()
    fmts = parse_formats(formats)
    out_dir = Path(out_dir)
    data = result if isinstance(result, ReportData) else report_data(result)
    _check_owner(out_dir, data.problem)
    certificate = _certificate_file(data, out_dir)
    if certificate is not None:   # the report names the certificate written beside it
        data = dataclasses.replace(data, certificate_path=str(out_dir / "certificate.json"))
    blocks = build_blocks(data)
    figures = figures_of(blocks)
    title = overview.title(data)
    paths: dict[str, str] = {}
    files: dict[str, bytes | str] = {}
    if "html" in fmts:
        files["report.html"] = render_html(title, blocks)
        paths["html"] = str(out_dir / "report.html")
    if "md" in fmts:
        files["report.md"] = render_markdown(blocks)
        for f in figures:
            files[f"{FIGURE_DIR}/{f.name}.png"] = f.png
        paths["md"] = str(out_dir / "report.md")
    if "pdf" in fmts:
        files["report.pdf"] = render_pdf(title, blocks)
        paths["pdf"] = str(out_dir / "report.pdf")
    if not isinstance(data.dot_source, Absent):
        files["automaton.dot"] = data.dot_source
    json_doc = dict(data.result_json)
    if certificate is not None:
        files["certificate.json"] = certificate
        paths["certificate"] = str(out_dir / "certificate.json")
        json_doc["certificate"] = {**json_doc["certificate"], "path": paths["certificate"]}
    paths["json"] = str(out_dir / MARKER)
    json_doc["reports"] = dict(paths)
    json_doc["report"] = clean_json({
        "format": REPORT_FORMAT, "formats": list(fmts), "paths": paths,
        "figures": [f"{FIGURE_DIR}/{f.name}.png" if "md" in fmts else f.name for f in figures],
        "thesis": thesis_comparison.comparison_json(data),
        "render_seconds": time.perf_counter() - t0, "python": sys.version.split()[0],
    })
    files[MARKER] = json.dumps(json_doc, indent=2, sort_keys=True) + "\n"
    write_directory(out_dir, files, marker=MARKER)
    return paths
