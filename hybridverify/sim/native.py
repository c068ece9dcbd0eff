"""CasADi functions compiled to machine code and called without the CasADi call overhead.

A supervised run calls a few small CasADi functions at every 50 ms control sample (the plant's
RK4 interval, the autopilots, the frame transformations).  Evaluated by CasADi's virtual
machine through its Python binding, the RK4 interval alone costs about 100 us per call; the
same function generated as C (``casadi.CodeGenerator``), compiled once with the system C
compiler and called through ``ctypes`` with preallocated buffers costs about 5 us.

The compiled code evaluates the same expression graph with the same IEEE double operations
(``-ffp-contract=off``: no fused multiply-add), so it agrees with CasADi's own evaluation to
rounding (``tests/sim/test_native.py`` compares them on random inputs).  Libraries are cached
in the ``native`` subdirectory of the cache (:mod:`hybridverify.cache_paths`), named by the
hash of their source and compiler flags, and written atomically, so parallel workers share
them.  Without a C compiler, with ``HYBRIDVERIFY_NATIVE=0``, or if compiling fails, the
function is evaluated by CasADi instead: slower, same numbers.
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from hybridverify.cache_paths import cache_root
from hybridverify.native_build import (FLAGS, build_library, compiler, compiler_identity,
                                       native_enabled)

__all__ = ["NativeFunction", "native_enabled"]

_FLAGS = FLAGS
_DP = ctypes.POINTER(ctypes.c_double)


def _compiler() -> str | None:
    return compiler()


def _source(fn: ca.Function) -> str:
    with tempfile.TemporaryDirectory() as d:
        name = "hv_" + fn.name()
        cg = ca.CodeGenerator(name + ".c", {"with_header": False, "casadi_real": "double",
                                           "casadi_int": "long long int"})
        cg.add(fn)
        cg.generate(d + os.sep)
        return (Path(d) / (name + ".c")).read_text()


def _build(fn: ca.Function) -> ctypes.CDLL | None:
    """The compiled library of ``fn`` (from the cache, or compiled into it), or None."""
    if _compiler() is None:
        return None
    return build_library(fn.name(), _source(fn))


def _source_digest() -> str:
    """Hash of the code the compiled functions are built from (vehicles, control, sim)."""
    global _SOURCES
    if _SOURCES is None:
        root = Path(__file__).resolve().parents[1]
        h = hashlib.sha256(ca.__version__.encode())
        for package in ("vehicles", "control", "sim"):
            for f in sorted((root / package).glob("*.py")):
                h.update(f.name.encode())
                h.update(f.read_bytes())
        _SOURCES = h.hexdigest()
    return _SOURCES


_SOURCES: str | None = None


def _load_keyed(key: str) -> tuple[ctypes.CDLL, dict] | None:
    """A library compiled earlier for ``key`` (see :meth:`NativeFunction.keyed`), or None."""
    folder = cache_root() / "native"
    try:
        meta = json.loads((folder / f"key-{key}.json").read_text())
        lib = folder / meta["library"]
        if meta.get("key") != key or not lib.is_file():
            return None
        return ctypes.CDLL(str(lib)), meta
    except (OSError, ValueError, KeyError, TypeError):
        return None


def _store_keyed(key: str, fn: ca.Function, lib_name: str) -> None:
    meta = {"key": key, "library": lib_name, "name": fn.name(),
            "sizes_in": [fn.numel_in(i) for i in range(fn.n_in())],
            "sizes_out": [fn.numel_out(i) for i in range(fn.n_out())]}
    folder = cache_root() / "native"
    try:
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps(meta))
        os.replace(tmp, folder / f"key-{key}.json")
    except OSError:
        pass


class NativeFunction:
    """``fn`` with dense vector inputs and outputs, compiled when possible.

    ``f(*inputs)`` takes one array-like per input (sizes as declared) and returns a list of
    1-D float arrays, one per output (fresh copies).  ``compiled`` says which path it takes.
    """

    def __init__(self, fn: ca.Function, *, compile: bool | None = None) -> None:
        self.fn = fn
        self._name = fn.name()
        self._lib_name = ""
        self.n_in = fn.n_in()
        self.n_out = fn.n_out()
        self.sizes_in = [fn.numel_in(i) for i in range(self.n_in)]
        self.sizes_out = [fn.numel_out(i) for i in range(self.n_out)]
        self.compiled = False
        use = native_enabled() if compile is None else (compile and _compiler() is not None)
        lib = _build(fn) if use else None
        if lib is not None:
            self._lib_name = getattr(lib, "_hv_file", "")
            self._bind(lib)

    @classmethod
    def keyed(cls, parts: tuple, make: Callable[[], ca.Function]) -> "NativeFunction":
        """The compiled function ``make()`` names, found without building it when a library
        was compiled for the same ``parts`` (their repr) and the same code of the vehicles,
        control and sim packages (any edit there is another key); else ``make()`` is built,
        compiled and remembered under the key."""
        cc = _compiler()
        if native_enabled() and cc is not None:
            key = hashlib.sha256("\n".join([repr(parts), _source_digest(),
                                            compiler_identity(cc), *_FLAGS,
                                            sys.platform]).encode()).hexdigest()[:32]
            found = _load_keyed(key)
            if found is not None:
                lib, meta = found
                self = cls.__new__(cls)
                self._make = make
                self.fn = None
                self._name = meta["name"]
                self.n_in, self.n_out = len(meta["sizes_in"]), len(meta["sizes_out"])
                self.sizes_in, self.sizes_out = list(meta["sizes_in"]), list(meta["sizes_out"])
                self._bind(lib)
                return self
            self = cls(make())
            if self.compiled:
                _store_keyed(key, self.fn, self._lib_name)
            return self
        return cls(make())

    def _bind(self, lib: ctypes.CDLL) -> None:
        name = self._name
        work = getattr(lib, name + "_work")
        sizes = [ctypes.c_longlong() for _ in range(4)]
        work(*[ctypes.byref(s) for s in sizes])
        n_arg, n_res, n_iw, n_w = (max(int(s.value), 1) for s in sizes)
        self._ins = [np.zeros(max(n, 1)) for n in self.sizes_in]
        self._outs = [np.zeros(max(n, 1)) for n in self.sizes_out]
        self._w = np.zeros(n_w)
        self._iw = np.zeros(n_iw, dtype=np.int64)
        self._argv = (_DP * n_arg)(*[a.ctypes.data_as(_DP) for a in self._ins])
        self._resv = (_DP * n_res)(*[a.ctypes.data_as(_DP) for a in self._outs])
        self._wp = self._w.ctypes.data_as(_DP)
        self._iwp = self._iw.ctypes.data_as(ctypes.c_void_p)
        self._call = getattr(lib, name)
        self._call.restype = ctypes.c_int
        self.compiled = True

    def first_output(self) -> Callable[..., np.ndarray]:
        """A callable giving ``self(*args)[0]`` (a fresh copy), with less overhead per call:
        the buffers and the C entry bound once (for the calls at every control sample)."""
        if not self.compiled:
            return lambda *args: self(*args)[0]
        ins, out, n_in, name = tuple(self._ins), self._outs[0], self.n_in, self._name
        call, argv, resv, iwp, wp = self._call, self._argv, self._resv, self._iwp, self._wp

        def first(*args) -> np.ndarray:
            if len(args) != n_in:
                raise TypeError(f"{name} takes {n_in} inputs, got {len(args)}")
            for buf, a in zip(ins, args):
                buf[:] = a
            if call(argv, resv, iwp, wp, 0) != 0:
                raise FloatingPointError(f"{name} failed")
            return out.copy()
        return first

    def __call__(self, *args) -> list[np.ndarray]:
        if len(args) != self.n_in:
            raise TypeError(f"{self._name} takes {self.n_in} inputs, got {len(args)}")
        if not self.compiled:
            res = self.fn.call([np.asarray(a, dtype=float).reshape(-1) for a in args])
            return [np.asarray(r, dtype=float).reshape(-1) for r in res]
        for buf, a in zip(self._ins, args):
            buf[:] = a
        if self._call(self._argv, self._resv, self._iwp, self._wp, 0) != 0:
            raise FloatingPointError(f"{self._name} failed")
        return [o.copy() for o in self._outs]
