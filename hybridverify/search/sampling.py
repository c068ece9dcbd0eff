"""Seeded samplers over the unit cube: Sobol' and Latin hypercube (scipy.stats.qmc), and grids.

The search layer knows no physical input: a sampler gives points of [0, 1)^dims, and the layer
above (a campaign's input space, a problem's envelope) maps them to named inputs.  The same
(method, dimension, count, seed) always gives the same points.  Sobol' points are a
scrambled sequence, so the first N points of a longer campaign are the N points of a shorter
one with the same seed: a campaign can be extended and resumed without repeating runs.
"""

from __future__ import annotations

import inspect
import itertools
import warnings
from collections.abc import Mapping, Sequence

import numpy as np
from scipy.stats import qmc

from hybridverify.errors import InputError, did_you_mean


def _rng_kwargs(cls, seed: int) -> dict:
    """``rng=seed`` on scipy >= 1.15, ``seed=seed`` before (the keyword was renamed)."""
    params = inspect.signature(cls).parameters
    return {"rng": seed} if "rng" in params else {"seed": seed}


def sobol(n: int, dims: int, seed: int) -> np.ndarray:
    """``n`` scrambled Sobol' points in [0, 1)^dims, shape (n, dims)."""
    engine = qmc.Sobol(dims, scramble=True, **_rng_kwargs(qmc.Sobol, seed))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)     # "balance properties ... power of 2"
        return engine.random(n)


def latin_hypercube(n: int, dims: int, seed: int) -> np.ndarray:
    """``n`` Latin hypercube points in [0, 1)^dims, shape (n, dims)."""
    return qmc.LatinHypercube(dims, **_rng_kwargs(qmc.LatinHypercube, seed)).random(n)


def grid(names: Sequence[str], levels: Mapping[str, int]) -> np.ndarray:
    """The full factorial grid: ``levels[name]`` evenly spaced values per dimension, the
    first dimension varying slowest; one level is the midpoint."""
    missing = [n for n in names if n not in levels]
    if missing:
        raise InputError("a grid needs the number of levels of every varied dimension; "
                         f"missing: {', '.join(missing)}",
                         hint="for example --grid " + ",".join(f"{n}=5" for n in names)
                         + " (or --grid 5 for 5 levels of each)")
    for k in levels:
        if k not in names:
            raise InputError(f"grid names `{k}`, which the campaign does not vary",
                             hint=did_you_mean(k, names) or "varied: " + ", ".join(names))
    axes = [np.linspace(0.0, 1.0, levels[n]) if levels[n] > 1 else np.array([0.5])
            for n in names]
    total = int(np.prod([len(a) for a in axes])) if axes else 0
    if total > 1_000_000:
        raise InputError(f"the grid has {total} points, more than 1,000,000",
                         hint="use fewer levels or a sampler")
    return np.array(list(itertools.product(*axes)), dtype=float).reshape(total, len(names))


def sample_unit(method: str, names: Sequence[str], n: int, seed: int,
                levels: Mapping[str, int] | None = None) -> np.ndarray:
    """Points in the unit cube, one row per run, one column per varied dimension."""
    d = len(names)
    if d == 0:
        raise InputError("the campaign varies nothing: every range is a single value",
                         hint="give at least one range [low, high] in the spec")
    if method == "sobol":
        return sobol(n, d, seed)
    if method == "lhs":
        return latin_hypercube(n, d, seed)
    if method == "grid":
        return grid(names, dict(levels or {}))
    raise InputError(f"unknown sampler `{method}`", hint="sobol, lhs or grid")
