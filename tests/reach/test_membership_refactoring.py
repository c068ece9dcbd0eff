"""The speed refactoring of reach/membership.py changes no float (issue 12, "Fast runs").

``membership_before.py`` is a frozen copy of the module before the refactoring; the enclosure
data and the margins of the refactored module must equal it bit for bit, on random states of
every shipped reach spec.
"""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.reach import membership as new
from hybridverify.reach.tube import Tube

import membership_before as old

SPECS = ("docking", "docking_lateral04", "docking_kinematic", "docking_held", "docking_6dof")


def _tube(name: str) -> Tube:
    return Tube(load_spec(name))


@pytest.fixture(scope="module", params=SPECS)
def tube(request) -> Tube:
    return _tube(request.param)


def test_the_enclosure_is_the_same_floats(tube):
    o = tube.spec.options
    for rate in ((False, True) if tube.strategy.order == 3 else (False,)):
        a = old.Enclosure.build(tube.strategy, tube.spec.horizon, o.step, rate_direction=rate)
        b = new.Enclosure.build(tube.strategy, tube.spec.horizon, o.step, rate_direction=rate)
        for field in ("E", "directions", "delta"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
        assert a.beta == b.beta and a.step == b.step


def _random_states(tube: Tube, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cols = [rng.uniform(-12.0, 0.5, n), rng.uniform(-2.0, 2.0, n), rng.uniform(-0.8, 0.8, n)]
    if tube.model.n == 4:
        cols.append(rng.uniform(-0.2, 0.2, n))
    return np.column_stack(cols)


def test_the_margins_are_the_same_floats(tube):
    before = old.Certifier(tube.strategy, old.Enclosure.build(
        tube.strategy, tube.spec.horizon, tube.spec.options.step,
        rate_direction=tube.spec.hold is not None), tube.certifier.heading_limit,
        tube.certifier.transfer_steps)
    S = _random_states(tube, 400, 3)
    taus = np.random.default_rng(4).choice([tube.horizon, 2.0, 3.05, 0.0, 7.0, -1.0], len(S))
    for semantics in ("by", "at"):
        a = before.evaluate(S, taus, semantics, with_candidate=True)
        b = tube.certifier.evaluate(S, taus, semantics, with_candidate=True)
        for x, y in zip(a, b):
            assert np.array_equal(x, y)


def test_decide_is_the_sign_of_the_margin(tube):
    """``decide`` (with or without the previous sample's candidate first) and
    ``surely_outside`` agree with ``evaluate``, state by state."""
    cert = tube.certifier
    S = _random_states(tube, 500, 5)
    taus = np.random.default_rng(6).choice([tube.horizon, 2.0, 3.05, 0.0, 7.0], len(S))
    for semantics in ("by", "at"):
        inside, margin = cert.evaluate(S, taus, semantics)
        assert inside.any() and not inside.all()
        hint = None
        for i in range(len(S)):
            got, cand = cert.decide(S[i], taus[i], semantics, hint)
            assert got == bool(inside[i]), (semantics, i)
            if got:   # the candidate named certifies it
                alone = cert.decide(S[i], taus[i], semantics, cand)
                assert alone == (True, cand)
            hint = cand if i % 3 else 0
        out = cert.surely_outside(S)
        assert out.any() and not inside[out].any() and np.all(margin[out] < 0)


def test_one_reference_alone_is_its_rows_of_the_batch(tube):
    """decide scores the previous sample's candidate from its own nominal motion: the same
    floats as its rows of all the candidates' batch."""
    cert = tube.certifier
    if not cert._nref:
        pytest.skip("no reference candidates")
    S = _random_states(tube, 300, 7)
    S[:, 2] = np.clip(S[:, 2], -0.5, 0.5)
    xi0 = cert.strategy.xi(S)
    batch = cert._nominal_references(xi0)
    N = len(S)
    for c in range(cert._nref):
        alone = cert._nominal_references(xi0, only=c)
        for a, b in zip(alone, batch):
            assert np.array_equal(a, b[c * N:(c + 1) * N])
        one = cert._nominal_references(xi0[5:6], only=c)
        for a, b in zip(one, batch):
            assert np.array_equal(a, b[c * N + 5:c * N + 6])
