"""Compiled CasADi functions give CasADi's own numbers, and fall back without a compiler."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from hybridverify.sim import native
from hybridverify.sim.native import NativeFunction
from hybridverify.sim.plant import Plant


def small_function() -> ca.Function:
    x = ca.SX.sym("x", 3)
    p = ca.SX.sym("p")
    return ca.Function("hv_test_small", [x, p],
                       [ca.vertcat(ca.sin(x[0]) * p, ca.atan2(x[1], x[2])), ca.tanh(x[0] + p)])


@pytest.mark.skipif(not native.native_enabled(), reason="no C compiler")
def test_native_plant_step_equals_casadi(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    step = Plant().stepper
    fast = NativeFunction(step)
    assert fast.compiled
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.normal(size=24) * 0.5
        u = rng.normal(size=8)
        c0, c1 = rng.normal(size=3) * 0.3, rng.normal(size=3) * 0.3
        dt = np.array([0.05])
        ref = np.asarray(step(x, u, c0, c1, 0.05)).ravel()
        np.testing.assert_allclose(fast(x, u, c0, c1, dt)[0], ref, atol=1e-12, rtol=0)


def test_without_a_compiler_the_casadi_path_gives_the_same_numbers(monkeypatch):
    fn = small_function()
    monkeypatch.setenv("HYBRIDVERIFY_NATIVE", "0")
    slow = NativeFunction(fn)
    assert not slow.compiled and not native.native_enabled()
    a, b = slow(np.array([0.3, 1.0, -2.0]), 2.0)
    assert a.shape == (2,) and b.shape == (1,)
    assert a[0] == pytest.approx(np.sin(0.3) * 2.0) and b[0] == pytest.approx(np.tanh(2.3))
    with pytest.raises(TypeError):
        slow(np.zeros(3))


@pytest.mark.skipif(not native.native_enabled(), reason="no C compiler")
def test_a_failing_compiler_falls_back(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    f = NativeFunction(small_function())
    assert not f.compiled
    assert f(np.array([0.3, 1.0, -2.0]), 2.0)[1][0] == pytest.approx(np.tanh(2.3))


@pytest.mark.skipif(not native.native_enabled(), reason="no C compiler")
def test_the_library_is_cached_on_disk(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    x = ca.SX.sym("x", 2)
    fn = ca.Function("hv_test_cached", [x], [x * 3.0])
    assert NativeFunction(fn).compiled
    assert [p.name.startswith("hv_test_cached-") for p in (tmp_path / "native").glob("*.so")] == [True]
    np.testing.assert_array_equal(NativeFunction(fn)(np.array([1.0, 2.0]))[0], [3.0, 6.0])


@pytest.mark.skipif(not native.native_enabled(), reason="no C compiler")
def test_a_keyed_function_is_loaded_without_being_built_again(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    built = []

    def make():
        built.append(1)
        return small_function()

    first = NativeFunction.keyed(("hv-test", 1.0), make)
    again = NativeFunction.keyed(("hv-test", 1.0), make)
    other = NativeFunction.keyed(("hv-test", 2.0), make)     # another key: built
    assert first.compiled and again.compiled and built == [1, 1]
    args = (np.array([0.3, 1.0, -2.0]), 2.0)
    for a, b in zip(first(*args), again(*args)):
        np.testing.assert_array_equal(a, b)
    assert other(*args)[1][0] == pytest.approx(np.tanh(2.3))


@pytest.mark.skipif(not native.native_enabled(), reason="no C compiler")
def test_first_output_is_the_calls_first_output():
    f = NativeFunction(small_function())
    first = f.first_output()
    x = np.array([0.3, 1.0, -2.0])
    got = first(x, 2.0)
    np.testing.assert_array_equal(got, f(x, 2.0)[0])
    got[0] = 99.0                                # a copy: the next call is unaffected
    np.testing.assert_array_equal(first(x, 2.0), f(x, 2.0)[0])
    with pytest.raises(TypeError):
        first(x)


def test_first_output_without_a_compiler(monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_NATIVE", "0")
    f = NativeFunction(small_function())
    assert not f.compiled
    np.testing.assert_array_equal(f.first_output()(np.array([0.3, 1.0, -2.0]), 2.0),
                                  f(np.array([0.3, 1.0, -2.0]), 2.0)[0])
