"""The library of certified cells (library.py, funnels.py; docs/reach.md, "A library of
certified cells"): cells called inside are inside pointwise, a forged cache file is not used,
the adversarial search finds no counterexample from library-inside states, and the [library]
table is opt-in and validated."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach import cache as reach_cache
from hybridverify.reach import library as L
from hybridverify.reach.reach_spec import HoldSpec, LibrarySpec, load_spec, parse_spec
from hybridverify.reach.tube import Tube
from hybridverify.reach.validate import adversarial_search

#: A small library (256 cells, 6 candidates) around the approach axis.
SMALL = LibrarySpec(x=(-2.4, -0.4), y=(-0.4, 0.4), psi=(-0.2, 0.2), r=(-0.02, 0.02),
                    cells=(10, 4, 4, 2), pole_scales=(0.6, 1.0), transfer_times=(3.0, 5.0))


@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="module")
def small_tube() -> Tube:
    spec = dataclasses.replace(load_spec("docking"), library=SMALL)
    tube = Tube(spec)
    fam, grid, taus = L.family_for(tube), L.grid_for(spec), L.budgets_for(spec)
    tube._library = L.build_library(fam, grid, taus, SMALL.proposals)
    return tube


def _states_in(cells: np.ndarray, rng, count: int) -> np.ndarray:
    u = rng.random((cells.shape[0], count, 4))
    lo, hi = cells[:, 0::2][:, None], cells[:, 1::2][:, None]
    return lo + u * (hi - lo)


@pytest.mark.parametrize("semantics", ["by", "at"])
def test_certified_cells_are_inside_pointwise(small_tube, semantics):
    lib = small_tube.library
    fam = lib.family
    cells = lib.grid.cells()
    sem = L.SEMANTICS_ORDER.index(semantics)
    rng = np.random.default_rng(3)
    checked = 0
    for k, tau in enumerate(lib.taus):
        idx = np.nonzero(lib.margin[k, sem] > 0)[0]
        for g in np.unique(lib.candidate[k, sem, idx]):
            rows = idx[lib.candidate[k, sem, idx] == g]
            pts = _states_in(cells[rows], rng, 6)
            flat = pts.reshape(-1, 4)
            pm = fam.select(fam.candidate_point_scores(flat, int(g)), np.full(len(flat), tau),
                            semantics).reshape(pts.shape[:2])
            cm = lib.margin[k, sem, rows][:, None]
            assert np.all(pm >= cm), float(np.max(cm - pm))
            checked += pts.shape[0] * pts.shape[1]
    if semantics == "by":
        assert checked >= 200            # the test has teeth: cells are certified


def test_library_inside_is_a_superset_and_lookup_agrees(small_tube):
    plain = Tube(dataclasses.replace(small_tube.spec, library=None))
    rng = np.random.default_rng(4)
    S = np.column_stack([rng.uniform(-2.4, -0.4, 400), rng.uniform(-0.4, 0.4, 400),
                         rng.uniform(-0.2, 0.2, 400), rng.uniform(-0.02, 0.02, 400)])
    for t in (-5.0, -3.0, -2.5):
        a, _ = plain.inside_many(S, t)
        b, mb = small_tube.inside_many(S, t)
        assert not np.any(a & ~b)                     # never smaller than today's tube
        lm, lc = small_tube.library.lookup(S, -t, "by")
        hit = lc >= 0
        assert hit.sum() >= 10
        assert np.all(b[hit]) and np.allclose(mb[hit], lm[hit])
        one = [small_tube.inside(S[i], t) for i in range(5)]
        assert [o[0] for o in one] == list(b[:5])


def test_cell_margin_below_point_margin_under_the_hold():
    spec = dataclasses.replace(load_spec("docking"), hold=HoldSpec(0.05, math.radians(1.5)),
                               library=SMALL)
    tube = Tube(spec)
    fam = L.family_for(tube)
    rng = np.random.default_rng(5)
    x0 = rng.uniform(-2.0, -0.5, 120)
    y0 = rng.uniform(-0.3, 0.2, 120)
    p0 = rng.uniform(-0.15, 0.1, 120)
    r0 = rng.uniform(-0.02, 0.01, 120)
    cells = np.stack([x0, x0 + 0.1, y0, y0 + 0.05, p0, p0 + 0.03, r0, r0 + 0.01], 1)
    certified = 0
    for g in range(fam.size):
        cm = fam.select(fam.cell_scores(cells, g), np.full(120, 5.0), "by")
        certified += int((cm > 0).sum())
        pts = _states_in(cells, rng, 4)
        pm = fam.select(fam.candidate_point_scores(pts.reshape(-1, 4), g),
                        np.full(480, 5.0), "by").reshape(120, 4)
        assert np.all(pm >= cm[:, None])
    assert certified >= 20               # the test has teeth


def test_cache_round_trip_and_forged_files_are_rebuilt(own_cache):
    spec = dataclasses.replace(load_spec("docking"), library=SMALL)
    tube = Tube(spec)
    lib = L.library_for(tube)
    digest = L.library_digest(spec)
    doc = reach_cache.load(digest)
    assert doc is not None and doc["spec_digest"] == spec.digest() and doc["pairs"] > 0
    again = L.library_for(Tube(spec))
    assert np.array_equal(again.margin, lib.margin)
    # a raised margin (hashes are no defence: every pair is certified again on load)
    P, T = doc["pairs"], len(doc["taus"])
    forged = dict(doc)
    pm = L._decode(doc["pair_margin"], "<f8", (P, T, 2))
    pm[0] = np.where(np.isfinite(pm[0]), pm[0] + 0.05, pm[0])
    forged["pair_margin"] = L._encode(pm)
    fam, grid, taus = L.family_for(tube), L.grid_for(spec), L.budgets_for(spec)
    assert L.library_from_dict(forged, fam, grid, taus, SMALL.proposals) is None
    reach_cache.store(digest, forged)
    rebuilt = L.library_for(Tube(spec))
    assert np.array_equal(rebuilt.margin, lib.margin)
    assert L.library_from_dict(reach_cache.load(digest), fam, grid, taus, SMALL.proposals) is not None
    # a document of another digest is never returned for this one
    other = dict(doc, digest="0" * 64)
    (own_cache / f"{digest}.json").write_text(__import__("json").dumps(other))
    assert reach_cache.load(digest) is None
    # a pair naming a cell that is not certified is caught as well
    cells = L._decode(doc["pair_cells"], "<i8", (P,))
    bad = np.setdiff1d(np.arange(grid.size), cells)[:1]
    cells[0] = bad[0]
    forged2 = dict(doc, pair_cells=L._encode(cells))
    assert L.library_from_dict(forged2, fam, grid, taus, SMALL.proposals) is None


def test_adversarial_search_from_library_inside_states(small_tube):
    lib = small_tube.library
    rng = np.random.default_rng(6)
    S = np.column_stack([rng.uniform(-2.4, -0.4, 600), rng.uniform(-0.4, 0.4, 600),
                         rng.uniform(-0.2, 0.2, 600), rng.uniform(-0.02, 0.02, 600)])
    ins, mar, cand = small_tube._evaluate(S, np.full(len(S), 5.0), "by")
    idx = np.nonzero(ins & (cand >= 0))[0]
    assert idx.size >= 6
    hardest = idx[np.argsort(mar[idx])][:6]
    pol = small_tube.policy(S[hardest[0]], -5.0)
    assert pol is not None and pol.strategy is lib.family.strategies[
        lib.family.candidates[cand[hardest[0]]].pole_set]
    rep = adversarial_search(small_tube, S[hardest], -5.0, random_histories=16)
    assert len(rep.results) == 6
    assert rep.counterexamples == 0, rep.worst_distance


def test_library_table_is_opt_in_and_validated():
    plain = load_spec("docking")
    assert plain.library is None and Tube(plain).library is None
    with_lib = dataclasses.replace(plain, library=SMALL)
    assert with_lib.digest() != plain.digest()
    assert "library" not in plain.to_dict() and "library" in with_lib.to_dict()
    assert type(plain).from_dict(with_lib.to_dict()).digest() == with_lib.digest()
    base = {"model": {"dynamics": "lauv-yaw", "surge": 1.0, "rov_surge": 0.3},
            "current": {"nominal": [0.0, 0.0], "bound": [0.1, 0.1]}}
    spec = parse_spec({**base, "library": {"cells": [4, 4, 4, 2], "psi": [-0.3, 0.3]}},
                      file="t.toml")
    assert spec.library.cells == (4, 4, 4, 2)
    for bad, word in [({"psi": [-1.4, 1.4]}, "heading limit"), ({"x": [0.5, -0.5]}, "inverted"),
                      ({"cels": [4, 4, 4, 2]}, "cells"), ({"pole_scales": [-1.0]}, "pole"),
                      ({"cells": [500, 500, 4, 2]}, "cells")]:
        with pytest.raises(InputError, match=word):
            parse_spec({**base, "library": bad}, file="t.toml")


def test_tube_file_round_trip_keeps_the_library_table(small_tube, own_cache):
    from hybridverify.reach.tube import Tube as T
    tube = T(small_tube.spec)
    tube._library = small_tube.library
    back = T.from_dict(tube.to_dict())
    assert back.spec.library == SMALL and back.spec.digest() == small_tube.spec.digest()
    summary = tube.summary()
    assert summary["library"]["cells"] == 10 * 4 * 4 * 2
    assert summary["library"]["certified_cells"] == small_tube.library.certified_cells > 0
    assert len(summary["library"]["candidates"]) == 6


def test_decide_inside_is_the_decision_of_inside_with_a_library(small_tube):
    """A supervised run asks ``decide_inside``; with a [library] it must not skip the cells
    (independent review: it answered outside where ``inside`` certified by a library cell)."""
    rng = np.random.default_rng(1)
    S = np.column_stack([rng.uniform(-2.4, -0.4, 1500), rng.uniform(-0.4, 0.4, 1500),
                         rng.uniform(-0.2, 0.2, 1500), rng.uniform(-0.02, 0.02, 1500)])
    by_lib = small_tube.inside_many(S, -small_tube.horizon)[0]
    plain = small_tube.certifier.evaluate(S, np.full(len(S), small_tube.horizon),
                                          small_tube.semantics)[0]
    assert np.any(by_lib & ~plain)          # states only a library cell certifies exist here
    decided = np.array([small_tube.decide_inside(s)[0] for s in S])
    assert np.array_equal(decided, by_lib)
