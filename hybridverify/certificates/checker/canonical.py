"""Canonical JSON bytes and sha256, written again here so the checker shares no code with the
issuer (the format is the spec: sorted keys, "," and ":" separators, ASCII, no NaN)."""

from __future__ import annotations

import hashlib
import json
from typing import Any


def canonical(obj: Any) -> bytes:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False).encode("ascii")


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def body_hash(doc: dict) -> str:
    """sha256 of the document without "sha256" and "unhashed"."""
    return sha256(canonical({k: v for k, v in doc.items() if k not in ("sha256", "unhashed")}))
