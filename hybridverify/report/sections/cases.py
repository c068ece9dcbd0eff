"""Each case: its facts (path, switches, dock time, reach tube) and its figures.

A vehicle case gets four figures (thesis figures 6.1-6.3 and 6.20-6.21): the trajectory in
the ROV frame with the reach-set cone, the final approach with every slice of the tube, the
distance against time, and the velocities with the actuation.  An ODE case gets its state
trajectories; a case without recorded series a note.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.check.report_data import Absent, CaseReport, ReportData
from hybridverify.report import figures as F
from hybridverify.report.blocks import Block, Figure, Heading, Paragraph, safe_name, table
from hybridverify.report.value_text import num, short, value_text

__all__ = ["blocks", "case_blocks", "case_series"]


def _jumps(c: Any) -> list[tuple[float, str]]:
    return [(float(j["time"]), str(j["target"])) for j in c.jumps
            if j.get("source") is not None]


def case_series(data: ReportData, view: CaseReport) -> F.CaseSeries | None:
    """The figure data of a vehicle case (None for an ODE case or a case without series)."""
    c = view.result
    s = c.series or {}
    if s.get("rel") is None or s.get("t") is None or data.vehicle_limits is None:
        return None
    limits = data.vehicle_limits
    tube = view.tube
    inside = s.get("inside_brs")
    return F.CaseSeries(
        t=np.asarray(s["t"], dtype=float), rel=np.asarray(s["rel"], dtype=float),
        modes=list(s["modes"]), nu=np.asarray(s["nu"], dtype=float),
        inputs=np.asarray(s["inputs"], dtype=float),
        distance=np.asarray(s["distance"], dtype=float),
        waypoints=None if s.get("waypoints") is None else np.asarray(s["waypoints"], float),
        tube_boundary=[] if isinstance(tube, Absent) else list(tube.outer),
        tube_fill=[] if isinstance(tube, Absent) else list(tube.fill),
        inside_brs=None if inside is None else np.asarray(inside, dtype=bool),
        current=None if isinstance(view.current, Absent) else view.current,
        safety_radius=float(s.get("safety_radius") or 5.0), dock_radius=data.dock_radius,
        rov_size=limits.rov_size, fin_limit=limits.fin_limit,
        thrust_limit=limits.thrust_limit, jumps=_jumps(c),
        title=f"{c.problem} case {c.case}", mode_order=list(data.mode_order))


def _facts(view: CaseReport) -> list[list[str]]:
    c = view.result
    switches = "; ".join(f"t = {j['time']:.2f} s: {j['source']} → {j['target']}"
                         for j in c.jumps if j.get("source") is not None)
    facts = [
        ["Description", c.label or "–"],
        ["Expected / outcome / verdict",
         f"{c.expected_outcome or '–'} / {c.outcome} / {c.status}"],
        ["Path", " → ".join(c.modes) or "–"],
        ["Mode switches", switches or "none"],
    ]
    if c.docked:
        facts += [["Dock time", num(c.dock_time, ".2f", "s")],
                  ["Final distance (offsets y, z)",
                   f"{num(c.final_distance, '.4f')} m ({num(c.offset_y, '+.4f')}, "
                   f"{num(c.offset_z, '+.4f')})"]]
    if c.min_dist_rov_before_final_approach is not None:
        facts.append(["Closest to the ROV before the final approach",
                      num(c.min_dist_rov_before_final_approach, ".3f", "m")])
    facts += [["Simulated", f"{num(c.duration, '.2f')} s, ended: {c.end_reason} "
                            f"(wall time {num(c.wall_time, '.2f')} s)"]]
    reach: Mapping[str, Any] = view.reach
    if reach:
        facts.append(["Reach tube", "; ".join(f"{k} = {value_text(v, 80)}"
                                              for k, v in reach.items()
                                              if k != "spec_digest")])
    return facts


def _captions(view: CaseReport, cs: F.CaseSeries) -> tuple[str, str]:
    """(the cone's words in the trajectory caption, the final approach's caption)."""
    key = view.key
    if not (cs.tube_fill or cs.tube_boundary):
        return "", (f"Case {key}: the final approach in the horizontal plane (this problem "
                    "uses no reach tube).")
    cone = ("the reach-set cone (certified slice at t = -T, filled; optimal-control "
            "outer boundary, black), ")
    tube = view.tube
    psi = None if isinstance(tube, Absent) else tube.slice_psi
    r = None if isinstance(tube, Absent) else tube.slice_r
    at = (f" The slices are drawn at heading {math.degrees(psi):.0f} deg and yaw rate "
          f"{num(r, '.2g')} rad/s in the ROV frame: a vehicle crabbing into the current "
          "can be certified inside the tube while outside these slices."
          if psi is not None and r is not None else "")
    return cone, (f"Case {key}: the final approach in the horizontal plane with every "
                  "slice of the reach tube (the outermost t = -T filled, inner ones with "
                  "less time left); dots mark samples certified inside the tube." + at)


def _vehicle_figures(view: CaseReport, cs: F.CaseSeries) -> list[Block]:
    key, name = view.key, f"case{view.key}"
    cone, approach = _captions(view, cs)
    return [
        Figure(f"{name}-trajectory", F.trajectory_figure(cs),
               f"Case {key}: trajectory in the ROV frame (XY and XZ), coloured by mode, with "
               f"the waypoints, {cone}the {cs.safety_radius:g} m safety circle, the ROV "
               "and the dock."),
        Figure(f"{name}-final-approach", F.final_approach_figure(cs), approach),
        Figure(f"{name}-distance", F.distance_figure(cs),
               f"Case {key}: position in the ROV frame and distance to the dock against "
               "time; vertical lines are the mode switches."),
        Figure(f"{name}-actuation", F.actuation_figure(cs),
               f"Case {key}: body velocities (relative to the water) and actuation, thrust "
               "in N and fins in degrees, with the actuator limits (dashed)."),
    ]


def case_blocks(data: ReportData, view: CaseReport) -> list[Block]:
    """One case: heading, facts table, figures (or a note when none can be drawn)."""
    c, key = view.result, view.key
    out: list[Block] = [Heading(3, f"Case {key}: {short(c.label, 90)}", f"case-{safe_name(key)}"),
                        table(["", ""], _facts(view))]
    cs = case_series(data, view)
    if cs is not None:
        return out + _vehicle_figures(view, cs)
    s = c.series or {}
    if s.get("states") is not None and s.get("t") is not None:
        png = F.state_figure(np.asarray(s["t"], float), np.asarray(s["states"], float),
                             list(s.get("state_names") or []), list(s["modes"]), _jumps(c),
                             title=f"{c.problem} case {key}", mode_order=list(data.mode_order))
        out.append(Figure(f"case{key}-states", png,
                          f"Case {key}: state trajectories against time, coloured by mode."))
        return out
    out.append(Paragraph("No trajectory was recorded for this case: no figures.", "note"))
    return out


def blocks(data: ReportData) -> list[Block]:
    out: list[Block] = [Heading(2, "Cases", "cases")]
    for view in data.cases:
        out += case_blocks(data, view)
    return out
