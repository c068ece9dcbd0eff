"""The envelope search (docs/check.md, "The envelope search"): what was searched, the verdict
map over the start region, the evidence per property kept apart by kind, and the worst run of
each property with its replay command and trajectory figure.

A docking problem's map is the start plane in the ROV frame (the campaign map,
:func:`hybridverify.campaign.maps.start_plane_map`) and its worst-case table has the dock time
and distance; any other automaton (a tank, a thermostat) gets a map over its first two
envelope inputs and the columns of its own properties.
"""

from __future__ import annotations

import numpy as np

from hybridverify.check.report_data import Absent, EnvelopeReport, EnvelopeWorst, ReportData
from hybridverify.report import figures as F
from hybridverify.report.blocks import (Block, Cell, Code, Figure, Heading, Paragraph,
                                        safe_name, table)
from hybridverify.report.sections.cases import case_series
from hybridverify.report.value_text import num, verdict_cell
from hybridverify.verdicts import EVIDENCE_MEANING, Evidence, Status

__all__ = ["blocks"]


def _point(point) -> str:
    if not point:
        return "–"
    return ", ".join(f"{k}={float(v):.5g}" for k, v in point.items())


def _summary(env: EnvelopeReport) -> list[Block]:
    r = env.result
    failed = f", {len(r.errors)} failed (not counted as evidence)" if r.errors else ""
    out: list[Block] = [
        Paragraph(f"Claim of the problem for this envelope: {r.claim}"),
        Paragraph(f"Searched: {r.runs} runs of base case {r.base_case} ({r.sample_runs} "
                  f"Sobol' coverage runs, {r.guided_runs} optimizer-guided by differential "
                  f"evolution on each property's margin){failed}; seed {r.seed}; "
                  f"{r.executor}; {num(r.wall_seconds, '.1f', 's')}. "
                  f"Result over the envelope: {r.status.upper()}."),
        Paragraph("What this means: a violated property has a counterexample, a real run "
                  "inside the envelope, with the command that replays it. A property with no "
                  f"counterexample rests on search evidence ({EVIDENCE_MEANING[Evidence.SEARCH]}"
                  "); it is not a proof. The proofs are the certificate's claims, each about "
                  "its stated model.", "note"),
        table(["Input", "Low", "High", "Unit"],
              [[d["name"], num(d["lo"], ".5g"), num(d["hi"], ".5g"), d["unit"] or "–"]
               for d in r.dims]),
    ]
    return out


def _map(data: ReportData, env: EnvelopeReport) -> list[Block]:
    rows = env.result.rows
    if not rows:
        return [Paragraph("No run to map.", "note")]
    title = f"{data.problem}: envelope search ({len(rows)} runs)"
    if env.docking and all("x" in r and "y" in r for r in rows):
        from hybridverify.campaign.maps import start_plane_map
        limits = data.vehicle_limits
        png = start_plane_map(rows, safety_radius=env.safety_radius or 5.0,
                              rov_size=limits.rov_size if limits else (2.1, 1.6, 1.7),
                              tube=env.map_tube, title=title)
        return [Figure("envelope-map", png,
                       "Each envelope run at its start position in the ROV frame, coloured by "
                       "outcome (top) and by its verdict over the properties against the base "
                       "case's expectations (bottom), with the safety zone D and the reach "
                       "tube of the base case's current.")]
    names = [d["name"] for d in env.result.dims]
    if not names:
        return [Paragraph("The envelope varies nothing: no map.", "note")]
    first = names[0]
    prop = next(iter(env.result.properties), None)
    if len(names) > 1:
        second, ylabel = names[1], names[1]
        y = [float(r.get(second, 0.0)) for r in rows]
    else:
        ylabel = f"margin of {prop}"
        y = [float(r.get(f"m_{prop}") or 0.0) for r in rows]
    png = F.verdict_scatter_figure(np.array([float(r.get(first, 0.0)) for r in rows]),
                                   np.array(y), [str(r.get("verdict")) for r in rows],
                                   first, ylabel, title)
    return [Figure("envelope-map", png,
                   f"Each envelope run over {first} and {ylabel}, coloured by its verdict over "
                   "the properties against the base case's expectations.")]


