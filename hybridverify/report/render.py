"""The safety report of a check: self-contained HTML, Markdown with PNGs, JSON, optional PDF.

Syntax:   paths = write_report(result, Path("reports/problem5"), formats=("html", "md"))
Inputs:   a :class:`~hybridverify.check.problem_result.CheckResult` (cases with their series,
          the automaton, the reach tubes, the certificate summary, hashes and versions).
Outputs:  the directory ``out_dir`` holding ``report.json`` (always: ``result.to_json()`` plus
          a ``report`` block), and as asked ``report.html`` (figures embedded as base64 PNG,
          inline CSS, no external resources), ``report.md`` (figures in ``figures/*.png``),
          ``report.pdf`` (the text on A4 pages, then the figures); also ``automaton.dot``.
          The certificate file itself is the pipeline's (``result.certificate_path``): its
          input paths are relative to the automaton file, so a copy here would not verify.
Order:    what was checked and the verdicts first; then each case's figures (trajectory with
          the reach-set cone, final approach, distance, velocities and actuation); the
          automaton with the path taken; the certificate summary; our results beside the
          thesis' Tables 6.2-6.6; the reproducibility block.
Safety:   the directory is replaced atomically (:func:`hybridverify.report.atomic.
          write_directory`): an interrupted run leaves the old report whole.  A directory that
          holds files but no report, or the report of another problem, is refused (InputError).
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import platform
import re
import sys
import textwrap
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

from hybridverify.check.results import clean_json, judged
from hybridverify.errors import InputError, did_you_mean
from hybridverify.report import figures as F
from hybridverify.report import thesis
from hybridverify.report.atomic import ensure_writable_parent, write_directory

__all__ = ["FORMATS", "MARKER", "REPORT_FORMAT", "write_report", "check_out_dir",
           "build_document", "parse_formats", "tube_geometry", "case_series"]

FORMATS = ("html", "md", "pdf")
MARKER = "report.json"
REPORT_FORMAT = "hybridverify-report/1"
MAX_PATH_FIGURES = 6        # distinct automaton paths drawn
MAX_CERT_FIGURES = 6        # certificate time series drawn

_KIND_TITLES = {
    "lyapunov_lmi": "Lyapunov LMIs: common quadratic Lyapunov functions and decay rate alpha",
    "sliding_condition": "Sliding conditions: the state boxes on which reaching is proved",
    "crosstrack_sliding": "Cross-track sliding condition: verified box",
    "matching": "Matching condition (2.92)",
    "attainability": "Attainability (Theorem 6, (5.48)): margin over time",
    "trace": "Trace claims: the properties judged on each simulated case",
}


# -- formats ------------------------------------------------------------------------------------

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


# -- a tiny document model, rendered to HTML, Markdown and text ---------------------------------

@dataclass(frozen=True)
class Cell:
    """A table cell: text with an optional style (a verdict) and monospace flag."""

    text: str
    cls: str | None = None
    mono: bool = False


@dataclass
class Figure:
    name: str
    png: bytes
    caption: str


@dataclass
class Document:
    """Blocks in order: ("h", level, text, anchor), ("p", text, cls), ("table", headers,
    rows), ("fig", Figure), ("pre", text), ("list", items), ("details", summary, text)."""

    title: str
    blocks: list[tuple] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)

    def heading(self, level: int, text: str, anchor: str | None = None) -> None:
        self.blocks.append(("h", level, text, anchor))

    def para(self, text: str, cls: str | None = None) -> None:
        self.blocks.append(("p", text, cls))

    def table(self, headers: Sequence[str], rows: Sequence[Sequence[Any]]) -> None:
        self.blocks.append(("table", list(headers), [list(r) for r in rows]))

    def figure(self, name: str, png: bytes, caption: str) -> None:
        base = _safe_name(name)
        taken = {f.name for f in self.figures}
        unique, k = base, 1
        while unique in taken:
            k += 1
            unique = f"{base}-{k}"
        fig = Figure(unique, png, caption)
        self.figures.append(fig)
        self.blocks.append(("fig", fig))

    def pre(self, text: str) -> None:
        self.blocks.append(("pre", text))

    def bullets(self, items: Sequence[str]) -> None:
        self.blocks.append(("list", list(items)))

    def details(self, summary: str, text: str) -> None:
        self.blocks.append(("details", summary, text))


def _safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name).strip("_") or "figure"


def _cell_text(c: Any) -> str:
    return c.text if isinstance(c, Cell) else str(c)


_CSS = """
body{font-family:-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:0 auto;max-width:1200px;
padding:1em 2em;color:#222;line-height:1.4}
h1{border-bottom:2px solid #444;padding-bottom:.2em}h2{border-bottom:1px solid #bbb;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.86em}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f2f2f2}tr:nth-child(even) td{background:#fafafa}
.holds{background:#dff0d8 !important;color:#1d5e1d;font-weight:600}
.violated{background:#f8d7da !important;color:#8a1c24;font-weight:600}
.unknown{background:#fff3cd !important;color:#7a5b00;font-weight:600}
.badge{display:inline-block;padding:.15em .7em;border-radius:.3em;font-size:1.1em}
code,pre,.mono{font-family:SFMono-Regular,Consolas,Menlo,monospace;font-size:.9em}
pre{background:#f6f6f6;padding:.6em;overflow-x:auto;white-space:pre-wrap}
figure{margin:1em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:.85em;color:#555}nav{font-size:.9em;margin:.5em 0 1em}
.note{color:#555;font-size:.9em}
"""


def render_html(doc: Document) -> str:
    """Self-contained HTML: inline CSS, figures as base64 PNG data URIs, nothing external."""
    e = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           f"<title>{e(doc.title)}</title>", f"<style>{_CSS}</style></head><body>"]
    nav = [(b[3], b[2]) for b in doc.blocks if b[0] == "h" and b[1] == 2 and b[3]]
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            _, level, text, anchor = b
            ident = f' id="{e(anchor)}"' if anchor else ""
            out.append(f"<h{level}{ident}>{e(text)}</h{level}>")
            if level == 1 and nav:
                out.append("<nav>" + " &middot; ".join(
                    f'<a href="#{e(a)}">{e(t)}</a>' for a, t in nav) + "</nav>")
        elif kind == "p":
            _, text, cls = b
            out.append(f'<p class="{e(cls)}">{e(text)}</p>' if cls else f"<p>{e(text)}</p>")
        elif kind == "table":
            _, headers, rows = b
            out.append("<table><thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in headers)
                       + "</tr></thead><tbody>")
            for row in rows:
                cells = []
                for c in row:
                    if isinstance(c, Cell):
                        classes = " ".join(x for x in (c.cls, "mono" if c.mono else None) if x)
                        attr = f' class="{e(classes)}"' if classes else ""
                        cells.append(f"<td{attr}>{e(c.text)}</td>")
                    else:
                        cells.append(f"<td>{e(str(c))}</td>")
                out.append("<tr>" + "".join(cells) + "</tr>")
            out.append("</tbody></table>")
        elif kind == "fig":
            fig = b[1]
            data = base64.b64encode(fig.png).decode("ascii")
            out.append(f'<figure id="fig-{e(fig.name)}"><img alt="{e(fig.caption)}" '
                       f'src="data:image/png;base64,{data}"><figcaption>{e(fig.caption)}'
                       "</figcaption></figure>")
        elif kind == "pre":
            out.append(f"<pre>{e(b[1])}</pre>")
        elif kind == "list":
            out.append("<ul>" + "".join(f"<li>{e(i)}</li>" for i in b[1]) + "</ul>")
        elif kind == "details":
            out.append(f"<details><summary>{e(b[1])}</summary><pre>{e(b[2])}</pre></details>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _md_cell(c: Any) -> str:
    text = _cell_text(c).replace("|", "\\|").replace("\n", " ")
    if isinstance(c, Cell) and c.cls in ("holds", "violated", "unknown") and text:
        return f"**{text}**"
    if isinstance(c, Cell) and c.mono and text:
        return f"`{text}`"
    return text


def render_markdown(doc: Document, figure_dir: str = "figures") -> str:
    """Markdown; figures referenced as ``figures/NAME.png`` (written alongside)."""
    out: list[str] = []
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            out += ["#" * b[1] + " " + b[2], ""]
        elif kind == "p":
            out += [b[1], ""]
        elif kind == "table":
            _, headers, rows = b
            out.append("| " + " | ".join(_md_cell(h) for h in headers) + " |")
            out.append("|" + "|".join("---" for _ in headers) + "|")
            for row in rows:
                out.append("| " + " | ".join(_md_cell(c) for c in row) + " |")
            out.append("")
        elif kind == "fig":
            fig = b[1]
            out += [f"![{fig.caption}]({figure_dir}/{fig.name}.png)", "", f"*{fig.caption}*", ""]
        elif kind == "pre":
            out += ["```", b[1], "```", ""]
        elif kind == "list":
            out += [f"- {i}" for i in b[1]] + [""]
        elif kind == "details":
            out += [f"<details><summary>{html.escape(b[1])}</summary>", "", "```", b[2], "```",
                    "", "</details>", ""]
    return "\n".join(out).rstrip() + "\n"


def render_text(doc: Document, width: int = 110) -> str:
    """Plain text of the document without figures (the PDF's summary pages)."""
    out: list[str] = []
    for b in doc.blocks:
        kind = b[0]
        if kind == "h":
            out += ["", b[2].upper() if b[1] <= 2 else b[2]]
        elif kind == "p":
            out += textwrap.wrap(b[1], width) or [""]
        elif kind == "table":
            _, headers, rows = b
            cols = [[str(h)] + [_cell_text(r[i]) if i < len(r) else "" for r in rows]
                    for i, h in enumerate(headers)]
            widths = [min(max(len(x) for x in col), 40) for col in cols]
            for k in range(len(rows) + 1):
                out.append("  ".join(col[k][:w].ljust(w) for col, w in zip(cols, widths)))
        elif kind == "list":
            for i in b[1]:
                out += textwrap.wrap(i, width, initial_indent="- ", subsequent_indent="  ")
        elif kind == "pre":
            out += b[1].splitlines()
    return "\n".join(out).strip() + "\n"


# -- number and value formatting ----------------------------------------------------------------

def _num(v: Any, spec: str = ".4g", unit: str = "") -> str:
    if v is None:
        return "–"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(x):
        return "–" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return format(x, spec) + (f" {unit}" if unit else "")


def _is_box(v: Any) -> bool:
    return (isinstance(v, Mapping) and {"lower", "upper"} <= set(v)
            and isinstance(v.get("lower"), (list, tuple)))


def _box_text(v: Mapping) -> str:
    lo, hi = list(v["lower"]), list(v["upper"])
    names = list(v.get("names") or [f"x{i}" for i in range(len(lo))])
    return "; ".join(f"{n} ∈ [{_num(a)}, {_num(b)}]" for n, a, b in zip(names, lo, hi))


def _is_numeric_list(v: Any) -> bool:
    return (isinstance(v, (list, tuple)) and len(v) > 0
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v))


def _value_text(v: Any, limit: int = 240) -> str:
    """A compact, readable rendering of any JSON-like value."""
    if v is None or isinstance(v, (bool, int, float, np.number, np.bool_)):
        return _num(v)
    if isinstance(v, str):
        return v
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if _is_box(v):
        return _box_text(v)
    if _is_numeric_list(v):
        if len(v) <= 6:
            return "[" + ", ".join(_num(x) for x in v) + "]"
        return f"{len(v)} values in [{_num(min(v))}, {_num(max(v))}]"
    if isinstance(v, (list, tuple)):
        if v and all(_is_numeric_list(r) for r in v):
            if len(v) <= 4 and all(len(r) <= 4 for r in v):
                return "[" + "; ".join(", ".join(_num(x) for x in r) for r in v) + "]"
            return f"{len(v)}×{len(v[0])} matrix"
        text = ", ".join(_value_text(x, limit) for x in v)
    elif isinstance(v, Mapping):
        if "status" in v and len(v) <= 4:
            text = " ".join(str(v[k]) for k in ("status", "margin", "reason") if k in v)
        else:
            text = ", ".join(f"{k}={_value_text(x, limit)}" for k, x in v.items())
    else:
        text = str(v)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _verdict(status: Any) -> Cell:
    s = str(status) if status is not None else "–"
    return Cell(s, cls=s if s in ("holds", "violated", "unknown") else None)


def _prop_cell(p: Any) -> Cell:
    """verdict (margin) of one property, styled by its contribution to the case verdict."""
    if p is None:
        return Cell("–")
    if getattr(p, "vacuous", False):
        detail = "vacuous"
    else:
        detail = _num(p.margin, ".3g") if p.margin is not None else ""
    text = p.verdict + (f" ({detail})" if detail else "")
    if p.expected != "holds":
        text += f", expected {p.expected}"
    return Cell(text, cls=judged(p))


def _short(text: str, n: int = 70) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: n - 1] + "…"


def _case_key(c: Any) -> str:
    return str(c.case)


# -- data for the figures -----------------------------------------------------------------------

def tube_geometry(tube: Any) -> dict[str, list[np.ndarray]]:
    """ROV-frame outlines of a reach tube for plots.

    ``fill``: one closed polygon per certified slice (extreme inside y per x column, upper
    edge forwards then lower edge back), the t = -T slice (the largest) first.
    ``outer``: the optimal-control (outer-estimate) boundary of the t = -T slice, as an upper
    and a lower polyline.  Empty lists when the tube has no slices or no boundary solves.
    """
    out: dict[str, list[np.ndarray]] = {"fill": [], "outer": []}
    if tube is None:
        return out
    slices = sorted(getattr(tube, "slices", []) or [], key=lambda s: s.t)
    for sl in slices:
        try:
            b = tube.boundary("certified", t=sl.t)
        except (InputError, ValueError):
            continue
        x = np.asarray(b["x"], dtype=float)
        if x.size == 0:
            continue
        upper = np.column_stack([x, np.asarray(b["upper"], dtype=float)])
        lower = np.column_stack([x, np.asarray(b["lower"], dtype=float)])[::-1]
        out["fill"].append(np.vstack([upper, lower]))
    try:
        b = tube.boundary("ocp")
    except (InputError, ValueError, KeyError, AttributeError):
        b = None
    if b is not None and np.asarray(b["x0"]).size:
        order = np.argsort(b["x0"])
        x0 = np.asarray(b["x0"], dtype=float)[order]
        out["outer"] = [np.column_stack([x0, np.asarray(b["upper"], float)[order]]),
                        np.column_stack([x0, np.asarray(b["lower"], float)[order]])]
    return out


@lru_cache(maxsize=1)
def _vehicle_limits() -> tuple[float, float, tuple[float, float, float]]:
    """(fin limit rad, thrust limit N, ROV size) from the vehicle models' defaults."""
    try:
        from hybridverify.vehicles.lauv import LAUV
        from hybridverify.vehicles.rov import ROV
        lauv, rov = LAUV(), ROV()
        return float(lauv.fin_limit), float(lauv.thrust_limit), tuple(rov.size)
    except Exception:  # noqa: BLE001 - figures fall back to the thesis' values
        return float(np.deg2rad(20.0)), 20.0, (2.1, 1.6, 1.7)


def _automaton_case(result: Any, c: Any) -> Any:
    a = result.automaton
    for case in getattr(a, "cases", ()) or ():
        if str(case.number if case.number is not None else case.name) == str(c.case):
            return case
    return None


def _rov_frame_current(result: Any, c: Any) -> tuple[float, float] | None:
    case = _automaton_case(result, c)
    if case is None:
        return None
    try:
        from hybridverify.sim.docking_system import Scenario
        sc = Scenario.from_case(case, getattr(result.automaton, "source", None))
        psi = float(sc.rov_motion.start_heading)
        cur = np.asarray(sc.current, dtype=float)
    except Exception:  # noqa: BLE001 - the arrow is decoration only
        return None
    return (math.cos(psi) * cur[0] + math.sin(psi) * cur[1],
            -math.sin(psi) * cur[0] + math.cos(psi) * cur[1])


def _dock_radius(result: Any) -> float:
    a = result.automaton
    if a is None:
        return 0.5
    try:
        from hybridverify.sim.docking_system import DockSettings
        return float(DockSettings.from_metadata(dict(a.metadata or {}), a.source).dock_radius)
    except Exception:  # noqa: BLE001
        return 0.5


def _tube_of(result: Any, c: Any) -> Any:
    tubes = result.tubes or {}
    for key in (c.case, str(c.case)):
        if key in tubes:
            return tubes[key]
    return None


def _jumps(c: Any) -> list[tuple[float, str]]:
    return [(float(j["time"]), str(j["target"])) for j in c.jumps
            if j.get("source") is not None]


def case_series(result: Any, c: Any) -> F.CaseSeries | None:
    """The figure data of a vehicle case (None for an ODE case or a case without series)."""
    s = c.series or {}
    if s.get("rel") is None or s.get("t") is None:
        return None
    fin, thrust, size = _vehicle_limits()
    geom = tube_geometry(_tube_of(result, c))
    inside = s.get("inside_brs")
    return F.CaseSeries(
        t=np.asarray(s["t"], dtype=float), rel=np.asarray(s["rel"], dtype=float),
        modes=list(s["modes"]), nu=np.asarray(s["nu"], dtype=float),
        inputs=np.asarray(s["inputs"], dtype=float),
        distance=np.asarray(s["distance"], dtype=float),
        waypoints=None if s.get("waypoints") is None else np.asarray(s["waypoints"], float),
        tube_boundary=geom["outer"], tube_fill=geom["fill"],
        inside_brs=None if inside is None else np.asarray(inside, dtype=bool),
        current=_rov_frame_current(result, c),
        safety_radius=float(s.get("safety_radius") or 5.0), dock_radius=_dock_radius(result),
        rov_size=size, fin_limit=fin, thrust_limit=thrust, jumps=_jumps(c),
        title=f"{c.problem} case {c.case}", mode_order=_mode_order(result))


def _mode_order(result: Any) -> list[str]:
    a = result.automaton
    return list(getattr(a, "mode_names", None) or []) if a is not None else []


class _TakenPath:
    """What :func:`hybridverify.automata.draw.draw` reads from a trace: the jumps' edge names
    and the mode sequence (so both the edges and the modes of the path are highlighted)."""

    def __init__(self, edges: Sequence[str], modes: Sequence[str]) -> None:
        self.jumps = [SimpleNamespace(edge=SimpleNamespace(name=e)) for e in edges]
        self._modes = list(modes)

    def mode_sequence(self) -> list[str]:
        return list(self._modes)


# -- the sections -------------------------------------------------------------------------------

def _section_verdicts(doc: Document, result: Any) -> None:
    doc.heading(2, "Verdicts", "verdicts")
    v = result.verdict
    doc.table(["Problem", "Verdict", "Cases", "Certificate properties"],
              [[result.problem, _verdict(v), str(len(result.cases)),
                str(len(result.certificate_properties))]])
    if v == "unknown":
        doc.para("At least one property could not be decided (unknown). An unknown verdict is "
                 "never rounded up to holds.", "note")
    prop_names: list[str] = []
    for c in result.cases:
        for name in c.properties:
            if name not in prop_names:
                prop_names.append(name)
    headers = ["Case", "Description", "Expected", "Outcome", "Dock time (s)",
               "Final distance (m)", "Worst margin", "Verdict"] + prop_names
    rows = []
    for c in result.cases:
        rows.append([str(c.case), _short(c.label, 60), str(c.expected_outcome or "–"),
                     Cell(c.outcome, cls=None if c.outcome_as_expected else "violated"),
                     _num(c.dock_time, ".2f"), _num(c.final_distance, ".4f"),
                     _num(c.worst_margin, ".3g"), _verdict(c.verdict)]
                    + [_prop_cell(c.properties.get(n)) for n in prop_names])
    doc.heading(3, "Cases")
    doc.table(headers, rows)
    doc.para("Each property cell gives its verdict and its robustness margin (the STL "
             "robustness at t = 0, in the units of its predicates); a property that is "
             "expected to fail and fails counts as holding.", "note")
    automaton = result.automaton
    if automaton is not None and getattr(automaton, "properties", None):
        doc.heading(3, "Properties checked on every case")
        doc.table(["Property", "Formula", "Expected", "Meaning"],
                  [[p.name, Cell(p.text, mono=True), p.expect, p.description or "–"]
                   for p in automaton.properties])
    if result.certificate_properties:
        doc.heading(3, "Certificate properties")
        doc.table(["Property", "Verdict", "Margin", "Reason"],
                  [[p.name, _verdict(p.status), _num(p.margin, ".4g"), p.reason]
                   for p in result.certificate_properties])
    doc.heading(3, "Counterexamples")
    ces = result.counterexamples()
    if not ces:
        doc.para("None: no property is violated.")
    else:
        doc.table(["Case", "Property", "Verdict", "Time (s)", "Mode", "State", "Reason"],
                  [[str(ce.get("case", "–")), str(ce.get("property", "–")),
                    _verdict(ce.get("verdict")), _num(ce.get("time"), ".2f"),
                    str(ce.get("mode") or "–"), Cell(_state_text(ce), mono=True),
                    str(ce.get("reason", ""))] for ce in ces])
    if result.findings:
        doc.heading(3, "Static-check findings")
        doc.bullets([str(f) for f in result.findings])


_STATE_KEYS = ("x_rel", "y_rel", "z_rel", "psi_rel", "dist_dock", "dist_rov", "dock_offset",
               "closing_speed", "body_clearance", "brs_margin")


def _state_text(ce: Mapping[str, Any]) -> str:
    """The counterexample's state: the ROV-frame quantities when present, else the vector."""
    values = ce.get("values") or {}
    picked = [(k, values[k]) for k in _STATE_KEYS if k in values]
    if not picked and isinstance(values, Mapping):
        picked = [(k, v) for k, v in values.items()
                  if isinstance(v, (int, float)) and not isinstance(v, bool)][:8]
    if picked:
        return ", ".join(f"{k}={_num(v, '.4g')}" for k, v in picked)
    state = ce.get("state")
    if isinstance(state, (list, tuple)) and state:
        head = ", ".join(_num(x, ".4g") for x in state[:12])
        return f"[{head}{', …' if len(state) > 12 else ''}]"
    return "–"


def _section_case(doc: Document, result: Any, c: Any) -> None:
    key = _case_key(c)
    doc.heading(3, f"Case {key}: {_short(c.label, 90)}", f"case-{_safe_name(key)}")
    switches = "; ".join(f"t = {j['time']:.2f} s: {j['source']} → {j['target']}"
                         for j in c.jumps if j.get("source") is not None)
    facts = [
        ["Description", c.label or "–"],
        ["Expected / outcome / verdict",
         f"{c.expected_outcome or '–'} / {c.outcome} / {c.verdict}"],
        ["Path", " → ".join(c.modes) or "–"],
        ["Mode switches", switches or "none"],
    ]
    if c.docked:
        facts += [["Dock time", _num(c.dock_time, ".2f", "s")],
                  ["Final distance (offsets y, z)",
                   f"{_num(c.final_distance, '.4f')} m ({_num(c.offset_y, '+.4f')}, "
                   f"{_num(c.offset_z, '+.4f')})"]]
    if c.min_dist_rov_before_final_approach is not None:
        facts.append(["Closest to the ROV before the final approach",
                      _num(c.min_dist_rov_before_final_approach, ".3f", "m")])
    facts += [["Simulated", f"{_num(c.duration, '.2f')} s, ended: {c.end_reason} "
                            f"(wall time {_num(c.wall_time, '.2f')} s)"]]
    reach = (result.reach or {}).get(key)
    if isinstance(reach, Mapping) and reach:
        facts.append(["Reach tube", "; ".join(f"{k} = {_value_text(v, 80)}"
                                              for k, v in reach.items()
                                              if k != "spec_digest")])
    doc.table(["", ""], facts)
    cs = case_series(result, c)
    name = f"case{key}"
    if cs is not None:
        tube = _tube_of(result, c)
        if cs.tube_fill or cs.tube_boundary:
            cone = ("the reach-set cone (certified slice at t = -T, filled; optimal-control "
                    "outer boundary, black), ")
            opts = getattr(getattr(tube, "spec", None), "options", None)
            psi = getattr(opts, "slice_psi", None)
            r = getattr(opts, "slice_r", None)
            at = (f" The slices are drawn at heading {math.degrees(psi):.0f} deg and yaw rate "
                  f"{_num(r, '.2g')} rad/s in the ROV frame: a vehicle crabbing into the current "
                  "can be certified inside the tube while outside these slices."
                  if psi is not None and r is not None else "")
            approach = (f"Case {key}: the final approach in the horizontal plane with every "
                        "slice of the reach tube (the outermost t = -T filled, inner ones with "
                        "less time left); dots mark samples certified inside the tube." + at)
        else:
            cone = ""
            approach = (f"Case {key}: the final approach in the horizontal plane (this problem "
                        "uses no reach tube).")
        doc.figure(f"{name}-trajectory", F.trajectory_figure(cs),
                   f"Case {key}: trajectory in the ROV frame (XY and XZ), coloured by mode, with "
                   f"the waypoints, {cone}the {cs.safety_radius:g} m safety circle, the ROV "
                   "and the dock.")
        doc.figure(f"{name}-final-approach", F.final_approach_figure(cs), approach)
        doc.figure(f"{name}-distance", F.distance_figure(cs),
                   f"Case {key}: position in the ROV frame and distance to the dock against "
                   "time; vertical lines are the mode switches.")
        doc.figure(f"{name}-actuation", F.actuation_figure(cs),
                   f"Case {key}: body velocities (relative to the water) and actuation, thrust "
                   "in N and fins in degrees, with the actuator limits (dashed).")
        return
    s = c.series or {}
    if s.get("states") is not None and s.get("t") is not None:
        names = list(s.get("state_names") or [])
        doc.figure(f"{name}-states",
                   F.state_figure(np.asarray(s["t"], float), np.asarray(s["states"], float),
                                  names, list(s["modes"]), _jumps(c),
                                  title=f"{c.problem} case {key}",
                                  mode_order=_mode_order(result)),
                   f"Case {key}: state trajectories against time, coloured by mode.")
        return
    doc.para("No trajectory was recorded for this case: no figures.", "note")


def _section_automaton(doc: Document, result: Any) -> str | None:
    """The automaton with each distinct taken path; returns the DOT source (or None)."""
    doc.heading(2, "Automaton", "automaton")
    a = result.automaton
    if a is None:
        doc.para("The automaton was not available to draw.", "note")
        return None
    groups: dict[tuple[str, ...], list[Any]] = {}
    for c in result.cases:
        groups.setdefault(tuple(j["edge"] for j in c.jumps), []).append(c)
    doc.para(f"{a.name}: {len(a.modes)} modes, {len(a.edges)} edges. Red: the path the run "
             "took (modes visited, edges jumped); dashed edges wait for an input event.")
    for k, (edges, cases) in enumerate(groups.items()):
        keys = ", ".join(_case_key(c) for c in cases)
        label = "case" + ("s" if len(cases) > 1 else "") + " " + keys
        modes = cases[0].modes
        if k >= MAX_PATH_FIGURES:
            doc.para(f"Path of {label}: " + " → ".join(modes))
            continue
        png = F.automaton_figure(a, _TakenPath(edges, modes),
                                 title=f"{a.name}: path of {label}")
        doc.figure(f"automaton-path{k + 1}", png,
                   f"The automaton with the path of {label}: " + " → ".join(modes))
    try:
        from hybridverify.automata.dot import to_dot
        dot = to_dot(a)
    except Exception:  # noqa: BLE001 - the drawing above is the report's; DOT is extra
        return None
    doc.details("Graphviz DOT source (also in automaton.dot)", dot)
    return dot


def _is_series(v: Any) -> bool:
    """A dict with a time axis ``t`` and at least one numeric list of the same length."""
    if not isinstance(v, Mapping) or not _is_numeric_list(v.get("t")) or len(v["t"]) < 2:
        return False
    n = len(v["t"])
    return any(k != "t" and _is_numeric_list(x) and len(x) == n for k, x in v.items())


def _is_empty(v: Any) -> bool:
    return isinstance(v, (Mapping, list, tuple)) and len(v) == 0


def _is_records(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _is_nested(v: Any) -> bool:
    """A value that gets its own sub-section rather than a table cell."""
    return _is_series(v) or _is_records(v) or (isinstance(v, Mapping) and not _is_box(v)
                                                and not _is_empty(v))


def _is_flat(v: Any) -> bool:
    """A mapping of plain values (one table row), e.g. a verdict {status, margin, reason}."""
    return (isinstance(v, Mapping) and not _is_box(v) and not _is_series(v) and bool(v)
            and not any(_is_nested(x) for x in v.values()))


def _pretty_kind(kind: str) -> str:
    return _KIND_TITLES.get(kind, kind.replace("_", " ").capitalize() + " claims")


class _CertRenderer:
    """Renders a free-form certificate summary as tables (and its time series as figures).

    Plain values become an item/value table; a list of records a table (one per ``kind``
    when they have one); a mapping of flat mappings a table with one row per key; a mapping
    with a time axis ``t`` a figure (``margin_figure`` for a margin); anything else nested a
    sub-section.  Empty containers are left out.
    """

    def __init__(self, doc: Document) -> None:
        self.doc = doc
        self.figures = 0

    def series(self, name: str, s: Mapping[str, Any], claimed: Any = None) -> None:
        """A time series as a figure; ``claimed`` is the margin its claim states (the plot's
        minimum is compared with it, and a disagreement is said in the caption)."""
        if self.figures >= MAX_CERT_FIGURES:
            return
        n = len(s["t"])
        t = np.asarray(s["t"], dtype=float)
        arrays = {k: np.asarray(x, dtype=float) for k, x in s.items()
                  if k != "t" and _is_numeric_list(x) and len(x) == n}
        margins = {k: x for k, x in arrays.items() if "margin" in k}
        self.figures += 1
        fname = f"certificate-{name}"
        if len(margins) == 1:
            (k, m), = margins.items()
            caption = f"{name}: {k} against time (must stay above zero)."
            if isinstance(claimed, (int, float)) and m.size and math.isfinite(claimed) \
                    and abs(float(np.min(m)) - float(claimed)) > 1e-6 * max(1.0, abs(claimed)):
                caption += (f" Note: the minimum of this series ({float(np.min(m)):.4g}) is not "
                            f"the claim's margin ({claimed:.4g}); the series in the summary is "
                            "not the claim's own margin.")
            self.doc.figure(fname, F.margin_figure(t, m, f"{name}: {k}"), caption)
        else:
            self.doc.figure(fname, F.series_figure(t, arrays, name),
                            f"{name}: " + ", ".join(arrays) + " against time.")

    def mapping(self, title: str | None, d: Mapping[str, Any], level: int) -> None:
        if title:
            self.doc.heading(min(level, 6), title)
            level += 1
        simple = [(k, v) for k, v in d.items() if not _is_nested(v) and not _is_empty(v)]
        if simple:
            self.doc.table(["Item", "Value"],
                           [[k, _verdict(v) if _looks_status(k, v)
                             else Cell(_value_text(v), mono=k in ("sha256", "digest"))]
                            for k, v in simple])
        nested = [(k, v) for k, v in d.items() if _is_nested(v)]
        flat = [(k, v) for k, v in nested if _is_flat(v)]
        if flat and len(flat) == len(nested) and len(flat) > 1 and not simple:
            self.table(None, [{"name": k, **v} for k, v in flat], level)
            return
        for k, v in nested:
            if _is_series(v):
                self.series(str(k), v)
            elif _is_records(v):
                self.records(str(k), list(v), level)
            elif all(_is_flat(x) for x in v.values()) and len(v) > 0:
                self.table(str(k), [{"name": kk, **vv} for kk, vv in v.items()], level)
            else:
                self.mapping(str(k), v, level)

    def records(self, title: str, rows: list[Mapping[str, Any]], level: int) -> None:
        kinds = [r.get("kind") for r in rows]
        if all(isinstance(k, str) for k in kinds):
            for kind in dict.fromkeys(kinds):
                self.table(_pretty_kind(kind), [r for r in rows if r.get("kind") == kind],
                           level)
        else:
            self.table(title, rows, level)

    def table(self, title: str | None, rows: list[Mapping[str, Any]], level: int) -> None:
        if title:
            self.doc.heading(min(level, 6), title)
        cols: list[str] = []
        for r in rows:
            for k, v in r.items():
                if k not in cols and k != "kind" and not _is_series(v):
                    cols.append(k)
        cols = [k for k in cols
                if any(r.get(k) is not None and not _is_empty(r.get(k)) for r in rows)]
        self.doc.table(cols, [[_verdict(r.get(k)) if _looks_status(k, r.get(k))
                               else Cell(_value_text(r.get(k)), mono=k in ("id", "name"))
                               for k in cols] for r in rows])
        for r in rows:
            for k, v in r.items():
                if _is_series(v):
                    self.series(str(r.get("id") or r.get("name") or title), v,
                                r.get("min_margin", r.get("margin")))


def _looks_status(key: str, v: Any) -> bool:
    return key in ("verdict", "status") and v in ("holds", "violated", "unknown")


def _section_certificate(doc: Document, result: Any) -> None:
    doc.heading(2, "Certificate", "certificate")
    if result.certificate_path:
        doc.para(f"Certificate file: {result.certificate_path} (check it with "
                 f"`hybridverify verify {result.certificate_path}`).")
    summary = result.certificate_summary or {}
    if not summary and not result.certificate_properties:
        doc.para("No certificate was issued for this check (an ODE automaton, or certification "
                 "was skipped).", "note")
        return
    if not summary:
        doc.para("The certificate layer gave no summary.", "note")
        return
    doc.para("What the certificate claims, as issued; `hybridverify verify` re-checks every "
             "claim with the independent checker.", "note")
    _CertRenderer(doc).mapping(None, summary, 3)


def _section_thesis(doc: Document, result: Any) -> dict[str, Any]:
    doc.heading(2, "Beside the thesis (Tables 6.2-6.6)", "thesis")
    rows = thesis.compare(result.cases)
    means = thesis.mean_distance(rows)
    if not any(r.in_thesis for r in rows):
        doc.para("The thesis has no results for these cases.", "note")
        return {"rows": [r.to_dict() for r in rows], "mean": means}
    table = []
    for r in rows:
        t = r.thesis
        table.append([
            r.case, "–" if t is None else t.table, _num(r.docked),
            "not in the thesis" if t is None else _num(t.docked),
            _num(r.time, ".2f"), "–" if t is None else _num(t.time, ".2f"),
            _num(r.distance, ".4f"), "–" if t is None else _num(t.distance, ".4f"),
            _num(r.distance_delta, "+.4f"),
            _num(r.offset_y, "+.4f"), "–" if t is None else _num(t.offset_y, "+.4f"),
            _num(r.offset_z, "+.4f"), "–" if t is None else _num(t.offset_z, "+.4f")])
    doc.table(["Case", "Table", "Docked", "Thesis docked", "Time (s)", "Thesis time",
               "Distance (m)", "Thesis distance", "Δ distance", "Offset y", "Thesis y",
               "Offset z", "Thesis z"], table)
    doc.para(_mean_text(means))
    return {"rows": [r.to_dict() for r in rows], "mean": means}


def _mean_text(m: Mapping[str, Any]) -> str:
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


def _section_reproducibility(doc: Document, result: Any, render_seconds: float) -> None:
    doc.heading(2, "Reproducibility", "reproducibility")
    doc.para("Command:")
    doc.pre(result.command or "–")
    doc.table(["Item", "Value"],
              [["Automaton file", Cell(str(result.file), mono=True)],
               ["Certificate", Cell(str(result.certificate_path or "–"), mono=True)],
               ["Platform", f"{platform.platform()} (Python {platform.python_version()})"]])
    if result.versions:
        doc.heading(3, "Package and dependency versions")
        doc.table(["Package", "Version"], [[k, v] for k, v in result.versions.items()])
    if result.hashes:
        doc.heading(3, "Input hashes (sha256)")
        doc.table(["Input", "sha256"],
                  [[k, Cell(str(v), mono=True)] for k, v in result.hashes.items()])
    timings = dict(result.timings or {})
    timings["report figures"] = render_seconds
    doc.heading(3, "Timings (s)")
    doc.table(["Step", "Seconds"], [[k, _num(v, ".2f")] for k, v in timings.items()])


def build_document(result: Any) -> tuple[Document, dict[str, Any]]:
    """The report as a :class:`Document` (figures rendered) and extra data for report.json."""
    t0 = time.perf_counter()
    doc = Document(title=f"Safety report: {result.problem}")
    doc.heading(1, f"Safety report: {result.problem}")
    if result.description:
        doc.para(result.description)
    nprops = len(getattr(result.automaton, "properties", ()) or ()) if result.automaton else \
        len({n for c in result.cases for n in c.properties})
    doc.para(f"Checked: {len(result.cases)} case(s) of {result.file}, {nprops} propert"
             f"{'y' if nprops == 1 else 'ies'} per case, and "
             f"{len(result.certificate_properties)} certificate propert"
             f"{'y' if len(result.certificate_properties) == 1 else 'ies'}.")
    doc.para(f"Verdict: {result.verdict.upper()}", cls=f"badge {result.verdict}")
    _section_verdicts(doc, result)
    doc.heading(2, "Cases", "cases")
    for c in result.cases:
        _section_case(doc, result, c)
    dot = _section_automaton(doc, result)
    _section_certificate(doc, result)
    _section_campaigns(doc, result)
    comparison = _section_thesis(doc, result)
    _section_reproducibility(doc, result, time.perf_counter() - t0)
    return doc, {"dot": dot, "thesis": comparison, "seconds": time.perf_counter() - t0}


def load_campaign(directory: Path | str, problem: str) -> dict:
    """A campaign's summary and maps from its output directory (InputError when it is not one,
    or is another problem's)."""
    d = Path(directory)
    path = d / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
        text = (d / "summary.md").read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError):
        raise InputError("not a campaign output directory (no readable summary.json and "
                         "summary.md)", file=str(d),
                         hint="give the --out directory of `hybridverify campaign`") from None
    if summary.get("problem") != problem:
        raise InputError(f"the campaign is of `{summary.get('problem')}`, not `{problem}`",
                         file=str(path), hint="give a campaign of the checked problem")
    maps = {}
    for name in ("map_start", "map_current"):
        png = d / f"{name}.png"
        if png.is_file():
            maps[name] = png.read_bytes()
    return {"dir": str(d), "summary": summary, "markdown": text, "maps": maps}


def _section_campaigns(doc: Document, result: Any) -> None:
    """Campaign summaries given to `check --campaign DIR`, with their attainability maps."""
    campaigns = getattr(result, "campaigns", None) or []
    if not campaigns:
        return
    doc.heading(2, "Campaigns", "campaigns")
    for k, camp in enumerate(campaigns, 1):
        summ = camp["summary"]
        doc.heading(3, f"Campaign {summ.get('campaign', k)}: {summ.get('runs', '?')} runs")
        doc.table(["runs", "fraction docked", "outcomes", "directory"],
                  [[str(summ.get("runs")), _num(summ.get("fraction_docked")),
                    _value_text(summ.get("outcomes")), Cell(camp["dir"], mono=True)]])
        for name, png in camp["maps"].items():
            doc.figure(f"campaign{k}-{name}", png,
                       "Outcome over the start plane (ROV frame), with the reach-tube cone"
                       if name == "map_start" else "Fraction docked for each current")
        doc.details("Campaign summary (summary.md)", camp["markdown"])


# -- PDF ----------------------------------------------------------------------------------------

def render_pdf(doc: Document) -> bytes:
    """A PDF: the text of the report on A4 pages, then one page per figure (PdfPages)."""
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    buf = io.BytesIO()
    lines = [ln if len(ln) <= 150 else ln[:149] + "…" for ln in render_text(doc).splitlines()]
    per_page = 80
    with PdfPages(buf, metadata={"Title": doc.title, "CreationDate": None}) as pdf:
        for start in range(0, max(len(lines), 1), per_page):
            fig = plt.figure(figsize=(8.27, 11.69))
            fig.text(0.04, 0.97, "\n".join(lines[start:start + per_page]), va="top",
                     ha="left", family="monospace", fontsize=6)
            pdf.savefig(fig)
            plt.close(fig)
        for f in doc.figures:
            img = mpimg.imread(io.BytesIO(f.png), format="png")
            h, w = img.shape[:2]
            cap = 0.5
            fig = plt.figure(figsize=(w / F.DPI, h / F.DPI + cap))
            ax = fig.add_axes((0.0, 0.0, 1.0, (h / F.DPI) / (h / F.DPI + cap)))
            ax.imshow(img)
            ax.axis("off")
            fig.text(0.5, 1.0 - 0.1 * cap / (h / F.DPI + cap), textwrap.fill(f.caption, 140),
                     ha="center", va="top", fontsize=7)
            pdf.savefig(fig, dpi=F.DPI)
            plt.close(fig)
    return buf.getvalue()


# -- writing ------------------------------------------------------------------------------------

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


def write_report(result: Any, out_dir: Path | str,
                 formats: str | Iterable[str] = ("html", "md")) -> dict[str, str]:
    """Write the safety report of ``result`` into ``out_dir``; returns {kind: path}.

    Kinds: ``html``, ``md``, ``pdf`` as asked, plus ``json`` (always).  The whole directory
    is replaced atomically; a directory holding other files, or another problem's report, is
    refused with InputError, as is an unknown format.  On success ``result.report_paths`` is
    set to the returned dict (and report.json lists it).
    """
    t0 = time.perf_counter()
    fmts = parse_formats(formats)
    out_dir = Path(out_dir)
    _check_owner(out_dir, result.problem)
    doc, extra = build_document(result)
    paths: dict[str, str] = {}
    files: dict[str, bytes | str] = {}
    if "html" in fmts:
        files["report.html"] = render_html(doc)
        paths["html"] = str(out_dir / "report.html")
    if "md" in fmts:
        files["report.md"] = render_markdown(doc)
        for f in doc.figures:
            files[f"figures/{f.name}.png"] = f.png
        paths["md"] = str(out_dir / "report.md")
    if "pdf" in fmts:
        files["report.pdf"] = render_pdf(doc)
        paths["pdf"] = str(out_dir / "report.pdf")
    if extra["dot"]:
        files["automaton.dot"] = extra["dot"]
    certificate_for = getattr(result, "certificate_for", None)
    if certificate_for is not None:
        # issued for this directory, so that `hybridverify verify` finds the inputs again
        from hybridverify.certificates.document import certificate_bytes
        cert = certificate_for(out_dir.resolve())
        if cert is not None:
            files["certificate.json"] = certificate_bytes(cert)
            paths["certificate"] = str(out_dir / "certificate.json")
            result.certificate_path = paths["certificate"]
    paths["json"] = str(out_dir / MARKER)
    data = result.to_json()
    data["reports"] = dict(paths)
    data["report"] = clean_json({
        "format": REPORT_FORMAT, "formats": list(fmts), "paths": paths,
        "figures": [f"figures/{f.name}.png" if "md" in fmts else f.name for f in doc.figures],
        "thesis": extra["thesis"], "render_seconds": time.perf_counter() - t0,
        "python": sys.version.split()[0],
    })
    files[MARKER] = json.dumps(data, indent=2, sort_keys=True) + "\n"
    write_directory(out_dir, files, marker=MARKER)
    result.report_paths = dict(paths)
    return paths
