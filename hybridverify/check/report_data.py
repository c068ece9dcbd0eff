"""Everything the safety report shows, gathered once from a check result (no drawing here).

Syntax:   data = report_data(result)          # result: a CheckResult of check_problem
Inputs:   a :class:`~hybridverify.check.problem_result.CheckResult`.
Outputs:  a frozen :class:`ReportData`: the verdicts, the cases with what their figures need
          (the ROV-frame outline of the reach tube, the ROV-frame current, the vehicles'
          limits, the dock radius), the automaton and its DOT source, the certificate summary,
          hashes, versions, timings, the campaigns given to ``check --campaign``, the envelope
          search (its runs for the verdict map, the worst run of each property re-simulated
          for its trajectory figure: :class:`EnvelopeReport`) and the JSON of the result.  The report layer (:mod:`hybridverify.report`) only formats it.
Absence:  what cannot be shown is an :class:`Absent` with its reason, never a guess: a case
          with no reach tube, a case the automaton does not list, a result without automaton.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify.automata.dot import to_dot
from hybridverify.automata.model import Automaton, Case
from hybridverify.check.envelope_search import (EnvelopeResult, PropertySearch, envelope_case,
                                                replay_point)
from hybridverify.check.problem_result import CertificateIssuer, CertificateProperty, CheckResult
from hybridverify.check.results import CaseResult
from hybridverify.sim.docking_system import DockSettings, Scenario
from hybridverify.tube_view import TubeView
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.rov import ROV
from hybridverify.verdicts import Status

__all__ = ["Absent", "TubeOutline", "VehicleLimits", "CaseReport", "EnvelopeWorst",
           "EnvelopeReport", "ReportData", "CertificateIssuer", "report_data", "tube_geometry",
           "case_key"]



@dataclass(frozen=True)
class Absent:
    """Something the report cannot show, and why (said in the report where it would be)."""

    reason: str


@dataclass(frozen=True)
class TubeOutline:
    """A reach tube's outlines in the ROV frame, for the case figures.

    ``fill``: one closed polygon per certified slice (the t = -T slice, the largest, first);
    ``outer``: the optimal-control outer boundary of the t = -T slice, an upper and a lower
    polyline (empty when the tube has no boundary solves); ``slice_psi`` (rad) and
    ``slice_r`` (rad/s): the heading and yaw rate at which the (x, y) slices are taken.
    """

    fill: tuple[np.ndarray, ...]
    outer: tuple[np.ndarray, ...]
    slice_psi: float | None
    slice_r: float | None


@dataclass(frozen=True)
class VehicleLimits:
    """The vehicle models' limits drawn on the actuation and trajectory figures."""

    fin_limit: float                               # rad
    thrust_limit: float                            # N
    rov_size: tuple[float, float, float]           # m


@dataclass(frozen=True)
class CaseReport:
    """One checked case and what its figures need beyond its own series."""

    result: CaseResult
    key: str                                       # the case number or name, as a string
    reach: Mapping[str, Any]                       # the tube summary of check (may be empty)
    tube: TubeOutline | Absent
    current: tuple[float, float] | Absent          # ROV-frame current (x, y), m/s


@dataclass(frozen=True)
class EnvelopeWorst:
    """The worst run of one property over the envelope, simulated again for its figure."""

    search: PropertySearch
    view: CaseReport | Absent                      # the re-simulated run, as a case


@dataclass(frozen=True)
class EnvelopeReport:
    """The envelope search as the report shows it.

    ``docking``: the runs drive vehicles (the map is over the start plane, the worst-case
    table has dock time and distance columns); otherwise the map is over the first two
    envelope inputs and the table has the problem's own property columns.  ``map_tube``: the
    certified t = -T slice of the base case's reach tube ({x, upper, lower, label}) for the
    start-plane map, or None.
    """

    result: EnvelopeResult
    worst: tuple[EnvelopeWorst, ...]
    docking: bool
    safety_radius: float
    map_tube: Mapping[str, Any] | None
    trace_verdicts: Mapping[str, Status]           # each property over the cases


@dataclass(frozen=True)
class ReportData:
    """What the safety report shows; built by :func:`report_data`, read-only after."""

    problem: str
    file: str
    description: str
    command: str
    status: Status
    cases: tuple[CaseReport, ...]
    automaton: Automaton | None                    # drawn with the paths taken
    dot_source: str | Absent                       # Graphviz DOT of the automaton
    mode_order: tuple[str, ...]                    # every mode name: one colour per mode
    certificate_properties: tuple[CertificateProperty, ...]
    certificate_path: str | None
    certificate_summary: Mapping[str, Any]
    counterexamples: tuple[Mapping[str, Any], ...]
    findings: tuple[str, ...]
    hashes: Mapping[str, str]
    timings: Mapping[str, float]
    versions: Mapping[str, str]
    campaigns: tuple[Mapping[str, Any], ...]       # as read by report.campaign_output
    envelope: EnvelopeReport | Absent              # the envelope search, or why there is none
    dock_radius: float                             # m
    vehicle_limits: VehicleLimits | None           # None when no case drives vehicles
    docking: bool                                  # a vehicle supervisor: dock columns shown
    result_json: Mapping[str, Any]                 # CheckResult.to_json(), for report.json
    certificate_for: CertificateIssuer | None      # issues the certificate for a directory


