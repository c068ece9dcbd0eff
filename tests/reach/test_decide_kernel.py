"""The compiled scores of the tube decision are the numpy path's floats (issue 12, "Fast runs").

``reach/decide_kernel.py`` computes ``Certifier.select(Certifier._score(...))`` in C for the rows
``Certifier.decide`` scores.  Its margins must equal the numpy path's bit for bit, on every
shipped spec (with and without the zero-order hold; the lauv-yaw and kinematic models), under
both semantics and budgets on and between the nodes, beyond the horizon and negative; and the
decision it gives must be ``Tube.inside``'s.
"""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.native_build import native_enabled
from hybridverify.reach import load_spec
import ctypes

from hybridverify.reach.decide_kernel import decide_kernel, library
from hybridverify.reach.dynamics import wrap_heading
from hybridverify.reach.tube import Tube

SPECS = ("docking", "docking_lateral04", "docking_kinematic", "docking_held", "docking_6dof")
TAUS = (None, 2.0, 3.05, 0.0, 0.15, 4.95, 7.0, -1.0)   # None: the horizon

pytestmark = pytest.mark.skipif(not native_enabled(), reason="no C compiler")


@pytest.fixture(scope="module", params=SPECS)
def tube(request) -> Tube:
    return Tube(load_spec(request.param))


def _states(tube: Tube, n: int, seed: int) -> np.ndarray:
    """States around the tube (many inside, many just outside) and some far off, any heading."""
    rng = np.random.default_rng(seed)
    near = n // 2
    cols = [np.concatenate([rng.uniform(-4.0, 0.3, near), rng.uniform(-12.0, 0.5, n - near)]),
            np.concatenate([rng.uniform(-0.6, 0.6, near), rng.uniform(-2.0, 2.0, n - near)]),
            np.concatenate([rng.uniform(-0.4, 0.4, near), rng.uniform(-3.5, 3.5, n - near)])]
    if tube.model.n == 4:
        cols.append(np.concatenate([rng.uniform(-0.1, 0.1, near),
                                    rng.uniform(-0.5, 0.5, n - near)]))
    return np.column_stack(cols)


def test_the_kernel_margins_are_the_numpy_floats(tube):
    cert = tube.certifier
    kernel = decide_kernel(cert)
    assert kernel is not None
    S = _states(tube, 240, 11)
    S[:, 2] = wrap_heading(S[:, 2])
    C, N = 1 + cert._nref, len(S)
    stack = cert._stacked_nominals(S)                    # candidate-major rows
    by, at, atb = cert._score(np.tile(S, (C, 1)), *stack)
    zeros = tuple(np.zeros(v.shape, int) for v in (by, at, atb))
    positives = 0
    for semantics in ("by", "at"):
        for tau in TAUS:
            tau = tube.horizon if tau is None else tau
            want, _ = cert.select((by, at, atb, zeros), np.full(C * N, tau), semantics)
            want = want.reshape(C, N).T
            got = np.stack([kernel.margins(S[i], [[a[i::N] for a in stack]], tau, semantics)
                            for i in range(N)])
            assert np.array_equal(got, want, equal_nan=True), (semantics, tau)
            positives += int((want > 0).sum())
    assert positives > 0


def test_the_decision_is_inside_s(tube):
    """decide (kernel, and the numpy path) gives Tube.inside's decision, with and without the
    previous sample's candidate first, under both semantics."""
    cert = tube.certifier
    S = _states(tube, 300, 12)
    counts = []
    for semantics in ("by", "at"):
        for tau in (tube.horizon, 3.05):
            inside = np.array([tube.inside(s, -tau, semantics)[0] for s in S])
            counts.append(int(inside.sum()))
            hint = None
            for i, s in enumerate(S):
                fast, cand = cert.decide(s, tau, semantics, hint)
                slow = cert.decide(s, tau, semantics, hint, use_kernel=False)
                assert fast == bool(inside[i]) and (fast, cand) == slow, (semantics, tau, i)
                hint = cand if i % 4 else None
    assert sum(counts) > 0 and all(c < len(S) for c in counts)


@pytest.mark.parametrize("steps", [(), (30,), (30, 50)])
def test_the_decision_with_few_candidates(steps):
    """One, two or three candidates (the feedback and so many references), every one first."""
    from hybridverify.reach.membership import Certifier
    tube = Tube(load_spec("docking"))
    cert = Certifier(tube.strategy, tube.enclosure, tube.certifier.heading_limit, steps)
    S = _states(tube, 120, 15)
    for semantics in ("by", "at"):
        inside, _ = cert.evaluate(S, np.full(len(S), tube.horizon), semantics)
        for first in (None, *range(1 + len(steps))):
            for i, s in enumerate(S):
                fast = cert.decide(s, tube.horizon, semantics, first)
                assert fast == cert.decide(s, tube.horizon, semantics, first, use_kernel=False)
                assert fast[0] == bool(inside[i])


