"""A small, optional on-disk cache of computed tubes, keyed by the spec digest.

Location: $HYBRIDVERIFY_CACHE, else $XDG_CACHE_HOME/hybridverify/reach, else
~/.cache/hybridverify/reach.  Every failure (unwritable, corrupt, stale) falls back to
recomputing: the cache is never needed for a correct answer.

A cache is an input too (docs/reach.md, "Inputs at the edges"): a file's name says nothing about
what it holds.  Each cached document carries the digest of the spec it was computed from
(``"digest"``); ``load`` returns a document only when that digest equals the one asked for, and
the tube layer then checks the document's spec against it again (reach/tube.py
``compute_tube``), so a file of another spec copied under this digest is recomputed, never used.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any

from hybridverify.cache_paths import cache_root


def cache_dir() -> Path:
    """The directory used for cached tubes (may not exist): :func:`hybridverify.cache_paths.
    cache_root`."""
    return cache_root()


def load(digest: str) -> dict[str, Any] | None:
    """The cached document for a digest, or None when there is none, it is not a JSON object,
    or the digest stored inside it is not ``digest`` (a file copied or renamed into place)."""
    try:
        doc = json.loads((cache_dir() / f"{digest}.json").read_text())
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    if not isinstance(doc, dict) or doc.get("digest") != digest:
        return None
    return doc


def store(digest: str, document: dict[str, Any]) -> bool:
    """Write ``document`` (whose ``"digest"`` must be ``digest``) atomically; False (silently)
    when the cache is not writable, or the document is of another digest."""
    if document.get("digest") != digest:
        return False
    try:
        d = cache_dir()
        d.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=d, suffix=".tmp")
        with os.fdopen(fd, "w") as fh:
            fh.write(json.dumps(document, sort_keys=True))
        os.replace(tmp, d / f"{digest}.json")
        return True
    except OSError:
        return False
