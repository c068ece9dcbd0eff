"""The falsification targets of a campaign: a property of the automaton, or a docking metric.

Lower score = worse, so the search (:func:`hybridverify.search.falsify.minimise`) minimises:

* a property of the automaton: :class:`~hybridverify.search.falsify.PropertyTarget`, its STL
  robustness margin (the search layer scores every property of any automaton the same way);
* ``final_distance``: minus the distance from the dock centre at latching; a run that does not
  dock scores minus (dock radius + closest approach), below every docked run;
* ``min_dist_rov``: the smallest distance to the ROV before the final approach (a violation
  below the safety radius).

See docs/campaign.md, "Falsification".
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from hybridverify.errors import InputError, did_you_mean
from hybridverify.search.falsify import BAD, PropertyTarget
from hybridverify.search.runner import ERROR_OUTCOMES
from hybridverify.verdicts import Status

METRIC_TARGETS = ("final_distance", "min_dist_rov")


@dataclass(frozen=True)
class MetricTarget:
    """A docking metric of the results row: ``final_distance`` or ``min_dist_rov``."""

    name: str
    dock_radius: float = 0.5
    safety_radius: float = 5.0
    kind = "metric"

    @property
    def description(self) -> str:
        if self.name == "final_distance":
            return "distance from the dock centre at latching (largest is worst)"
        return "distance to the ROV before the final approach (smallest is worst)"

    def score(self, row: Mapping[str, Any]) -> float:
        """Lower is worse; :data:`~hybridverify.search.falsify.BAD` for a run without
        metrics."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return BAD
        if self.name == "final_distance":
            if row.get("outcome") == "docked" and row.get("final_distance") is not None:
                return -float(row["final_distance"])
            closest = row.get("closest_approach")
            return -(self.dock_radius + (float(closest) if closest is not None else 100.0))
        value = row.get("min_dist_rov")
        return BAD if value is None else float(value)

    def violated(self, row: Mapping[str, Any]) -> bool:
        """Whether the run breaks the target (a miss, the safety zone)."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return False
        if self.name == "final_distance":
            return row.get("outcome") != "docked"
        return self.score(row) < self.safety_radius

    def value_text(self, row: Mapping[str, Any]) -> str:
        """The target's value in words, for reports."""
        if self.name == "final_distance":
            if row.get("outcome") == "docked":
                return f"docked {row.get('final_distance'):.4g} m from the dock centre"
            ca = row.get("closest_approach")
            return (f"{row.get('outcome')}" +
                    ("" if ca is None else f", closest approach {ca:.4g} m"))
        v = row.get("min_dist_rov")
        return "no distance" if v is None else f"{v:.4g} m from the ROV before the final approach"


Target = PropertyTarget | MetricTarget


def make_target(name: str, automaton, base_case=None, settings=None) -> Target:
    """The target named on the command line (InputError with a suggestion otherwise).

    A property's expectation is the base case's (``expect`` of the case, else of the
    property).
    """
    props = {p.name: p for p in automaton.properties}
    dock = float(getattr(settings, "dock_radius", 0.5)) if settings else 0.5
    safe = float(getattr(settings, "safety_radius", 5.0)) if settings else 5.0
    if name in props:
        overrides = dict(getattr(base_case, "expect", {}) or {})
        expected = overrides.get(name, props[name].expect) or Status.HOLDS
        return PropertyTarget(name, Status(expected))
    if name in METRIC_TARGETS:
        return MetricTarget(name, dock_radius=dock, safety_radius=safe)
    choices = [*props, *METRIC_TARGETS]
    raise InputError(f"unknown falsification target `{name}`", file=automaton.source,
                     hint=did_you_mean(name, choices) or "one of " + ", ".join(choices))
