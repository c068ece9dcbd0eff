"""Falsification: search the campaign space for the worst case of one target.

Targets (lower score = worse, so the search minimises):

* a property of the automaton: its STL robustness margin (signed so that a property expected
  to fail is "worst" where it holds); an ``unknown`` verdict scores 0 (undecided is as bad as
  the boundary) and a vacuous ``holds`` (no margin) scores high;
* ``final_distance``: minus the distance from the dock centre at latching; a run that does not
  dock scores minus (dock radius + closest approach), below every docked run;
* ``min_dist_rov``: the smallest distance to the ROV before the final approach (a violation
  below the safety radius).

The search is scipy's differential evolution over the unit cube (:func:`search`), its first
population the worst samples of the campaign, its budget a number of new closed-loop runs
(already simulated points are free).  Runs that fail (error, timeout, crash) are reported
separately and never chosen as the worst case.
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution

from hybridverify.campaign.worker import ERROR_OUTCOMES
from hybridverify.errors import InputError, did_you_mean
from hybridverify.verdicts import Status

METRIC_TARGETS = ("final_distance", "min_dist_rov")
BAD = 1e12            # the score of a run that produced no metrics
VACUOUS = 1e6         # the score of a property that holds vacuously (no margin)


@dataclass(frozen=True)
class Target:
    """What a falsification minimises, and when a score is a violation."""

    name: str
    kind: str                        # property | metric
    expected: Status = Status.HOLDS  # for properties
    dock_radius: float = 0.5
    safety_radius: float = 5.0

    @property
    def description(self) -> str:
        if self.kind == "property":
            return f"robustness margin of property `{self.name}`"
        if self.name == "final_distance":
            return "distance from the dock centre at latching (largest is worst)"
        return "distance to the ROV before the final approach (smallest is worst)"

    def score(self, row: Mapping[str, Any]) -> float:
        """Lower is worse; :data:`BAD` for a run without metrics."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return BAD
        if self.kind == "property":
            verdict = row.get(f"v_{self.name}")
            margin = row.get(f"m_{self.name}")
            if verdict == Status.UNKNOWN or verdict in (None, ""):
                return 0.0
            if margin is None:
                holds = verdict == self.expected
                return VACUOUS if holds else -1e-9
            return float(margin) if self.expected is Status.HOLDS else -float(margin)
        if self.name == "final_distance":
            if row.get("outcome") == "docked" and row.get("final_distance") is not None:
                return -float(row["final_distance"])
            closest = row.get("closest_approach")
            return -(self.dock_radius + (float(closest) if closest is not None else 100.0))
        value = row.get("min_dist_rov")
        return BAD if value is None else float(value)

    def violated(self, row: Mapping[str, Any]) -> bool:
        """Whether the run breaks the target (a property verdict, a miss, the safety zone)."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return False
        if self.kind == "property":
            v = row.get(f"v_{self.name}")
            return v not in (Status.UNKNOWN, None, "") and v != self.expected
        if self.name == "final_distance":
            return row.get("outcome") != "docked"
        return self.score(row) < self.safety_radius

    def value_text(self, row: Mapping[str, Any]) -> str:
        """The target's value in words, for reports."""
        if self.kind == "property":
            m = row.get(f"m_{self.name}")
            return (f"{self.name}: {row.get(f'v_{self.name}')}"
                    + ("" if m is None else f", margin {m:.4g}"))
        if self.name == "final_distance":
            if row.get("outcome") == "docked":
                return f"docked {row.get('final_distance'):.4g} m from the dock centre"
            ca = row.get("closest_approach")
            return (f"{row.get('outcome')}" +
                    ("" if ca is None else f", closest approach {ca:.4g} m"))
        v = row.get("min_dist_rov")
        return "no distance" if v is None else f"{v:.4g} m from the ROV before the final approach"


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
        return Target(name, "property", Status(expected), dock, safe)
    if name in METRIC_TARGETS:
        return Target(name, "metric", dock_radius=dock, safety_radius=safe)
    choices = [*props, *METRIC_TARGETS]
    raise InputError(f"unknown falsification target `{name}`", file=automaton.source,
                     hint=did_you_mean(name, choices) or "one of " + ", ".join(choices))


def _rng_kwargs(seed: int) -> dict:
    params = inspect.signature(differential_evolution).parameters
    return {"rng": seed} if "rng" in params else {"seed": seed}


@dataclass
class SearchResult:
    """The outcome of :func:`search`."""

    generations: int
    new_runs: int
    population: int
    best_unit: np.ndarray | None
    best_score: float | None


def search(evaluate: Callable[[Sequence[np.ndarray], int], tuple[list[float], int]],
           seeds: np.ndarray, dims: int, budget: int, seed: int) -> SearchResult:
    """Differential evolution over [0, 1]^dims.

    ``evaluate(points, limit)`` returns the scores of a batch of unit points, running at most
    ``limit`` new simulations (points beyond it score :data:`BAD`), and how many it ran; the
    search stops once ``budget`` new runs were spent.  ``seeds`` (rows in the unit cube, at
    least 5) are the first population.
    """
    spent = {"runs": 0, "generations": 0}

    def batch(func, population):
        pts = [np.asarray(p, dtype=float) for p in population]
        scores, new = evaluate(pts, max(0, budget - spent["runs"]))
        spent["runs"] += new
        return scores

    def single(u):                          # scipy only calls this outside `workers`
        return batch(None, [u])[0]

    def stop(*args, **kwargs):
        spent["generations"] += 1
        return spent["runs"] >= budget

    if dims == 0 or budget <= 0:
        return SearchResult(0, 0, 0, None, None)
    pop = int(seeds.shape[0])
    result = differential_evolution(
        single, [(0.0, 1.0)] * dims, init=seeds, maxiter=max(1, math.ceil(budget / pop) + 1),
        tol=0.0, atol=0.0, polish=False, updating="deferred", workers=batch, callback=stop,
        **_rng_kwargs(seed))
    return SearchResult(spent["generations"], spent["runs"], pop,
                        np.asarray(result.x, dtype=float), float(result.fun))


def population_size(budget: int, dims: int) -> int:
    """The population: about budget / 10 individuals (about 10 generations), 5 to 15.

    ``dims`` is accepted for the conventional rule of thumb but the budget decides: a
    campaign's budget is small next to DE's usual 15 x dims individuals.
    """
    return int(min(15, max(5, budget // 10)))
