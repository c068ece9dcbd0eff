"""The 4-state grid cross-check (issue 14 item 2): the semi-Lagrangian DP of the game
(5.5)-(5.10) on coarse grids, its halving error, and the tube against it (docs/reach.md,
"4-state grid cross-check")."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.dp import (DOCKING_GRID4, GridSpec, compare, halving_error,
                                   solve_grid_dp, solve_grid_game)
from hybridverify.reach.dynamics import DockingModel

# a small domain around the dock for the halving pairs (x, y, psi, r), laid out as
# DOCKING_GRID4 (one x cell per step of the straight closing motion); halved: 21x21x41x9
SMALL = GridSpec(x=(-2.8, 0.7, 11), y=(-1.6, 1.6, 11), psi=(-1.0, 1.0, 21),
                 r=(-0.16, 0.16, 5), step=0.5, controls=3, substeps=20, single=True,
                 exit_value="target")
SMALL_BOX = np.array([[-2.2, 0.5], [-1.2, 1.2], [-0.7, 0.7], [-0.1, 0.1]])


def _model(bound=(0.1, 0.1)) -> DockingModel:
    return DockingModel.from_spec(load_spec("docking").with_overrides(current_bound=bound))


def _samples(box: np.ndarray, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return box[:, 0] + rng.random((count, box.shape[0])) * (box[:, 1] - box[:, 0])


@pytest.fixture(scope="module")
def coarse():
    """Both semantics on the benchmark's coarse grid, +/-0.1 m/s box, 3 s."""
    return solve_grid_game(_model(), 3.0, DOCKING_GRID4, ("by", "at"), times=(1.0, 2.0))


@pytest.fixture(scope="module")
def box_tube():
    return compute_tube(load_spec("docking"), cache=True)


@pytest.fixture(scope="module")
def halving_pair():
    """SMALL and SMALL halved, +/-0.1 m/s box, 2 s, both semantics."""
    m = _model()
    return (solve_grid_game(m, 2.0, SMALL, ("by", "at"), times=(1.0,)),
            solve_grid_game(m, 2.0, SMALL.halved(), ("by", "at"), times=(1.0,)))


def test_by_value_is_non_increasing_in_the_time_left(coarse):
    by = coarse["by"]
    v1, v2, v3 = by.values(1.0), by.values(2.0), by.values(3.0)
    assert np.all(v2 <= v1 + 1e-6) and np.all(v3 <= v2 + 1e-6)
    assert np.any(v3 < v1 - 0.1)          # the set grows, it does not only stay
    # the fixed-time value is not monotone: a state in the target flies through it
    at = coarse["at"]
    assert at.value_at([[0.0, 0.0, 0.0, 0.0]], 1.0)[0] > by.value_at([[0.0, 0.0, 0.0, 0.0]], 1.0)[0]


def test_a_state_in_the_target_has_value_at_most_zero(coarse):
    inside = np.array([[0.0, 0.0, 0.0, 0.0], [-0.2, 0.1, 0.3, 0.05], [0.1, -0.2, -0.5, 0.0]])
    for tau in (1.0, 2.0, 3.0):
        assert np.all(coarse["by"].value_at(inside, tau) <= 0.0)


def test_a_state_far_away_heading_away_is_outside(coarse):
    far = np.array([[-3.5, 2.0, 0.9, 0.1], [-3.0, -2.2, -0.9, -0.1]])
    err = coarse["by"].grid_error                 # the a-priori cell diameter, 0.46 m here
    for sem in ("by", "at"):
        assert np.all(coarse[sem].value_at(far, 3.0) > err)


def test_the_halving_error_is_finite_small_and_bounds_the_error_on_a_smooth_case():
    # no current, 1 s, fixed time, on the dock's axis heading in (psi = r = 0): flying straight
    # is optimal (a turn costs lateral offset and heading), so V = |x + 0.7| - rho exactly; the
    # states are those around the zero level set (x + 0.7 in [-0.9, -0.3]), where V is smooth
    m = _model((0.0, 0.0))
    c = solve_grid_dp(m, 1.0, SMALL, "at")
    f = solve_grid_dp(m, 1.0, SMALL.halved(), "at")
    x = np.linspace(-1.6, -1.0, 13)
    S = np.column_stack([x, np.zeros((x.size, 3))])
    exact = np.abs(x + 0.7) - m.rho
    err = halving_error(c, f, S)
    assert np.all(np.isfinite(err)) and err.max() < 0.1
    assert np.all(np.abs(f.value_at(S) - exact) <= err + 1e-6)
    assert np.any(err > 0.01)                     # the two grids do differ
    with pytest.raises(ValueError, match="halved"):
        halving_error(f, c, S[:3])


def test_no_certified_state_is_outside_the_grid_solution_beyond_its_error(box_tube, halving_pair):
    coarse, fine = halving_pair
    S = _samples(SMALL_BOX, 4000, 2)
    checked = 0
    for sem in ("by", "at"):
        for tau in (1.0, 2.0):
            ins, _ = box_tube.inside_many(S, -tau, semantics=sem)
            err = halving_error(coarse[sem], fine[sem], S, tau)
            cc = compare(ins, fine[sem].value_at(S, tau), err)
            checked += cc.tube_inside
            assert cc.violations.size == 0, (sem, tau, S[cc.violations[:3]])
            if sem == "by":       # (the fixed-time set under the box is within this grid's error)
                assert cc.covered > 0
    assert checked > 300


def test_the_comparison_finds_a_tube_that_claims_too_much(halving_pair):
    # the tube computed without the current, held against the DP with the +/-0.1 m/s box:
    # some of its inside states cannot be held by any control against the real current
    coarse, fine = halving_pair
    weak = compute_tube(load_spec("docking").with_overrides(current_bound=(0.0, 0.0)),
                        cache=True)
    S = _samples(SMALL_BOX, 4000, 3)
    ins, _ = weak.inside_many(S, -2.0, semantics="at")
    err = halving_error(coarse["at"], fine["at"], S, 2.0)
    cc = compare(ins, fine["at"].value_at(S, 2.0), err)
    assert cc.violations.size > 0


def test_the_grid_of_the_model_must_match():
    with pytest.raises(ValueError, match="r axis"):
        solve_grid_dp(_model(), 0.5, dataclasses.replace(SMALL, r=None))
    with pytest.raises(ValueError, match="box"):
        solve_grid_dp(dataclasses.replace(_model(), ball=True), 0.5, SMALL)
