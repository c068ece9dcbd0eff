"""Tube API: membership input checks, summary, serialization, cache."""

from __future__ import annotations

import json

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.tube import Tube


def test_inside_returns_bool_and_float(docking_tube):
    ok, margin = docking_tube.inside([-1.0, 0.1, 0.0, 0.0], -5.0)
    assert ok is True and isinstance(margin, float) and margin > 0
    ok, margin = docking_tube.inside([-1.0, 1.5, 0.0, 0.0])
    assert ok is False and margin < 0
    assert docking_tube.inside([-1.0, 0.1, 0.0, 0.0]) == docking_tube.inside(
        [-1.0, 0.1, 0.0, 0.0], -docking_tube.horizon)


@pytest.mark.parametrize("state, t", [
    ([0.0, 0.0, 0.0], -1.0), ([0.0, float("nan"), 0.0, 0.0], -1.0), ("abc", -1.0),
    ([0.0, 0.0, 0.0, 0.0], 0.5), ([0.0, 0.0, 0.0, 0.0], float("inf")),
])
def test_inside_rejects_bad_input(docking_tube, state, t):
    with pytest.raises(InputError):
        docking_tube.inside(state, t)


def test_inside_many_matches_inside(docking_tube):
    rng = np.random.default_rng(0)
    S = np.column_stack([rng.uniform(-3, 0.3, 50), rng.uniform(-0.8, 0.8, 50),
                         rng.uniform(-0.3, 0.3, 50), rng.uniform(-0.05, 0.05, 50)])
    T = rng.uniform(-5, 0, 50)
    ins, mar = docking_tube.inside_many(S, T)
    for s, t, a, b in zip(S, T, ins, mar):
        assert docking_tube.inside(s, t) == (bool(a), pytest.approx(float(b)))


def test_between_nodes_is_never_better_than_the_node_below(docking_tube):
    """A query between stored node times uses only budgets <= the time left (conservative)."""
    rng = np.random.default_rng(1)
    S = np.column_stack([rng.uniform(-3, 0.3, 300), rng.uniform(-0.8, 0.8, 300),
                         np.zeros(300), np.zeros(300)])
    a, _ = docking_tube.inside_many(S, -2.05)
    b, _ = docking_tube.inside_many(S, -2.0)
    assert np.array_equal(a, b)


def test_summary_has_what_the_cli_prints(docking_tube):
    s = docking_tube.summary()
    json.dumps(s)   # plain JSON
    assert s["times"] == [-5.0, -4.0, -3.0, -2.0, -1.0, 0.0]
    assert set(s["model"]["coefficients"]) == {"a", "c", "b"}
    assert all(sl["area"] > 0 for sl in s["slices"])
    areas = [sl["area"] for sl in s["slices"]]
    assert areas == sorted(areas, reverse=True)          # more time left, larger slice
    assert s["cone_heading"] is not None
    assert 0 < s["conservatism"]["ratio"] <= 1.0


def test_json_roundtrip_gives_the_same_answers(docking_tube, tmp_path):
    path = tmp_path / "tube.json"
    docking_tube.save(path)
    back = Tube.load(path)
    rng = np.random.default_rng(2)
    S = np.column_stack([rng.uniform(-3, 0.3, 200), rng.uniform(-0.8, 0.8, 200),
                         rng.uniform(-0.3, 0.3, 200), np.zeros(200)])
    a = docking_tube.inside_many(S, -4.0)
    b = back.inside_many(S, -4.0)
    assert np.array_equal(a[0], b[0]) and np.allclose(a[1], b[1])
    assert back.summary()["slices"] == docking_tube.summary()["slices"]
    assert back.cone_heading == pytest.approx(docking_tube.cone_heading)
    # the stored slice margins come back bit for bit (a rounded margin could exceed the
    # certified one, and certificate cells from a cached tube would differ from a fresh one's)
    for s0, s1 in zip(docking_tube.slices, back.slices):
        assert np.array_equal(s0.margin, s1.margin)


def test_edited_tube_file_is_rejected(docking_tube):
    d = json.loads(docking_tube.to_json())
    d["spec"]["target"]["radius"] = 5.0          # a bigger target would make more "inside"
    with pytest.raises(InputError, match="digest"):
        Tube.from_json(json.dumps(d))
    with pytest.raises(InputError):
        Tube.from_json("{not json")


def test_cache_is_used_when_writable_and_optional_when_not(tmp_path, monkeypatch):
    spec = load_spec("docking_kinematic")
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path / "cache"))
    t1 = compute_tube(spec, cache=True)
    files = list((tmp_path / "cache").glob("*.json"))
    assert len(files) == 1 and files[0].stem == spec.digest()
    t2 = compute_tube(spec, cache=True)
    assert t2.compute_seconds == pytest.approx(t1.compute_seconds)   # loaded, not recomputed
    # a corrupt cache entry falls back to computing
    files[0].write_text("garbage")
    assert compute_tube(spec, cache=True).inside([-1.0, 0.0, 0.0])[0]
    # an unwritable cache location is not an error
    blocker = tmp_path / "file"
    blocker.write_text("x")
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(blocker / "sub"))
    assert compute_tube(spec, cache=True).inside([-1.0, 0.0, 0.0])[0]


def test_policy_only_for_inside_states(docking_tube):
    assert docking_tube.policy([-1.0, 2.0, 0.0, 0.0]) is None
    pol = docking_tube.policy([-1.0, 0.1, 0.0, 0.0])
    assert pol is not None and abs(pol.control([-1.0, 0.1, 0.0, 0.0], 0.0)) <= \
        docking_tube.model.control_limit


def test_boundary_samples_for_plots(docking_tube, tmp_path):
    b = docking_tube.ocp_boundary()
    assert b.x0.size and np.all(b.upper >= b.lower)
    for sol in b.solutions:
        assert np.all(np.abs(sol.controls) <= docking_tube.model.control_limit + 1e-9)
        assert docking_tube.model.distance(sol.states[-1]) <= docking_tube.model.rho + 1e-6
    c = docking_tube.certified_boundary()
    assert c.x.size and np.all(c.upper >= c.lower)
    from hybridverify.reach.plots import plot_tube
    p = plot_tube(docking_tube, tmp_path / "f.png")
    assert p.stat().st_size > 10000