def test_decide_inside_of_the_tube_is_inside_s(tube):
    S = _states(tube, 300, 13)
    first = None
    for s in S:
        got, first = tube.decide_inside(s, first)
        assert got == tube.inside(s)[0]


def test_the_inline_rounding_steps_are_nextafter():
    """The kernel's outward steps equal np.nextafter bit for bit, at zeros, infinities,
    subnormals, powers of two, the largest float and NaN, and on random floats."""
    tiny, big = 5e-324, np.finfo(float).max
    special = [0.0, -0.0, np.inf, -np.inf, np.nan, tiny, -tiny, 2 * tiny, -2 * tiny, big, -big,
               1.0, -1.0, 2.0, -2.0, 0.5, 2.0 ** -1022, -(2.0 ** -1022), 1e-300, -1e-300]
    rng = np.random.default_rng(3)
    x = np.concatenate([special, rng.normal(size=500) * 10.0 ** rng.integers(-300, 300, 500)])
    down, upw = np.zeros_like(x), np.zeros_like(x)
    vp = ctypes.c_void_p
    fn = library().hv_steps
    fn.argtypes = [vp, ctypes.c_long, vp, vp]
    fn(x.ctypes.data, len(x), down.ctypes.data, upw.ctypes.data)
    for got, direction in ((down, -np.inf), (upw, np.inf)):
        with np.errstate(over="ignore"):
            want = np.nextafter(x, direction)
        assert np.array_equal(got.view(np.int64)[~np.isnan(x)], want.view(np.int64)[~np.isnan(x)])
        assert np.isnan(got[np.isnan(x)]).all()


def test_a_certifier_that_used_its_kernel_still_pickles(tube):
    import pickle
    s = _states(tube, 20, 14)
    want = [tube.decide_inside(x)[0] for x in s]
    again = pickle.loads(pickle.dumps(tube))
    assert [again.decide_inside(x)[0] for x in s] == want


def test_without_native_code_there_is_no_kernel(tube, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_NATIVE", "0")
    assert decide_kernel(tube.certifier) is None


def test_threads_sharing_a_tube_get_the_numpy_decisions():
    """One tube decided from 4 threads at once (a multi-threaded Dask worker): the kernel's one
    set of buffers is locked, so every decision is the numpy path's."""
    from concurrent.futures import ThreadPoolExecutor
    tube = Tube(load_spec("docking"))
    cert = tube.certifier
    S = _states(tube, 400, 21)
    want = [cert.decide(s, tube.horizon, "by", use_kernel=False) for s in S]

    def chunk(k):
        return [cert.decide(s, tube.horizon, "by") for s in S[k::4]]

    for _ in range(3):
        with ThreadPoolExecutor(4) as pool:
            got = list(pool.map(chunk, range(4)))
        for k in range(4):
            assert got[k] == want[k::4]


def test_a_certifier_that_scores_otherwise_takes_the_numpy_path():
    """The kernel spells Certifier's scoring; a subclass that overrides it (the sway model's
    certifier does) gets no kernel, so it is never scored as the 4-state model."""
    from hybridverify.reach.membership import Certifier

    class Other(Certifier):
        def _score(self, *args, **kw):
            return super()._score(*args, **kw)

    cert = Tube(load_spec("docking")).certifier
    other = Other.__new__(Other)
    other.__dict__.update({k: v for k, v in cert.__dict__.items() if k != "_kernel"})
    assert decide_kernel(cert) is not None and decide_kernel(other) is None
    sway = Tube(load_spec("docking_sway"))
    assert decide_kernel(sway.certifier) is None
    s = np.array([-0.3, 0.05, 0.0, 0.0, 0.0])
    assert sway.decide_inside(s)[0] == sway.inside(s)[0]


def test_a_nan_time_left_is_an_error_on_both_paths():
    cert = Tube(load_spec("docking")).certifier
    for use in (True, False):
        with pytest.raises(ValueError, match="time left"):
            cert.decide(np.array([-1.0, 0.1, 0.05, 0.0]), float("nan"), "by", use_kernel=use)


def test_a_foreign_library_under_the_kernel_name_is_not_used(tube, monkeypatch):
    """A library found by its cache name whose margins are not the numpy path's (stale,
    foreign, miscompiled) fails the load-time probes: the numpy path decides."""
    import hybridverify.reach.decide_kernel as dk
    real = dk.DecideKernel.margins

    def wrong(self, state, parts, tau, semantics):
        return real(self, state, parts, tau, semantics) + 1.0

    monkeypatch.setattr(dk.DecideKernel, "margins", wrong)
    assert dk.decide_kernel(tube.certifier) is None
