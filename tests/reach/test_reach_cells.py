"""The cell evaluation of membership.py: a margin for every state of an axis-aligned cell.

``Certifier.evaluate_cells`` bounds the certified margin of all states of [x0, x1] x [y0, y1]
at fixed psi and r (membership.py, ``cell_node_scores``).  It must never exceed the point
margin of any state in the cell, under the continuous and the held law, at every budget.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.reach.reach_spec import HoldSpec
from hybridverify.reach.tube import Tube


def _cells(tube: Tube, psi: float, r: float, w: float):
    """Cells of width w around the stored grid's nodes."""
    sl = tube.slices[0] if tube.slices else None
    xs = np.linspace(-3.5, 0.5, 17) if sl is None else sl.xs[::2]
    ys = np.linspace(-1.5, 1.5, 13) if sl is None else sl.ys[::2]
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    X, Y = X.ravel(), Y.ravel()
    return np.stack([X, X + w, Y, Y + w, np.full(X.size, psi), np.full(X.size, r)], axis=1)


def _check(tube: Tube, cells: np.ndarray, tau: float, samples: int = 6):
    semantics = tube.semantics
    margin, cand = tube.certifier.evaluate_cells(cells, np.full(len(cells), tau), semantics)
    inside = margin > 0
    assert inside.sum() >= 10          # the test has teeth: cells are certified
    rng = np.random.default_rng(7)
    n_state = 4 if tube.strategy.order == 3 else 3
    for k in range(samples):
        u = rng.random((len(cells), 2)) if k >= 4 else np.array(
            [[0, 0], [1, 0], [0, 1], [1, 1]][k], dtype=float)[None].repeat(len(cells), 0)
        pts = [cells[:, 0] + u[:, 0] * (cells[:, 1] - cells[:, 0]),
               cells[:, 2] + u[:, 1] * (cells[:, 3] - cells[:, 2]), cells[:, 4]]
        if n_state == 4:
            pts.append(cells[:, 5])
        _, pm = tube.certifier.evaluate(np.stack(pts, axis=1), np.full(len(cells), tau),
                                        semantics)
        assert np.all(margin[inside] <= pm[inside]), float(np.max(margin - pm))
    return margin, cand


@pytest.mark.parametrize("tau", [5.0, 2.0, 0.0])
def test_cell_margin_is_below_every_sampled_point_margin(docking_tube, tau):
    _check(docking_tube, _cells(docking_tube, 0.0, 0.0, 0.1), tau)


def test_cell_margin_at_a_heading_and_yaw_rate(docking_tube):
    _check(docking_tube, _cells(docking_tube, 0.15, -0.05, 0.08), 4.0)


def test_held_law_cells(docking_tube):
    spec = dataclasses.replace(docking_tube.spec, hold=HoldSpec(0.05, math.radians(1.5)))
    held = Tube(spec)
    margin, _ = _check(held, _cells(held, 0.0, 0.0, 0.1), 5.0)
    plain, _ = docking_tube.certifier.evaluate_cells(_cells(held, 0.0, 0.0, 0.1),
                                                     np.full(len(margin), 5.0), "by")
    assert np.all(margin <= plain + 1e-12)      # the hold only adds a term and a check


def test_kinematic_cells(kinematic_tube):
    _check(kinematic_tube, _cells(kinematic_tube, 0.0, 0.0, 0.1), 5.0)


def test_a_point_cell_is_the_point(docking_tube):
    cells = _cells(docking_tube, 0.1, 0.02, 0.0)
    margin, _ = docking_tube.certifier.evaluate_cells(cells, np.full(len(cells), 3.0), "by")
    _, pm = docking_tube.certifier.evaluate(cells[:, [0, 2, 4, 5]], np.full(len(cells), 3.0),
                                            "by")
    assert np.all(margin <= pm) and np.allclose(margin, pm, rtol=0, atol=1e-12)


def test_cells_are_rows_of_six_with_ordered_ends(docking_tube):
    with pytest.raises(ValueError, match="rows"):
        docking_tube.certifier.evaluate_cells(np.zeros((2, 4)), np.zeros(2), "by")
    with pytest.raises(ValueError, match="x0 <= x1"):
        docking_tube.certifier.evaluate_cells(np.array([[0.0, -1.0, 0, 0, 0, 0]]),
                                              np.zeros(1), "by")