def case_key(case: CaseResult) -> str:
    return str(case.case)


def _certificate_issuer(result: CheckResult) -> CertificateIssuer | None:
    """The pipeline's certificate issuer for a directory (None when there is nothing to certify)."""
    return result.certificate_for if result.certificate_issuer is not None else None


def _tube_boundaries(tube: TubeView) -> tuple[list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                                              tuple[np.ndarray, np.ndarray, np.ndarray] | None]:
    """(x, upper y, lower y) per certified slice, the t = -T slice first; and (x0, upper y0,
    lower y0) of the optimal-control boundary, sorted by x0 (None without boundary solves)."""
    certified = []
    for sl in sorted(tube.slices, key=lambda s: s.t):
        b = tube.certified_boundary(sl.t)
        if b.size:
            certified.append((b.x, b.upper, b.lower))
    ob = tube.ocp_boundary()
    if not ob.size:
        return certified, None
    order = np.argsort(ob.x0)
    return certified, (ob.x0[order], ob.upper[order], ob.lower[order])


# -- the tube, the current, the vehicles ------------------------------------------------------

def tube_geometry(tube: TubeView | None) -> dict[str, list[np.ndarray]]:
    """ROV-frame outlines of a reach tube for plots.

    ``fill``: one closed polygon per certified slice (extreme inside y per x column, upper
    edge forwards then lower edge back), the t = -T slice (the largest) first.
    ``outer``: the optimal-control (outer-estimate) boundary of the t = -T slice, as an upper
    and a lower polyline.  Empty lists when the tube has no slices or no boundary solves.
    """
    out: dict[str, list[np.ndarray]] = {"fill": [], "outer": []}
    if tube is None:
        return out
    certified, ocp = _tube_boundaries(tube)
    for x, upper, lower in certified:
        out["fill"].append(np.vstack([np.column_stack([x, upper]),
                                      np.column_stack([x, lower])[::-1]]))
    if ocp is not None:
        x0, upper, lower = ocp
        out["outer"] = [np.column_stack([x0, upper]), np.column_stack([x0, lower])]
    return out


def _tube_outline(tube: TubeView | None) -> TubeOutline | Absent:
    if tube is None:
        return Absent("this problem uses no reach tube")
    geom = tube_geometry(tube)
    return TubeOutline(fill=tuple(geom["fill"]), outer=tuple(geom["outer"]),
                       slice_psi=tube.slice_psi, slice_r=tube.slice_r)


def _automaton_case(automaton: Automaton | None, key: str) -> Case | None:
    for case in getattr(automaton, "cases", ()) or ():
        if str(case.key) == key:
            return case
    return None


def _rov_frame_current(automaton: Automaton | None, key: str,
                       case: Case | None = None) -> tuple[float, float] | Absent:
    """The case's current in the ROV's initial body frame (x, y), for the figures' arrow
    (``case``: a case not listed in the automaton, an envelope run)."""
    case = case or _automaton_case(automaton, key)
    if case is None:
        return Absent(f"the automaton does not list case {key}")
    sc = Scenario.from_case(case, automaton.source)   # validated by check.run.load_problem
    psi = float(sc.rov_motion.start_heading)
    cur = np.asarray(sc.current, dtype=float)
    return (math.cos(psi) * cur[0] + math.sin(psi) * cur[1],
            -math.sin(psi) * cur[0] + math.cos(psi) * cur[1])


def _has_vehicle_series(case: CaseResult) -> bool:
    s = case.series or {}
    return s.get("rel") is not None and s.get("t") is not None


@lru_cache(maxsize=1)
def _vehicle_limits() -> VehicleLimits:
    """Fin and thrust limits of the LAUV and the ROV's size, from the vehicles' defaults."""
    lauv, rov = LAUV(), ROV()
    return VehicleLimits(float(lauv.fin_limit), float(lauv.thrust_limit),
                         tuple(float(x) for x in rov.size))


def _dock_radius(automaton: Automaton | None) -> float:
    """The dock acceptance radius of the automaton's settings (the default without one)."""
    if automaton is None:
        return float(DockSettings.dock_radius)
    return float(DockSettings.from_metadata(dict(automaton.metadata or {}),
                                            automaton.source).dock_radius)


