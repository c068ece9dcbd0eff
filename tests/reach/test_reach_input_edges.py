"""Inputs at the edges of the tube (issue 13, point 5; docs/reach.md, "Inputs at the edges").

Huge headings, a cache file of another spec under this spec's name, and a heading limit beyond
the law's clip of cos psi.  Each test fails on the code before the fix.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from hybridverify.errors import InputError
from hybridverify.reach import cache, compute_tube, load_spec
from hybridverify.reach.dynamics import wrap_heading
from hybridverify.reach.membership import Certifier
from hybridverify.reach.strategy import COS_PSI_CLIP, TrackingPolicy

HUGE = 1.0000000000000045e17      # physical heading -0.765 rad; np.mod(psi + pi, 2 pi) says 0


def _wrapped(psi: float) -> float:
    return math.atan2(math.sin(psi), math.cos(psi))


def test_wrap_heading_is_atan2_and_idempotent():
    assert wrap_heading(HUGE) == pytest.approx(-0.765, abs=1e-3)
    assert wrap_heading(HUGE) == pytest.approx(_wrapped(HUGE), abs=1e-15)
    for psi in (0.0, 0.3, -3.0, math.pi, -math.pi):
        assert wrap_heading(psi) == psi                 # in range: unchanged, bit for bit
    big = np.array([HUGE, -HUGE, 7.0, 1e12 + 0.5, 2.0 ** 60])
    w = wrap_heading(big)
    assert np.all(np.abs(w) <= math.pi)
    assert np.array_equal(wrap_heading(w), w)
    assert np.allclose(np.sin(w), np.sin(big), atol=1e-15)
    assert np.allclose(np.cos(w), np.cos(big), atol=1e-15)


def test_huge_heading_gets_the_answer_of_its_wrapped_heading(kinematic_tube, docking_tube):
    state = [-1.6, 0.0, HUGE, 0.0]
    wrapped = [-1.6, 0.0, wrap_heading(HUGE), 0.0]
    assert docking_tube.inside(state, -3.0) == docking_tube.inside(wrapped, -3.0)
    assert not docking_tube.inside(state, -3.0)[0]      # was inside with margin 0.26
    assert docking_tube.policy(state, -3.0) is None
    assert docking_tube.model.distance(np.array(state)) == docking_tube.model.distance(
        np.array(wrapped))
    # many huge headings, both semantics, and a huge heading whose wrap is inside
    rng = np.random.default_rng(13)
    psis = np.concatenate([rng.uniform(-1e17, 1e17, 40), rng.uniform(-1e13, 1e13, 40)])
    near = [p for p in 1e15 + np.arange(4000.0) if abs(_wrapped(p)) < 0.02][:3]
    assert near
    psis = np.concatenate([psis, near])
    S = np.column_stack([rng.uniform(-2.5, 0.0, psis.size), rng.uniform(-0.3, 0.3, psis.size),
                         psis, np.zeros(psis.size)])
    W = S.copy()
    W[:, 2] = wrap_heading(psis)
    assert np.allclose(W[:, 2], [_wrapped(p) for p in psis], rtol=0, atol=1e-12)
    for sem in ("by", "at"):
        a, ma = docking_tube.inside_many(S, -2.0, semantics=sem)
        b, mb = docking_tube.inside_many(W, -2.0, semantics=sem)
        assert np.array_equal(a, b) and np.array_equal(ma, mb)
    k = int(np.argmax(np.isin(psis, near) & docking_tube.inside_many(S, -2.0)[0]))
    assert docking_tube.inside(S[k], -2.0)[0]
    p_huge, p_wrap = docking_tube.policy(S[k], -2.0), docking_tube.policy(W[k], -2.0)
    assert isinstance(p_huge, TrackingPolicy) and p_huge == p_wrap
    assert p_huge.control(S[k], 0.3) == p_wrap.control(W[k], 0.3)
    assert np.array_equal(docking_tube.strategy.control(S), docking_tube.strategy.control(W))
    # the 3-state model too
    s3, w3 = S[:, :3], W[:, :3]
    assert np.array_equal(kinematic_tube.inside_many(s3, -2.0)[1],
                          kinematic_tube.inside_many(w3, -2.0)[1])


def test_cache_file_of_another_spec_is_not_used(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    docking = load_spec("docking")
    calm = docking.with_overrides(current_bound=(0.0, 0.0))      # the zero-disturbance spec
    assert calm.digest() != docking.digest()
    compute_tube(calm, cache=True)
    assert compute_tube(calm, cache=True).inside([-3.4, 0, 0, 0], -5.0)[0]
    forged = tmp_path / f"{docking.digest()}.json"
    shutil.copy(tmp_path / f"{calm.digest()}.json", forged)
    tube = compute_tube(docking, cache=True)
    assert tube.spec.digest() == docking.digest()
    inside, margin = tube.inside([-3.4, 0, 0, 0], -5.0)
    assert not inside and margin == pytest.approx(-0.123, abs=2e-3)
    # the forged file was replaced by the docking tube, which the cache now returns
    assert json.loads(forged.read_text())["digest"] == docking.digest()
    assert cache.load(docking.digest())["spec"] == docking.to_dict()
    # a copy whose stored digest is edited to match the name: the stored spec betrays it
    doc = json.loads((tmp_path / f"{calm.digest()}.json").read_text())
    doc["digest"] = docking.digest()
    forged.write_text(json.dumps(doc))
    assert cache.load(docking.digest()) is not None
    tube = compute_tube(docking, cache=True)
    assert tube.spec.digest() == docking.digest()
    assert not tube.inside([-3.4, 0, 0, 0], -5.0)[0]
    # and the store refuses a document of another digest
    assert not cache.store(docking.digest(), doc | {"digest": calm.digest()})


def _spec_file(tmp_path, limit_deg: float):
    p = tmp_path / "edge.toml"
    p.write_text(f'name = "edge"\n[options]\nheading_limit_deg = {limit_deg!r}\n')
    return p


def test_heading_limit_beyond_the_cos_clip_is_an_input_error(tmp_path):
    most = math.degrees(math.acos(COS_PSI_CLIP))            # 89.9427 deg
    assert 89.94 < most < 89.95
    with pytest.raises(InputError) as e:
        load_spec(_spec_file(tmp_path, 89.95))
    msg = str(e.value)
    assert "heading_limit_deg" in msg and "89.9427" in msg and "line 3" in msg
    spec = load_spec(_spec_file(tmp_path, 89.94))            # the largest allowed is accepted
    assert spec.options.heading_limit_deg == 89.94
    # the certifier keeps the same rule for a direct caller
    tube_spec = load_spec("docking")
    from hybridverify.reach.tube import Tube
    t = Tube(tube_spec)
    with pytest.raises(ValueError, match="clips cos psi"):
        Certifier(t.strategy, t.enclosure, math.radians(89.95))


def test_heading_limit_beyond_the_cos_clip_exits_2_with_the_fix(tmp_path):
    env = dict(os.environ, HYBRIDVERIFY_CACHE=str(tmp_path / "cache"))
    p = subprocess.run([sys.executable, "-m", "hybridverify", "reach",
                        str(_spec_file(tmp_path, 89.99)), "--query", "-1,0,0,0"],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "heading_limit_deg <= 89.9427" in lines[0]


def test_certifier_and_law_share_the_clip(docking_tube):
    """Near the largest allowed limit the certifier only accepts boxes where the law is
    unclipped: every certified state's heading has cos psi above the clip."""
    from hybridverify.reach.tube import Tube
    import dataclasses
    spec = load_spec("docking")
    spec = dataclasses.replace(spec, options=dataclasses.replace(
        spec.options, heading_limit_deg=89.94, ocp=False))
    tube = Tube(spec)
    rng = np.random.default_rng(5)
    S = np.column_stack([rng.uniform(-3, 0, 3000), rng.uniform(-1, 1, 3000),
                         rng.uniform(-1.6, 1.6, 3000), rng.uniform(-0.3, 0.3, 3000)])
    ins, _ = tube.inside_many(S, -1.0)
    assert ins.any()
    assert np.all(np.cos(S[ins, 2]) > COS_PSI_CLIP)
