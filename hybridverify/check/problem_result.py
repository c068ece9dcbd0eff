"""The result of checking one problem: cases, envelope search, certificate, reach tubes, verdict.

A property's verdict rests on kinds of evidence kept apart (docs/check.md, "Evidence"):
``trace`` (the cases), ``search`` (the envelope: no counterexample in N runs is evidence, not
proof) and, listed apart, the certificate's ``proof`` claims about their stated models.  A
counterexample anywhere makes the problem ``violated``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hybridverify.check.envelope_search import EnvelopeResult
from hybridverify.check.results import CaseResult, clean_json, judged
from hybridverify.check.run import uses_vehicles
from hybridverify.tube_view import TubeView
from hybridverify.verdicts import EVIDENCE_MEANING, Evidence, Status, combine

CertificateIssuer = Callable[[Path], "dict[str, Any] | None"]
"""Issues a problem's certificate for the directory it will be written to (input paths are
relative to it, so that `hybridverify verify` finds them again); None: nothing to certify."""


@dataclass
class CertificateProperty:
    """A problem-level property decided by the certificate (LMI, sliding, matching...)."""

    name: str
    status: Status
    margin: float | None
    reason: str
    claims: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.status = Status(self.status)

    @property
    def evidence(self) -> Evidence:
        """``trace`` for a case's trace claim (``caseN``: one run, re-simulated by `verify`),
        ``proof`` for the others (LMIs, sliding conditions, attainability (5.48) through the
        tube): claims about their stated models."""
        return Evidence.TRACE if self.name.startswith("case") else Evidence.PROOF


@dataclass
class CheckResult:
    """Everything `hybridverify check` found for one problem.

    ``certificate_document``: the certificate as issued for the problem file's directory (None
    when not certified); ``certificate_issuer``: issues it again for another directory, see
    :meth:`certificate_for`.
    """

    problem: str
    file: str
    description: str
    cases: list[CaseResult]
    certificate_properties: list[CertificateProperty]
    certificate_path: str | None
    certificate_summary: dict[str, Any]
    reach: dict[str, Any]                 # tube summaries by case
    findings: list[str]                   # static-check warnings
    hashes: dict[str, str]
    timings: dict[str, float]
    command: str
    versions: dict[str, str]
    automaton: Any = field(default=None, repr=False)
    tubes: dict[str, TubeView] = field(default_factory=dict, repr=False)
    report_paths: dict[str, str] = field(default_factory=dict)
    campaigns: list[dict] = field(default_factory=list, repr=False)   # for the report
    certificate_document: dict[str, Any] | None = field(default=None, repr=False)
    certificate_issuer: CertificateIssuer | None = field(default=None, repr=False,
                                                         compare=False)
    envelope: EnvelopeResult | None = None      # the envelope search (None: not searched)
    envelope_note: str | None = None            # why it was not searched

    def certificate_for(self, directory: str | Path) -> dict[str, Any] | None:
        """The certificate issued for ``directory`` (the one it will be written to), or None
        when the problem has nothing to certify (no vehicle claims, or ``certify=False``)."""
        if self.certificate_issuer is None:
            return None
        return self.certificate_issuer(Path(directory))

    @property
    def drives_vehicles(self) -> bool:
        """A vehicle supervisor: its case tables carry dock time and final distance (issue 12
        item 7; a tank or a thermostat gets the columns of its own properties only).  Without
        the automaton (a result read back from JSON): whether a case measured the distance to
        the ROV, which every vehicle run does."""
        if self.automaton is not None:
            return uses_vehicles(self.automaton)
        return any(c.dock_time is not None or c.min_dist_rov_before_final_approach is not None
                   for c in self.cases)

    @property
    def status(self) -> Status:
        """Every case, every envelope property and every gating certificate property,
        combined (Kleene)."""
        searched = [] if self.envelope is None else [self.envelope.status]
        return combine([c.status for c in self.cases] + searched
                       + [p.status for p in self.certificate_properties])

    def trace_verdicts(self) -> dict[str, Status]:
        """Each property over the cases (evidence ``trace``), judged against its expectation
        in each case and combined."""
        out: dict[str, list[Status]] = {}
        for c in self.cases:
            for name, p in c.properties.items():
                out.setdefault(name, []).append(judged(p))
        return {n: combine(v) for n, v in out.items()}

    def evidence(self) -> dict[str, Any]:
        """The verdicts by kind of evidence, kept apart: ``trace`` (per property over the
        cases), ``search`` (per property over the envelope, None when not searched) and
        ``proof`` (the certificate's gating properties, each about its stated model)."""
        search = None
        if self.envelope is not None:
            search = {"meaning": EVIDENCE_MEANING[Evidence.SEARCH],
                      "runs": self.envelope.completed,
                      "guided_runs": self.envelope.guided_runs,
                      "properties": {n: {"verdict": p.status, "reason": p.reason}
                                     for n, p in self.envelope.properties.items()}}
        return {"trace": {"meaning": EVIDENCE_MEANING[Evidence.TRACE],
                          "cases": len(self.cases),
                          "properties": self.trace_verdicts()},
                "search": search,
                "proof": {"meaning": EVIDENCE_MEANING[Evidence.PROOF],
                          "properties": {p.name: p.status for p in self.certificate_properties
                                         if p.evidence is Evidence.PROOF}}}

    def exit_code(self, allow_unknown: bool = False) -> int:
        v = self.status
        if v is Status.HOLDS or (v is Status.UNKNOWN and allow_unknown):
            return 0
        return 1

    def counterexamples(self) -> list[dict]:
        out = []
        for c in self.cases:
            out.extend(c.counterexamples())
        if self.envelope is not None:
            out.extend(self.envelope.counterexamples())
        for p in self.certificate_properties:
            if p.status is Status.VIOLATED:
                out.append({"property": p.name, "verdict": p.status, "reason": p.reason})
        return out

    def to_json(self) -> dict:
        return clean_json({
            "problem": self.problem, "file": self.file, "description": self.description,
            "verdict": self.status,
            "cases": [c.to_json() for c in self.cases],
            "certificate": {"path": self.certificate_path, "summary": self.certificate_summary,
                            "properties": {p.name: {"verdict": p.status, "margin": p.margin,
                                                    "reason": p.reason, "claims": p.claims,
                                                    "evidence": p.evidence}
                                           for p in self.certificate_properties}},
            "reach": self.reach, "findings": self.findings, "hashes": self.hashes,
            "timings": self.timings, "command": self.command, "versions": self.versions,
            "reports": self.report_paths,
            "campaigns": [{"dir": c["dir"], "runs": c["summary"].get("runs"),
                           "fraction_docked": c["summary"].get("fraction_docked")}
                          for c in self.campaigns],
            "counterexamples": self.counterexamples(),
            "envelope": None if self.envelope is None else self.envelope.to_json(),
            "envelope_note": self.envelope_note,
            "evidence": self.evidence(),
        })
