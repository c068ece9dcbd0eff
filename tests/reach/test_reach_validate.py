"""Adversarial search: no counterexample from states called inside; it finds real ones."""

from __future__ import annotations

import numpy as np

from hybridverify.reach.strategy import TrackingPolicy
from hybridverify.reach.validate import adversarial_search, simulate


def test_adversarial_search_finds_no_counterexample(docking_tube):
    rng = np.random.default_rng(3)
    S = np.column_stack([rng.uniform(-3.2, 0.2, 2000), rng.uniform(-0.7, 0.7, 2000),
                         rng.uniform(-0.3, 0.3, 2000), rng.uniform(-0.05, 0.05, 2000)])
    ins, mar = docking_tube.inside_many(S, -5.0)
    idx = np.where(ins)[0]
    hardest = S[idx[np.argsort(mar[idx])][:3]]
    rep = adversarial_search(docking_tube, hardest, -5.0, pieces=6, substeps=4,
                             random_histories=16)
    assert len(rep.results) == 3
    assert rep.counterexamples == 0
    assert rep.worst_distance <= rep.rho
    # the hardest states are hard: the worst current brings them close to the boundary
    assert rep.worst_distance > 0.8 * rep.rho


def test_outside_states_are_skipped_and_the_search_can_win(docking_tube):
    far = np.array([[-0.4, 0.9, 0.0, 0.0]])
    assert adversarial_search(docking_tube, far, -5.0, optimize=False).results == ()
    # the same machinery finds that this state misses the target
    pol = TrackingPolicy.plain(docking_tube.strategy)
    bx, by = docking_tube.model.bound
    pieces = np.array([np.tile([bx, by], (5, 1))])
    _, traj = simulate(pol, far[0], pieces, 5.0, dt=0.01)
    assert docking_tube.model.distance(traj).min() > docking_tube.model.rho
