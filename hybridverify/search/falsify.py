"""Falsification: minimise a score of a run's row over the unit cube.

:func:`minimise` is scipy's differential evolution over [0, 1]^dims, its first population the
worst samples of a search, its budget a number of new runs (points already run are free).  It
knows a run only through ``evaluate``, which the layer above builds from its input space and
the runner (:func:`hybridverify.search.runner.run_tasks`).

What is minimised is a *target* (:class:`RowTarget`): a score of a results row, lower is worse.
:class:`PropertyTarget` is the target of any temporal property of any automaton: rows carry
``v_<property>`` (the verdict) and ``m_<property>`` (the STL robustness margin) columns, and the
score is the margin, signed so that a property expected to fail is "worst" where it holds; an
``unknown`` verdict scores 0 (undecided is as bad as the boundary) and a vacuous ``holds`` (no
margin) scores :data:`VACUOUS`.  Runs that fail (error, timeout, crash) score :data:`BAD` and are
never chosen as the worst case.  The docking metrics of a campaign (final distance, distance to
the ROV) are targets of the campaign layer (docs/campaign.md).
"""

from __future__ import annotations

import inspect
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from scipy.optimize import differential_evolution

from hybridverify.search.runner import ERROR_OUTCOMES
from hybridverify.verdicts import Status

BAD = 1e12            # the score of a run that produced no metrics
VACUOUS = 1e6         # the score of a property that holds vacuously (no margin)


class RowTarget(Protocol):
    """What a falsification minimises, and when a row is a violation."""

    name: str
    kind: str

    @property
    def description(self) -> str: ...
    def score(self, row: Mapping[str, Any]) -> float: ...
    def violated(self, row: Mapping[str, Any]) -> bool: ...
    def value_text(self, row: Mapping[str, Any]) -> str: ...


@dataclass(frozen=True)
class PropertyTarget:
    """The robustness margin of property ``name``, read from a row's ``v_<name>`` and
    ``m_<name>`` columns; ``expected`` is what the property should do (the case's or the
    property's ``expect``)."""

    name: str
    expected: Status = Status.HOLDS
    kind = "property"

    @property
    def description(self) -> str:
        return f"robustness margin of property `{self.name}`"

    def score(self, row: Mapping[str, Any]) -> float:
        """Lower is worse; :data:`BAD` for a run without metrics."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return BAD
        verdict = row.get(f"v_{self.name}")
        margin = row.get(f"m_{self.name}")
        if verdict == Status.UNKNOWN or verdict in (None, ""):
            return 0.0
        if margin is None:
            holds = verdict == self.expected
            return VACUOUS if holds else -1e-9
        return float(margin) if self.expected is Status.HOLDS else -float(margin)

    def violated(self, row: Mapping[str, Any]) -> bool:
        """Whether the run's verdict is decided and not the expected one."""
        if row.get("outcome") in ERROR_OUTCOMES:
            return False
        v = row.get(f"v_{self.name}")
        return v not in (Status.UNKNOWN, None, "") and v != self.expected

    def value_text(self, row: Mapping[str, Any]) -> str:
        """The verdict and margin in words, for reports."""
        m = row.get(f"m_{self.name}")
        return (f"{self.name}: {row.get(f'v_{self.name}')}"
                + ("" if m is None else f", margin {m:.4g}"))


def property_targets(expected: Mapping[str, Status | str | None]) -> list[PropertyTarget]:
    """One :class:`PropertyTarget` per property name, expecting ``holds`` where unset."""
    return [PropertyTarget(name, Status(e) if e else Status.HOLDS)
            for name, e in expected.items()]


def _rng_kwargs(seed: int) -> dict:
    params = inspect.signature(differential_evolution).parameters
    return {"rng": seed} if "rng" in params else {"seed": seed}


@dataclass
class SearchResult:
    """The outcome of :func:`minimise`."""

    generations: int
    new_runs: int
    population: int
    best_unit: np.ndarray | None
    best_score: float | None


def minimise(evaluate: Callable[[Sequence[np.ndarray], int], tuple[list[float], int]],
             seeds: np.ndarray, dims: int, budget: int, seed: int) -> SearchResult:
    """Differential evolution over [0, 1]^dims.

    ``evaluate(points, limit)`` returns the scores of a batch of unit points, running at most
    ``limit`` new simulations (points beyond it score :data:`BAD`), and how many it ran; the
    search stops once ``budget`` new runs were spent.  ``seeds`` (rows in the unit cube, at
    least 5; see :func:`population_size`) are the first population.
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
    search's budget is small next to DE's usual 15 x dims individuals.
    """
    return int(min(15, max(5, budget // 10)))
