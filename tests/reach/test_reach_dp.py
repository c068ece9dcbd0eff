"""Independent cross-check: grid dynamic programming of the reduced 3-state kinematic game."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach.dp import GridSpec, solve_grid_dp


@pytest.fixture(scope="module")
def dp(kinematic_tube):
    grid = GridSpec(x=(-4.0, 1.0, 41), y=(-1.4, 1.4, 29), psi=(-0.6, 0.6, 13), step=0.1,
                    controls=5)
    return solve_grid_dp(kinematic_tube.model, kinematic_tube.horizon, grid)


def test_target_is_inside_the_grid_solution(dp):
    assert dp.value_at(np.array([[0.0, 0.0, 0.0]]))[0] < 0


def test_certified_states_are_inside_the_grid_solution(kinematic_tube, dp):
    rng = np.random.default_rng(4)
    S = np.column_stack([rng.uniform(-3.5, 0.4, 6000), rng.uniform(-1.2, 1.2, 6000),
                         rng.uniform(-0.5, 0.5, 6000)])
    ins, _ = kinematic_tube.inside_many(S, -5.0)
    assert ins.sum() > 500
    v = dp.value_at(S[ins])
    assert np.all(v <= dp.grid_error), f"max V on certified states {v.max():.3f}"
    # conservatism, measured: the certificate covers a fair share of the grid solution
    dp_in = dp.value_at(S) <= 0
    coverage = (ins & dp_in).sum() / dp_in.sum()
    assert 0.3 < coverage <= 1.0


def test_certified_kinematic_states_reach_the_target(kinematic_tube):
    from hybridverify.reach.validate import simulate
    m = kinematic_tube.model
    rng = np.random.default_rng(5)
    S = np.column_stack([rng.uniform(-3.5, 0.4, 2000), rng.uniform(-1.0, 1.0, 2000),
                         rng.uniform(-0.4, 0.4, 2000)])
    ins, mar = kinematic_tube.inside_many(S, -5.0)
    idx = np.where(ins)[0]
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    hist = corners[np.random.default_rng(6).integers(0, 4, size=(16, 8))]
    hist = np.concatenate([np.repeat(corners[:, None], 8, axis=1), hist])
    for s0 in S[idx[np.argsort(mar[idx])][:6]]:
        _, traj = simulate(kinematic_tube.policy(s0, -5.0), s0, hist, 5.0, dt=0.01)
        assert m.distance(traj).min(axis=1).max() <= m.rho
