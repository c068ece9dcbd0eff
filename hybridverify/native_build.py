"""C sources compiled once into the cache and loaded with ``ctypes`` (a leaf: no layer).

Two users: the compiled CasADi functions of a supervised run (``hybridverify.sim.native``) and
the tube decision's score kernel (``hybridverify.reach.decide_kernel``).  A library is compiled
with the system C compiler and ``-O2 -ffp-contract=off``: no fused multiply-add and no
``-ffast-math`` (so no reassociation either), hence the IEEE operations the source spells;
``-O2`` makes the plant's RK4 interval some 20 % faster than ``-O1``, with the same floats.
It is cached in the ``native`` subdirectory of the cache (:mod:`hybridverify.cache_paths`)
under the hash of its source, compiler (its ``--version``) and flags, and written atomically,
so parallel workers share it.  The file is found by its name: a user of a library that decides
anything checks it against its Python path on load (``reach/decide_kernel.py``, the probes).  Without a C compiler, with
``HYBRIDVERIFY_NATIVE=0``, or when compiling or loading fails, :func:`build_library` returns
None and the caller takes its own Python path (docs/simulation.md).
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from hybridverify.cache_paths import cache_root

FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off")
_LOADED: dict[str, ctypes.CDLL] = {}


def compiler() -> str | None:
    """The C compiler: $CC, else cc, else gcc (None: there is none)."""
    return os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")


@functools.lru_cache(maxsize=None)
def compiler_identity(cc: str) -> str:
    """What ``cc --version`` prints (its path and version: an upgraded compiler is another
    key), or the name alone when it does not answer."""
    try:
        out = subprocess.run([cc, "--version"], capture_output=True, text=True, timeout=30)
        return f"{shutil.which(cc) or cc}\n{out.stdout.strip()}"
    except (OSError, subprocess.SubprocessError):
        return cc


def native_enabled() -> bool:
    """True unless ``HYBRIDVERIFY_NATIVE=0`` or there is no C compiler."""
    if os.environ.get("HYBRIDVERIFY_NATIVE", "1").strip() in ("0", "false", "no", "off"):
        return False
    return compiler() is not None


def build_library(name: str, source: str) -> ctypes.CDLL | None:
    """The library compiled from C ``source`` (from the cache, or compiled into it as
    ``<name>-<hash>.so``), or None when there is no compiler or it fails."""
    cc = compiler()
    if cc is None:
        return None
    digest = hashlib.sha256("\n".join([source, compiler_identity(cc), *FLAGS,
                                       sys.platform]).encode()).hexdigest()
    if digest in _LOADED:
        return _LOADED[digest]
    folder = cache_root() / "native"
    lib = folder / f"{name}-{digest[:24]}.so"
    if not lib.is_file():
        try:
            folder.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=folder) as d:
                c_file = Path(d) / "f.c"
                c_file.write_text(source)
                out = Path(d) / "f.so"
                subprocess.run([cc, *FLAGS, str(c_file), "-o", str(out), "-lm"], check=True,
                               capture_output=True, timeout=300)
                os.replace(out, lib)
        except (OSError, subprocess.SubprocessError):
            return None
    try:
        handle = ctypes.CDLL(str(lib))
    except OSError:
        return None
    _LOADED[digest] = handle
    handle._hv_file = lib.name   # type: ignore[attr-defined]
    return handle
