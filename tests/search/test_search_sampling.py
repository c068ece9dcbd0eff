"""Samplers over the unit cube: seeded determinism, prefixes, stratification, grids."""

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.search.sampling import grid, latin_hypercube, sample_unit, sobol


def test_sobol_is_seeded_and_extends_by_prefix():
    a = sobol(16, 3, seed=4)
    assert a.shape == (16, 3)                  # n points, dims columns (interface B)
    assert np.array_equal(a, sobol(16, 3, seed=4))
    assert not np.array_equal(a, sobol(16, 3, seed=5))
    # a longer campaign with the same seed starts with the shorter one's points (resumable)
    assert np.array_equal(sobol(32, 3, seed=4)[:16], a)
    assert a.min() >= 0.0 and a.max() < 1.0


def test_latin_hypercube_is_seeded_and_stratified():
    n = 10
    a = latin_hypercube(n, 2, seed=1)
    assert np.array_equal(a, latin_hypercube(n, 2, seed=1))
    for j in range(2):      # exactly one point in each of the n strata of every dimension
        assert sorted(np.floor(a[:, j] * n).astype(int)) == list(range(n))


def test_grid_levels_order_and_midpoint():
    g = grid(["x", "y"], {"x": 3, "y": 1})
    assert g.tolist() == [[0.0, 0.5], [0.5, 0.5], [1.0, 0.5]]
    with pytest.raises(InputError, match="missing: y"):
        grid(["x", "y"], {"x": 3})
    with pytest.raises(InputError, match="did you mean `x`"):
        grid(["x"], {"x": 2, "xx": 2})


def test_nothing_varied_is_an_input_error():
    with pytest.raises(InputError, match="varies nothing"):
        sample_unit("sobol", [], 4, 0)
