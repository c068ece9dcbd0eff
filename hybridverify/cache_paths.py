"""Where hybridverify keeps what it computes once and reuses: tubes and compiled functions.

$HYBRIDVERIFY_CACHE, else $XDG_CACHE_HOME/hybridverify/reach, else ~/.cache/hybridverify/reach
(the tube cache, ``hybridverify.reach.cache``); compiled simulation functions go in its
``native`` subdirectory (``hybridverify.sim.native``).  Nothing here is needed for a correct
answer: every reader falls back to computing.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path:
    """The cache directory (may not exist)."""
    env = os.environ.get("HYBRIDVERIFY_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hybridverify" / "reach"
