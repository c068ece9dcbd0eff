"""A small, optional on-disk cache of computed tubes, keyed by the spec digest.

Location: $HYBRIDVERIFY_CACHE, else $XDG_CACHE_HOME/hybridverify/reach, else
~/.cache/hybridverify/reach.  Every failure (unwritable, corrupt, stale) falls back to
recomputing: the cache is never needed for a correct answer, and membership is always
recomputed from the spec (only evidence and slices are reused).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def cache_dir() -> Path:
    """The directory used for cached tubes (may not exist)."""
    env = os.environ.get("HYBRIDVERIFY_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hybridverify" / "reach"


def load(digest: str) -> str | None:
    """The cached JSON text for a digest, or None."""
    try:
        return (cache_dir() / f"{digest}.json").read_text()
    except (OSError, UnicodeDecodeError):
        return None


def store(digest: str, text: str) -> bool:
    """Write atomically; False (silently) when the cache is not writable."""
    try:
        d = cache_dir()
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.replace(tmp, d / f"{digest}.json")
        return True
    except OSError:
        return False