def _evidence_table(data: ReportData, env: EnvelopeReport) -> list[Block]:
    rows = []
    for name, p in env.result.properties.items():
        trace = env.trace_verdicts.get(name)
        rows.append([name, str(p.expected),
                     verdict_cell(trace) if trace is not None else "–",
                     verdict_cell(p.status), str(p.runs), str(p.guided_runs),
                     str(p.violations), num(p.min_margin, ".4g"),
                     Cell(_point(p.worst_point), mono=True)])
    out: list[Block] = [
        Heading(3, "Evidence per property"),
        table(["Property", "Expected", "Cases (trace)", "Envelope (search)", "Runs",
               "Guided", "Counterexamples", "Smallest margin", "Where"], rows),
        Paragraph("Cases: each property judged on the checked cases (one sampled run each). "
                  "Envelope: no counterexample found in the runs listed, or a counterexample. "
                  "Smallest margin: the least room towards the expected verdict (negative: "
                  "violated), in the units of the property's predicates.", "note")]
    proofs = [c for c in data.certificate_properties if c.evidence is Evidence.PROOF]
    if proofs:
        out += [Heading(3, "Formal claims (proofs about their stated models)"),
                table(["Claim", "Verdict", "Evidence"],
                      [[c.name, verdict_cell(c.status), c.evidence.value] for c in proofs]),
                Paragraph("Each claim is a proof about the model it states (the linear "
                          "subsystems and their gains, the reach tube's current bound...); "
                          "it is listed apart from the trace and search evidence above.",
                          "note")]
    return out


def _worst_row(env: EnvelopeReport, w: EnvelopeWorst) -> list:
    p = w.search
    ce = p.counterexample or {}
    run = None if isinstance(w.view, Absent) else w.view.result
    row = [p.name, verdict_cell(p.status), num(p.min_margin, ".4g"),
           num(ce.get("time"), ".2f"), str(ce.get("mode") or "–"),
           run.outcome if run is not None else "–"]
    if env.docking:
        row += [num(run.dock_time, ".2f") if run else "–",
                num(run.final_distance, ".4f") if run else "–",
                num(run.min_dist_rov_before_final_approach, ".3f") if run else "–"]
    else:
        for name in env.result.properties:
            q = run.properties.get(name) if run is not None else None
            row.append("–" if q is None else
                       q.status + ("" if q.margin is None else f" ({q.margin:.3g})"))
    return row


def _worst_figure(data: ReportData, w: EnvelopeWorst) -> list[Block]:
    if isinstance(w.view, Absent):
        return [Paragraph(f"No figure: {w.view.reason}.", "note")]
    name = safe_name(f"envelope-{w.search.name}")
    cs = case_series(data, w.view)
    caption = (f"Worst run of {w.search.name} over the envelope ({_point(w.search.worst_point)}),"
               " simulated again")
    if cs is not None:
        cs.title = f"{data.problem}: worst run of {w.search.name}"
        return [Figure(f"{name}-trajectory", F.trajectory_figure(cs),
                       caption + ": trajectory in the ROV frame, coloured by mode.")]
    s = w.view.result.series or {}
    if s.get("states") is not None and s.get("t") is not None:
        png = F.state_figure(np.asarray(s["t"], float), np.asarray(s["states"], float),
                             list(s.get("state_names") or []), list(s["modes"]),
                             title=f"{data.problem}: worst run of {w.search.name}",
                             mode_order=list(data.mode_order))
        return [Figure(f"{name}-states", png, caption + ": state trajectories.")]
    return [Paragraph("No trajectory was recorded for this run.", "note")]


def _worst_cases(data: ReportData, env: EnvelopeReport) -> list[Block]:
    cols = ["Property", "Verdict", "Margin", "Time (s)", "Mode", "Outcome"]
    cols += (["Dock time (s)", "Distance (m)", "Closest to ROV (m)"] if env.docking
             else list(env.result.properties))
    out: list[Block] = [Heading(3, "Worst case of each property"),
                        table(cols, [_worst_row(env, w) for w in env.worst])]
    drawn: dict[str, str] = {}                 # replay command -> the property drawn for it
    for w in env.worst:
        p = w.search
        label = "counterexample" if p.status is Status.VIOLATED else "worst run"
        out.append(Heading(4, f"{p.name}: {label}"))
        out.append(Paragraph(p.reason))
        if p.replay:
            out.append(Code(p.replay))
        if p.replay and p.replay in drawn:
            out.append(Paragraph(f"The same run as the worst case of {drawn[p.replay]} "
                                 "(figure above).", "note"))
            continue
        if p.replay:
            drawn[p.replay] = p.name
        out += _worst_figure(data, w)
    return out


def _errors(env: EnvelopeReport) -> list[Block]:
    if not env.result.errors:
        return []
    return [Heading(3, "Failed runs (not evidence)"),
            table(["Outcome", "Point", "Error"],
                  [[e.get("outcome") or "–", Cell(_point(e.get("point")), mono=True),
                    str(e.get("error") or "")] for e in env.result.errors])]


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Envelope search", "envelope")]
    env = data.envelope
    if isinstance(env, Absent):
        return out + [Paragraph(f"Envelope: {env.reason}.", "note")]
    return (out + _summary(env) + _map(data, env) + _evidence_table(data, env)
            + _worst_cases(data, env) + _errors(env))
