"""Falsification over the unit cube: property scores of a row, differential evolution."""

import numpy as np

from hybridverify.search.falsify import BAD, VACUOUS, PropertyTarget, minimise, \
    population_size
from hybridverify.verdicts import Status


def test_property_scores_sign_unknown_vacuous_and_failed_runs():
    t = PropertyTarget("safe")
    assert t.score({"v_safe": "holds", "m_safe": 0.3}) == 0.3
    assert t.score({"v_safe": "violated", "m_safe": -0.2}) == -0.2
    assert t.score({"v_safe": "unknown", "m_safe": None}) == 0.0
    assert t.score({"v_safe": "holds", "m_safe": None}) == VACUOUS
    assert t.score({"outcome": "timeout", "v_safe": "holds", "m_safe": 1.0}) == BAD
    assert t.violated({"v_safe": "violated"}) and not t.violated({"v_safe": "unknown"})
    assert not t.violated({"outcome": "crashed", "v_safe": "violated"})
    fails = PropertyTarget("bumps", Status.VIOLATED)    # expected to fail: worst where it holds
    assert fails.score({"v_bumps": "holds", "m_bumps": 0.4}) == -0.4
    assert fails.violated({"v_bumps": "holds"})
    assert t.value_text({"v_safe": "holds", "m_safe": 0.25}) == "safe: holds, margin 0.25"


def test_minimise_spends_its_budget_and_finds_a_lower_point():
    seen = []

    def evaluate(points, limit):
        run = points[:limit]                  # beyond the limit: not run, scores BAD
        seen.extend(run)
        scores = [float(np.sum((p - 0.8) ** 2)) for p in run]
        return scores + [BAD] * (len(points) - len(run)), len(run)

    seeds = np.full((population_size(40, 2), 2), 0.1) + np.linspace(0, 0.1, 5)[:, None]
    res = minimise(evaluate, seeds, 2, budget=40, seed=3)
    assert res.new_runs == len(seen) <= 40 and res.population == 5
    assert res.best_score < min(np.sum((s - 0.8) ** 2) for s in seeds)
    assert np.all((res.best_unit >= 0.0) & (res.best_unit <= 1.0))