def _case_report(result: CheckResult, case: CaseResult) -> CaseReport:
    key = case_key(case)
    tubes = result.tubes or {}
    tube = tubes.get(case.case, tubes.get(key))
    reach = dict((result.reach or {}).get(key) or {})
    if not _has_vehicle_series(case):
        none = Absent("no vehicle trajectory was recorded for this case")
        return CaseReport(result=case, key=key, reach=reach, tube=none, current=none)
    return CaseReport(result=case, key=key, reach=reach, tube=_tube_outline(tube),
                      current=_rov_frame_current(result.automaton, key))


def _point_key(point: Mapping[str, Any]) -> tuple:
    return tuple(sorted((k, float(v)) for k, v in point.items()))


def _worst_view(automaton: Automaton, run: CaseResult, case: Case, key: str) -> CaseReport:
    if not _has_vehicle_series(run):
        none = Absent("no vehicle trajectory was recorded for this run")
        return CaseReport(result=run, key=key, reach={}, tube=none, current=none)
    from hybridverify.check.tubes import tube_for_case
    return CaseReport(result=run, key=key, reach={},
                      tube=_tube_outline(tube_for_case(automaton, case)),
                      current=_rov_frame_current(automaton, key, case))


def _map_tube(automaton: Automaton, base: Case) -> dict[str, Any] | None:
    """The certified t = -T slice of the base case's tube, for the start-plane map."""
    from hybridverify.check.tubes import tube_for_case
    tube = tube_for_case(automaton, base)
    if tube is None:
        return None
    b = tube.certified_boundary()
    if b.size < 2:
        return None
    return {"x": b.x, "upper": b.upper, "lower": b.lower,
            "label": f"reach tube, t = {b.t:g} s slice (base-case current)"}


def _envelope_report(result: CheckResult) -> EnvelopeReport | Absent:
    """The envelope search with each property's worst run simulated again (the runs the
    search already replayed, the violated ones, are reused; equal points are run once)."""
    env, a = result.envelope, result.automaton
    if env is None:
        return Absent(result.envelope_note or "not searched")
    if a is None or getattr(a, "envelope", None) is None:
        return Absent("the automaton and its envelope were not available")
    from hybridverify.check.run import select_cases, uses_vehicles
    runs: dict[tuple, CaseResult] = {}
    worst = []
    for name, p in env.properties.items():
        if p.worst_point is None:
            worst.append(EnvelopeWorst(p, Absent("no run of the envelope completed")))
            continue
        pk = _point_key(p.worst_point)
        if pk not in runs:
            runs[pk] = env.worst_runs.get(name) or replay_point(a, p.worst_point)
        case, _ = envelope_case(a, p.worst_point)
        worst.append(EnvelopeWorst(p, _worst_view(a, runs[pk], case, f"envelope-{name}")))
    docking = uses_vehicles(a)
    base = select_cases(a, a.envelope.base_case)[0]
    settings = DockSettings.from_metadata(dict(a.metadata or {}), a.source) if docking else None
    return EnvelopeReport(result=env, worst=tuple(worst), docking=docking,
                          safety_radius=float(settings.safety_radius) if settings else 0.0,
                          map_tube=_map_tube(a, base) if docking else None,
                          trace_verdicts=result.trace_verdicts())


def _dot_source(automaton: Automaton | None) -> str | Absent:
    if automaton is None:
        return Absent("the automaton was not available")
    return to_dot(automaton)


# -- the builder -------------------------------------------------------------------------------

def report_data(result: CheckResult) -> ReportData:
    """Gather what the report of ``result`` shows; ``result`` is left unchanged."""
    a = result.automaton
    cases = tuple(_case_report(result, c) for c in result.cases)
    env = _envelope_report(result)
    vehicle = any(_has_vehicle_series(c) for c in result.cases) or (
        not isinstance(env, Absent) and env.docking)
    return ReportData(
        problem=result.problem, file=str(result.file), description=result.description or "",
        command=result.command, status=result.status, cases=cases, automaton=a,
        dot_source=_dot_source(a),
        mode_order=tuple(a.mode_names) if a is not None else (),
        certificate_properties=tuple(result.certificate_properties),
        certificate_path=result.certificate_path,
        certificate_summary=dict(result.certificate_summary or {}),
        counterexamples=tuple(result.counterexamples()),
        findings=tuple(str(f) for f in result.findings or ()),
        hashes=dict(result.hashes or {}), timings=dict(result.timings or {}),
        versions=dict(result.versions or {}),
        campaigns=tuple(getattr(result, "campaigns", None) or ()),
        envelope=env,
        dock_radius=_dock_radius(a) if vehicle else _dock_radius(None),
        vehicle_limits=_vehicle_limits() if vehicle else None,
        docking=result.drives_vehicles,
        result_json=result.to_json(), certificate_for=_certificate_issuer(result))
