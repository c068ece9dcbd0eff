"""Envelope runs take the tube of their current's grid cell, and that tube covers their current."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.check.run import load_problem, with_overrides
from hybridverify.check.tubes import (current_cell, grid_spec_for_case,
                                      spec_for_case, tube_for_case)


@pytest.fixture(scope="module")
def problem5():
    return load_problem("problem5")


def test_the_cell_of_a_current_contains_it():
    rng = np.random.default_rng(0)
    h = (0.1, 0.1)
    for c in rng.uniform(-0.9, 0.9, (500, 2)):
        cell = current_cell(tuple(c), h)
        assert cell.contains(tuple(c))
        assert all(abs(v / 0.2 - round(v / 0.2)) < 1e-9 for v in cell.centre)  # a grid point
    assert current_cell((0.0, 0.0), h).centre == (0.0, 0.0)
    with pytest.raises(ValueError):
        current_cell((0.1, 0.0), (0.0, 0.1))


def test_the_grid_tube_covers_the_runs_adversarial_box(problem5):
    rng = np.random.default_rng(1)
    base = problem5.cases[1]
    b = np.array(spec_for_case(problem5, base).current.bound)
    for speed, angle in zip(rng.uniform(0, 0.81, 40), rng.uniform(-np.pi, np.pi, 40)):
        c = (float(speed * np.cos(angle)), float(speed * np.sin(angle)), 0.0)
        run = with_overrides(base, {"current": list(c)}, None)
        spec, cell = grid_spec_for_case(problem5, run)
        own = np.array(spec_for_case(problem5, run).current.nominal)
        assert cell.contains(tuple(own))
        c0 = np.array(spec.current.nominal)
        B = np.array(spec.current.bound)
        # the run's adversarial set own +- b lies inside the grid tube's c0 +- B
        assert np.all(own - b >= c0 - B - 1e-12) and np.all(own + b <= c0 + B + 1e-12)
        assert spec.model.rov_surge == spec_for_case(problem5, run).model.rov_surge


def test_runs_in_one_cell_share_a_grid_spec(problem5):
    base = problem5.cases[1]
    a = with_overrides(base, {"current": [0.35, -0.02, 0.0]}, None)
    b = with_overrides(base, {"current": [0.44, 0.09, 0.0]}, None)
    assert grid_spec_for_case(problem5, a)[0].digest() == grid_spec_for_case(problem5, b)[0].digest()


def test_every_run_gets_its_own_tube_unless_the_grid_is_asked(problem5):
    # one rule for simulate, check's cases and envelope runs: a replay gives the run it replays
    base = problem5.cases[1]
    run = with_overrides(base, {"current": [0.31, -0.02, 0.0]}, None)
    tube = tube_for_case(problem5, run, cache=False)
    assert tube is not None and tube.spec.digest() == spec_for_case(problem5, run).digest()
    assert tube_for_case(problem5, run, cache=False) is tube       # computed once
    gridded = tube_for_case(problem5, run, cache=False, grid=True)
    assert gridded.spec.digest() == grid_spec_for_case(problem5, run)[0].digest()
    assert gridded.spec.digest() != tube.spec.digest()
