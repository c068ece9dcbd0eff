"""Saturating prefixes (prefix.py; docs/reach.md, "Saturating prefixes"): the validated
enclosure holds sampled exact trajectories (and a broken one is caught), states the prefixed
library certifies are safe in closed loop, cell margins bound point margins, the adversarial
search finds no counterexample, and the new [library] keys are validated."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach import cache as reach_cache
from hybridverify.reach import library as L
from hybridverify.reach.dynamics import DockingModel
from hybridverify.reach.prefix import PrefixedPolicy, PrefixSet, point_boxes
from hybridverify.reach.reach_spec import LibrarySpec, load_spec, parse_spec
from hybridverify.reach.tube import Tube
from hybridverify.reach.validate import adversarial_search, simulate

#: A small prefixed library (480 cells) beside the approach axis, where the chain law alone
#: saturates: full rudder either way for 0.3 .. 1 s, then the plain or a reference law.
SMALL = LibrarySpec(x=(-3.0, -1.0), y=(-1.2, 1.2), psi=(-0.4, 0.4), r=(-0.04, 0.04),
                    cells=(5, 12, 8, 1), pole_scales=(0.25, 0.6), transfer_times=(5.0,),
                    prefix_levels=(1.0, -1.0), prefix_durations=(0.3, 0.6, 1.0))


@pytest.fixture
def own_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    return tmp_path


def _build(spec) -> Tube:
    tube = Tube(spec)
    fam, grid, taus = L.family_for(tube), L.grid_for(spec), L.budgets_for(spec)
    tube._library = L.build_library(fam, grid, taus, spec.library.proposals,
                                    L.prefixes_for(tube), spec.library.prefix_proposals)
    return tube


@pytest.fixture(scope="module")
def small_tube() -> Tube:
    return _build(dataclasses.replace(load_spec("docking"), library=SMALL))


def _fly_prefix(model: DockingModel, starts: np.ndarray, delta: float, duration: float,
                rng, pieces: int = 12, sub: int = 25):
    """Exact-ish trajectories (RK4, fine step) of (5.5)-(5.8) under a constant rudder with
    piecewise-constant current and mismatch inputs inside their bounds (bang and uniform)."""
    S = starts.shape[0]
    bx, by = model.bound[0] + model.mismatch[0], model.bound[1] + model.mismatch[1]
    br = model.mismatch[2]
    kind = rng.random((S, 1)) < 0.5
    sgn = lambda shape: rng.choice([-1.0, 1.0], size=shape)      # noqa: E731
    uni = lambda shape: rng.uniform(-1.0, 1.0, shape)            # noqa: E731
    wx = np.where(kind, sgn((S, pieces)), uni((S, pieces))) * bx
    wy = np.where(kind, sgn((S, pieces)), uni((S, pieces))) * by
    wr = np.where(kind, sgn((S, pieces)), uni((S, pieces))) * br
    x = starts.copy()
    dt = duration / (pieces * sub)
    psi_max = np.abs(x[:, 2]).copy()
    x_max = x[:, 0].copy()
    for k in range(pieces):
        def f(z):
            return np.column_stack([
                model.U * np.cos(z[:, 2]) + model.nominal[0] - model.u_rov + wx[:, k],
                model.U * np.sin(z[:, 2]) + model.nominal[1] + wy[:, k], z[:, 3],
                model.a * z[:, 3] + model.c * np.abs(z[:, 3]) * z[:, 3] + model.b * delta
                + wr[:, k]])
        for _ in range(sub):
            k1 = f(x)
            k2 = f(x + 0.5 * dt * k1)
            k3 = f(x + 0.5 * dt * k2)
            k4 = f(x + dt * k3)
            x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
            psi_max = np.maximum(psi_max, np.abs(x[:, 2]))
            x_max = np.maximum(x_max, x[:, 0])
    return x, psi_max, x_max


def _fly_extreme(model: DockingModel, start: np.ndarray, delta: float, duration: float,
                 sign: float, steps: int = 2000) -> np.ndarray:
    """One trajectory with the yaw residual and the lateral input constant at sign x bound."""
    x = start.copy()
    dt = duration / steps
    wy = sign * (model.bound[1] + model.mismatch[1])
    wr = sign * model.mismatch[2]

    def f(z):
        return np.column_stack([
            model.U * np.cos(z[:, 2]) + model.nominal[0] - model.u_rov,
            model.U * np.sin(z[:, 2]) + model.nominal[1] + wy, z[:, 3],
            model.a * z[:, 3] + model.c * np.abs(z[:, 3]) * z[:, 3] + model.b * delta + wr])
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def _in_box(x: np.ndarray, box: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    return np.all((x >= box[:, 0::2] - tol) & (x <= box[:, 1::2] + tol), axis=1)


@pytest.mark.parametrize("name", ["docking_6dof", "docking"])
def test_prefix_enclosure_holds_sampled_trajectories(name):
    model = DockingModel.from_spec(load_spec(name))
    pre = PrefixSet.build(model, (1.0, -0.5), (0.4, 1.5), 0.1, math.radians(75.0))
    rng = np.random.default_rng(21)
    box = np.array([-3.0, -2.8, -0.3, -0.1, -0.25, -0.05, -0.06, 0.08])
    n = 1500
    starts = np.column_stack([rng.uniform(box[2 * a], box[2 * a + 1], n) for a in range(4)])
    starts[:8] = box[0::2]                        # corners of the box too
    starts[8:16] = box[1::2]
    for p in pre.prefixes:
        enc = pre.enclose(box[None], p.delta, p.steps)
        end, psi_max, x_max = _fly_prefix(model, starts, p.delta, p.duration, rng)
        assert _in_box(end, np.repeat(enc.landing, n, axis=0)).all()
        assert psi_max.max() <= enc.psi_abs[0] and x_max.max() <= enc.x_hi[0]
        # and it is tight: the extreme trajectories (the top / bottom corner of (y, psi, r)
        # with the yaw and lateral inputs at +/- their bounds, constant) reach the r and psi
        # bounds within 1e-3 and the y bounds within 1 cm
        for side, sgn in ((1, 1.0), (0, -1.0)):
            corner = box[side::2][None].copy()
            ext = _fly_extreme(model, corner, p.delta, p.duration, sgn)
            assert abs(ext[0, 3] - enc.landing[0, 6 + side]) < 1e-3
            assert abs(ext[0, 2] - enc.landing[0, 4 + side]) < 1e-3
            assert abs(ext[0, 1] - enc.landing[0, 2 + side]) < 1e-2


def test_a_broken_enclosure_is_caught():
    """Drop the mismatch terms from the enclosure's model: the sampled trajectories (flown
    with the mismatch inputs) leave it, so the containment test above can fail."""
    model = DockingModel.from_spec(load_spec("docking_6dof"))
    broken = dataclasses.replace(model, mismatch=(0.0, 0.0, 0.0))
    pre = PrefixSet.build(broken, (1.0,), (1.0,), 0.1, math.radians(75.0))
    rng = np.random.default_rng(22)
    box = np.array([-3.0, -2.9, 0.0, 0.1, -0.1, 0.0, 0.0, 0.02])
    starts = np.column_stack([rng.uniform(box[2 * a], box[2 * a + 1], 800) for a in range(4)])
    p = pre.prefixes[0]
    enc = pre.enclose(box[None], p.delta, p.steps)
    end, _, _ = _fly_prefix(model, starts, p.delta, p.duration, rng)
    assert not _in_box(end, np.repeat(enc.landing, len(end), axis=0)).all()


def test_prefixed_cell_margin_below_point_margin(small_tube):
    lib = small_tube.library
    fam, pre = lib.family, lib.prefixes
    rng = np.random.default_rng(5)
    x0 = rng.uniform(-3.0, -1.5, 150)
    y0 = rng.uniform(-1.0, 1.0, 150)
    p0 = rng.uniform(-0.35, 0.3, 150)
    r0 = rng.uniform(-0.04, 0.03, 150)
    cells = np.stack([x0, x0 + 0.1, y0, y0 + 0.08, p0, p0 + 0.05, r0, r0 + 0.01], 1)
    certified = 0
    G = fam.size
    for c in range(G, lib.total_candidates, 3):
        p, g = divmod(c - G, G)
        for tau, sem in ((5.0, "by"), (4.0, "at")):
            cm = pre.margins(fam, cells, p, g, np.full(150, tau), sem)
            certified += int((cm > 0).sum())
            pts = cells[:, 0::2][:, None] + rng.random((150, 4, 4)) * (
                cells[:, 1::2] - cells[:, 0::2])[:, None]
            pm = lib.point_margins(pts.reshape(-1, 4), c, np.full(600, tau), sem)
            assert np.all(pm.reshape(150, 4) >= cm[:, None])
    assert certified >= 20                # the test has teeth


def _certified_prefixed(tube, n: int, seed: int, tau: float = 5.0):
    rng = np.random.default_rng(seed)
    S = np.column_stack([rng.uniform(-3.0, -1.0, n), rng.uniform(-1.2, 1.2, n),
                         rng.uniform(-0.4, 0.4, n), rng.uniform(-0.04, 0.04, n)])
    ins, mar, cand = tube._evaluate(S, np.full(n, tau), tube.semantics)
    G = tube.library.family.size
    idx = np.nonzero(ins & (cand >= G))[0]
    return S, mar, cand, idx


def test_prefixed_library_inside_is_safe_in_closed_loop(small_tube):
    """From states certified only through a prefixed candidate: prefix then law against bang,
    corner and random histories never misses (by) nor exceeds the heading limit."""
    S, mar, cand, idx = _certified_prefixed(small_tube, 3000, 7)
    assert idx.size >= 30
    plain = Tube(dataclasses.replace(small_tube.spec, library=None))
    assert not plain.inside_many(S[idx], -5.0)[0].all()    # the prefixes add states
    m = small_tube.model
    rng = np.random.default_rng(8)
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    limit = math.radians(small_tube.spec.options.heading_limit_deg)
    pick = np.concatenate([idx[np.argsort(mar[idx])][:15], rng.choice(idx, 15, replace=False)])
    for i in pick:
        pol = small_tube.policy(S[i], -5.0)
        assert isinstance(pol, PrefixedPolicy)
        hist = np.concatenate([np.repeat(corners[:, None], 10, axis=1),
                               corners[rng.integers(0, 4, size=(12, 10))],
                               rng.uniform(-1, 1, (6, 10, 2)) * [bx, by]])
        _, traj = simulate(pol, S[i], hist, 5.0)
        d = m.distance(traj).min(axis=1)
        assert d.max() <= m.rho, (S[i], d.max())
        assert np.abs(traj[:, :, 2]).max() < limit


def test_prefixed_policy_under_the_hold():
    """With a [hold] table the prefixed library's states are safe flown at the control
    period (the rudder sampled every 0.05 s, the prefix held exactly)."""
    from hybridverify.reach.reach_spec import HoldSpec
    spec = dataclasses.replace(load_spec("docking"), hold=HoldSpec(0.05, math.radians(1.5)),
                               library=SMALL)
    tube = _build(spec)
    S, mar, cand, idx = _certified_prefixed(tube, 2500, 9)
    assert idx.size >= 10
    m = tube.model
    rng = np.random.default_rng(10)
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    for i in idx[np.argsort(mar[idx])][:12]:
        pol = tube.policy(S[i], -5.0)
        hist = np.concatenate([np.repeat(corners[:, None], 10, axis=1),
                               corners[rng.integers(0, 4, size=(8, 10))]])
        _, traj = simulate(pol, S[i], hist, 5.0, hold=0.05)
        assert m.distance(traj).min(axis=1).max() <= m.rho
        assert np.abs(traj[:, :, 2]).max() < math.radians(spec.options.heading_limit_deg)


def test_single_run_policy_hands_over_at_t_p(small_tube):
    S, _, cand, idx = _certified_prefixed(small_tube, 2000, 11)
    pol = small_tube.policy(S[idx[0]], -5.0)
    one = small_tube.policy(S[idx[0]], -5.0)
    hist = np.zeros((1, 10, 2))
    _, traj = simulate(pol, S[idx[0]], hist, 5.0)
    # the one-run interface gives the same rudder along the same trajectory
    for k in range(0, 1000, 50):
        u1 = one.control(traj[0, k], k * 0.005)
        u2 = pol.control_many(traj[0, k:k + 1], k * 0.005)[0]
        assert u1 == pytest.approx(u2, abs=1e-12)


def test_adversarial_search_from_prefixed_states(small_tube):
    S, mar, cand, idx = _certified_prefixed(small_tube, 2000, 12)
    hardest = idx[np.argsort(mar[idx])][:4]
    rep = adversarial_search(small_tube, S[hardest], -5.0, random_histories=16)
    assert len(rep.results) == 4
    assert rep.counterexamples == 0, rep.worst_distance


def test_cache_round_trip_with_prefixes(own_cache):
    spec = dataclasses.replace(load_spec("docking"), library=SMALL)
    tube = Tube(spec)
    lib = L.library_for(tube)
    assert (lib.pair_cands >= lib.family.size).any()
    again = L.library_for(Tube(spec))
    assert np.array_equal(again.margin, lib.margin)
    assert np.array_equal(again.prefix_proposal, lib.prefix_proposal)
    digest = L.library_digest(spec)
    doc = reach_cache.load(digest)
    P, T = doc["pairs"], len(doc["taus"])
    pm = L._decode(doc["pair_margin"], "<f8", (P, T, 2))
    pg = L._decode(doc["pair_candidates"], "<i8", (P,))
    j = int(np.nonzero(pg >= lib.family.size)[0][0])       # a prefixed pair, raised
    pm[j] = np.where(np.isfinite(pm[j]), pm[j] + 0.05, pm[j])
    forged = dict(doc, pair_margin=L._encode(pm))
    fam, grid, taus = L.family_for(tube), L.grid_for(spec), L.budgets_for(spec)
    pre = L.prefixes_for(tube)
    assert L.library_from_dict(forged, fam, grid, taus, SMALL.proposals, pre,
                               SMALL.prefix_proposals) is None
    assert L.library_from_dict(doc, fam, grid, taus, SMALL.proposals, pre,
                               SMALL.prefix_proposals) is not None
    # another prefix set is not this library's
    other = PrefixSet.build(tube.model, (1.0,), (0.3,), 0.1, math.radians(75.0))
    assert L.library_from_dict(doc, fam, grid, taus, SMALL.proposals, other,
                               SMALL.prefix_proposals) is None


def test_prefix_keys_are_validated_and_keep_old_digests():
    base = {"model": {"dynamics": "lauv-yaw", "surge": 1.0, "rov_surge": 0.3},
            "current": {"nominal": [0.0, 0.0], "bound": [0.1, 0.1]}}
    spec = parse_spec({**base, "library": {"prefix_levels": [1.0, -1.0],
                                           "prefix_durations": [0.5, 1.0]}}, file="t.toml")
    assert spec.library.prefix_levels == (1.0, -1.0)
    for bad, word in [({"prefix_levels": [1.5]}, "prefix_levels"),
                      ({"prefix_levels": [0.0]}, "nonzero"),
                      ({"prefix_levels": [1.0], "prefix_durations": [0.25]}, "whole number"),
                      ({"prefix_levels": [1.0], "prefix_durations": [6.0]}, "whole number"),
                      ({"prefix_level": [1.0]}, "prefix_levels"),
                      ({"prefix_proposals": 0}, "prefix_proposals")]:
        with pytest.raises(InputError, match=word) as err:
            parse_spec({**base, "library": bad}, file="t.toml")
        assert "\n" not in str(err.value)
    # a [library] without prefixes keeps the digest it had before the prefix keys existed
    plain_lib = dataclasses.replace(load_spec("docking"), library=LibrarySpec())
    assert "prefix_levels" not in plain_lib.how_dict()["library"]
    with_pre = dataclasses.replace(load_spec("docking"),
                                   library=LibrarySpec(prefix_levels=(1.0,)))
    assert with_pre.digest() != plain_lib.digest()
    assert type(with_pre).from_dict(with_pre.to_dict()).digest() == with_pre.digest()


def test_tube_without_library_is_unchanged():
    spec = load_spec("docking")
    tube = Tube(spec)
    assert tube.library is None
    rng = np.random.default_rng(13)
    S = np.column_stack([rng.uniform(-3.6, 0.6, 300), rng.uniform(-1.4, 1.4, 300),
                         rng.uniform(-0.6, 0.6, 300), rng.uniform(-0.1, 0.1, 300)])
    ins, mar = tube.inside_many(S, -5.0)
    ref_ins, ref_mar = tube.certifier.evaluate(S, np.full(300, 5.0), "by")
    assert np.array_equal(mar, ref_mar) and np.array_equal(ins, ref_ins)


def test_point_boxes_are_degenerate():
    s = np.array([[1.0, 2.0, 0.1, -0.01]])
    assert np.array_equal(point_boxes(s), [[1.0, 1.0, 2.0, 2.0, 0.1, 0.1, -0.01, -0.01]])


def test_prefixed_at_claims_hold_in_closed_loop_and_the_policy_is_the_certified_one(small_tube):
    """Fixed time ("at", tau = 3 s, the handover budget tau - t_p): from the prefixed states of
    smallest margin, prefix then law puts the state in the target at t = 0 under corner and
    bang-bang histories; and the policy flown is the certified candidate's (its rudder level,
    its duration and its tail), so neither a budget not reduced by t_p nor a prefix flown longer
    than certified passes (both break this test; review of issue 14)."""
    lib = small_tube.library
    G, pre = lib.family.size, lib.prefixes
    rng = np.random.default_rng(31)
    n = 6000
    S = np.column_stack([rng.uniform(-3.0, -1.0, n), rng.uniform(-1.2, 1.2, n),
                         rng.uniform(-0.4, 0.4, n), rng.uniform(-0.04, 0.04, n)])
    tau = 3.0
    ins, mar, cand = small_tube._evaluate(S, np.full(n, tau), "at")
    idx = np.nonzero(ins & (cand >= G))[0]
    assert idx.size >= 5
    m = small_tube.model
    bx, by = m.bound
    corners = np.array([[sx * bx, sy * by] for sx in (-1, 1) for sy in (-1, 1)])
    for i in idx[np.argsort(mar[idx])][:6]:
        pol = small_tube.policy(S[i], -tau, "at")
        p, g = divmod(int(cand[i]) - G, G)
        assert isinstance(pol, PrefixedPolicy)
        assert (pol.delta, pol.duration) == (pre.prefixes[p].delta, pre.prefixes[p].duration)
        assert pol.tail_candidate.index == g
        hist = np.concatenate([np.repeat(corners[:, None], 6, axis=1),
                               corners[rng.integers(0, 4, size=(16, 6))]])
        _, traj = simulate(pol, S[i], hist, tau)
        d_end = m.distance(traj[:, -1])
        assert d_end.max() <= m.rho, (S[i], mar[i], d_end.max())


def test_a_heading_off_by_two_pi_gets_the_same_prefixed_margin(small_tube):
    """The query wraps the heading before the proposals and the prefix sweep (their enclosure
    bounds psi itself): psi + 2 pi is the same physical state, with the same margin."""
    S, mar, cand, idx = _certified_prefixed(small_tube, 2000, 33)
    assert idx.size >= 10
    T = S[idx].copy()
    T[:, 2] += 2.0 * math.pi
    ins, mar2, _ = small_tube._evaluate(T, np.full(len(T), 5.0), small_tube.semantics)
    assert ins.all() and np.allclose(mar2, mar[idx], rtol=0, atol=1e-12)
