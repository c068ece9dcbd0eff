"""Results of a check: per case and per problem.  Plain data, JSON-ready.

Property results are :class:`hybridverify.automata.properties.PropertyResult` (a three-valued
:class:`~hybridverify.verdicts.Status`, an STL robustness margin and a counterexample).  The
JSON keys keep the name ``verdict`` for a status (report.json is a file format).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from hybridverify.automata.properties import PropertyResult
from hybridverify.verdicts import Status, combine


def clean_json(value: Any) -> Any:
    """JSON-safe: numpy scalars to floats, non-finite floats to None, tuples to lists."""
    if isinstance(value, dict):
        return {str(k): clean_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean_json(v) for v in value]
    if hasattr(value, "tolist"):
        return clean_json(value.tolist())
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def judged(result: PropertyResult) -> Status:
    """A property's contribution to the case verdict: as expected counts as holding.

    An ``unknown`` is never rounded up: it stays unknown even when it was expected.
    """
    if result.status is Status.UNKNOWN:
        return Status.UNKNOWN
    return Status.HOLDS if result.status == result.expected else Status.VIOLATED


@dataclass
class CaseResult:
    """The closed-loop run of one case and the verdict of every property on it."""

    problem: str
    case: int | str
    label: str
    expected_outcome: str | None
    outcome: str                       # docked | aborted | missed | collided | incomplete ...
    docked: bool
    aborted: bool
    dock_time: float | None
    final_distance: float | None
    offset_y: float | None
    offset_z: float | None
    min_dist_rov_before_final_approach: float | None
    modes: list[str]
    jumps: list[dict]
    properties: dict[str, PropertyResult]
    duration: float
    end_reason: str
    wall_time: float = 0.0
    series: dict[str, Any] = field(default_factory=dict, repr=False)   # for figures only
    outcome_judged: bool = True   # False: the expected outcome is a label, not a mode

    @property
    def outcome_as_expected(self) -> bool:
        return (not self.outcome_judged or self.expected_outcome is None
                or self.outcome == self.expected_outcome)

    @property
    def worst_margin(self) -> float | None:
        """The smallest margin towards an unexpected verdict: a property expected to hold
        counts with its robustness, one expected to be violated with minus its robustness.
        (The margins of different properties may have different units.)"""
        margins = [(p.margin if p.expected is not Status.VIOLATED else -p.margin)
                   for p in self.properties.values()
                   if p.margin is not None and math.isfinite(p.margin)]
        return min(margins) if margins else None

    @property
    def status(self) -> Status:
        """Every property judged (:func:`judged`) and the outcome, combined (Kleene)."""
        statuses = [judged(p) for p in self.properties.values()]
        statuses.append(Status.HOLDS if self.outcome_as_expected else Status.VIOLATED)
        return combine(statuses)


    def counterexamples(self) -> list[dict]:
        """Violated (or unexpected) properties with where they failed."""
        out = []
        for name, p in self.properties.items():
            if judged(p) is Status.VIOLATED:
                ce = p.counterexample.to_dict() if p.counterexample else {}
                out.append({"case": self.case, "property": name, "verdict": p.status,
                            "expected": p.expected, "reason": p.reason, **ce})
        if not self.outcome_as_expected:
            out.append({"case": self.case, "property": "outcome", "verdict": self.outcome,
                        "expected": self.expected_outcome,
                        "reason": f"outcome {self.outcome}, expected {self.expected_outcome}",
                        "time": self.duration, "mode": self.modes[-1] if self.modes else None})
        return out

    def to_json(self) -> dict:
        return clean_json({
            "problem": self.problem, "case": self.case, "label": self.label,
            "expected": self.expected_outcome, "outcome": self.outcome,
            "docked": self.docked, "aborted": self.aborted, "dock_time": self.dock_time,
            "final_distance": self.final_distance, "offset_y": self.offset_y,
            "offset_z": self.offset_z,
            "min_dist_rov_before_final_approach": self.min_dist_rov_before_final_approach,
            "modes": self.modes, "jumps": self.jumps, "duration": self.duration,
            "end_reason": self.end_reason, "verdict": self.status,
            "worst_margin": self.worst_margin,
            "properties": {k: {"verdict": p.status, "expected": p.expected,
                               "margin": p.margin, "reason": p.reason,
                               "between_samples": p.between_samples,
                               "counterexample": (p.counterexample.to_dict()
                                                  if p.counterexample else None)}
                           for k, p in self.properties.items()},
        })
