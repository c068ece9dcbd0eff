"""On-disk cache of the LMI solver's output (the bisection of (2.62)-(2.63)), never trusted.

The Lyapunov claims cost their bisection: about a dozen cvxpy + Clarabel solves per claim,
some seconds for the eight claims of every vehicle problem's certificate, the same for every
problem.  What the solver returns is *evidence*, never proof (docs/certificates.md, "Sound,
and evidence"): a claim holds because its P passes the eigenvalue check, not because a solver
said so.  So its output can be kept, and the check run again:

* **Key.** :func:`solution_key` is the sha256 of everything the bisection's answer depends
  on: the vertex matrices (exact floats), ``min_alpha``, ``rel_tol``, ``max_iter``, the
  constraint ``margin``, the versions of numpy, SciPy, cvxpy and Clarabel, the Python version and
  the machine type, the package version and
  the source bytes of ``certificates/lyapunov.py`` (the bisection and its check).  A changed
  input gives another key, so a stale entry is never asked for.
* **Stored digest.** An entry stores its key (``"digest"``); :func:`load` returns it only when
  that equals the key asked for, as the tube cache does (``hybridverify.reach.cache``), so a
  file renamed or copied into place is not used.
* **Re-checked, twice.** A loaded solution (alpha, P) is used only when P passes the issuer's
  eigenvalue check at alpha on the claim's vertex matrices, computed afresh
  (:func:`hybridverify.certificates.lyapunov.check_lyapunov`, the test every solver answer
  gets), and then the whole claim built on it passes the independent checker
  (``hybridverify.certificates.checker``, the code `verify` runs: vertices rebuilt from the
  vehicle, eigenvalues, stored summaries; ``certificates/document.py``,
  ``_issue_lyapunov``).  A forged or corrupt entry fails one of them and the claim is solved
  again and the entry rewritten.  What the claim states (vertices, gains, uncertainty) is
  always computed afresh; only the solution comes from the file.  A file may hold a valid
  solution other than the solver's: a smaller alpha, or the solver's P scaled (any P of the
  feasible cone).  The claim is then still proved, for that rate, but the certificate's bytes
  differ from a fresh one and nothing reports it: only the key guards the value.  The
  eigenvalue checks fail (not skip) a P for which A^T P + P A overflows (an independent
  review forged such a P that passed both checks with a false alpha; fixed in both).

Location: ``<cache root>/certificates/lmi-<key>.json`` (:func:`hybridverify.cache_paths.
cache_root`, ``HYBRIDVERIFY_CACHE``).  Every failure (unwritable, corrupt) falls back to
solving: the cache is never needed for a correct answer.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import sys
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify import __version__
from hybridverify.cache_paths import cache_root

FORMAT = "hybridverify-lmi-solution"
VERSION = 1
_SOLVER_DISTS = ("numpy", "scipy", "cvxpy", "clarabel")


def cache_dir() -> Path:
    """Where LMI solutions are kept (may not exist)."""
    return cache_root() / "certificates"


def _dist_version(name: str) -> str:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return "not installed"


def _source_digest() -> str:
    src = Path(__file__).with_name("lyapunov.py")
    try:
        return hashlib.sha256(src.read_bytes()).hexdigest()
    except OSError:                  # no source (a frozen build): never share an entry
        return os.urandom(16).hex()


@dataclass(frozen=True)
class Solution:
    """The bisection's answer: the certified rate, its P, and the solves it took."""

    alpha: float
    P: np.ndarray
    iterations: int


def solution_key(matrices: Sequence[np.ndarray], *, min_alpha: float, rel_tol: float,
                 max_iter: int, margin: float) -> str:
    """The sha256 of everything the bisection's answer depends on (module docstring)."""
    body = {
        "format": FORMAT, "version": VERSION, "package": __version__,
        "solvers": {d: _dist_version(d) for d in _SOLVER_DISTS},
        "python": sys.version, "machine": platform.machine(),
        "source": _source_digest(),
        "vertices": [np.asarray(A, dtype=float).tolist() for A in matrices],
        "min_alpha": float(min_alpha), "rel_tol": float(rel_tol), "max_iter": int(max_iter),
        "margin": float(margin),
    }
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def _path(key: str) -> Path:
    return cache_dir() / f"lmi-{key}.json"


def load(key: str, n: int) -> Solution | None:
    """The entry stored under ``key`` for an ``n`` x ``n`` P, or None when there is none, it
    is malformed, or its stored digest is not ``key``.  Not yet checked: the caller checks P."""
    try:
        doc: Any = json.loads(_path(key).read_text())
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    try:
        if not isinstance(doc, dict) or doc.get("digest") != key or doc.get("format") != FORMAT:
            return None
        P = np.array(doc["P"], dtype=float)
        alpha = doc["alpha"]
        iterations = doc["iterations"]
        if P.shape != (n, n) or isinstance(alpha, bool) or not isinstance(alpha, float) \
                or isinstance(iterations, bool) or not isinstance(iterations, int):
            return None
        return Solution(float(alpha), P, int(iterations))
    except (KeyError, TypeError, ValueError, OverflowError):
        return None


def store(key: str, solution: Solution) -> bool:
    """Write the entry atomically; False (silently) when the cache is not writable."""
    doc = {"format": FORMAT, "digest": key, "alpha": float(solution.alpha),
           "P": np.asarray(solution.P, dtype=float).tolist(),
           "iterations": int(solution.iterations)}
    try:
        d = cache_dir()
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
    except OSError:
        return False
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps(doc, sort_keys=True, allow_nan=False))
        os.replace(tmp, _path(key))
        return True
    except (OSError, ValueError):
        try:
            os.unlink(tmp)              # no half-written entry left behind (disk full)
        except OSError:
            pass
        return False


def forget(key: str) -> None:
    """Remove an entry (one the independent checker rejected)."""
    try:
        _path(key).unlink()
    except OSError:
        pass
