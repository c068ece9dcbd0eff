"""The three-valued verdict of every certificate check (DESIGN.md, "Verdicts are three-valued").

``holds``: the check proved the property (within what its ``reason`` says it covers).
``violated``: a counterexample was found; ``details`` carries it (state, time, parameter point).
``unknown``: the method could not decide; ``reason`` says why.  Never rounded up to ``holds``.

Verdicts serialize to plain JSON (``to_dict``/``to_json``) and back (``from_dict``/``from_json``):
numpy arrays and scalars in ``details`` become lists and floats, non-finite floats are refused
(JSON has no NaN), so the bytes are deterministic.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

Status = Literal["holds", "violated", "unknown"]
STATUSES: tuple[str, ...] = ("holds", "violated", "unknown")


def to_jsonable(value: Any) -> Any:
    """``value`` with numpy arrays, scalars and tuples as JSON types (finite floats only)."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        x = float(value)
        if not math.isfinite(x):
            raise ValueError(f"non-finite number {x} cannot be stored in JSON")
        return x
    if value is None or isinstance(value, str):
        return value
    raise TypeError(f"cannot store {type(value).__name__} in a verdict or certificate")


@dataclass(frozen=True)
class Verdict:
    """Outcome of one check: ``status``, a signed ``margin`` (positive: how much room is left),
    a human-readable ``reason`` and JSON-able ``details``."""

    status: Status
    margin: float | None
    reason: str
    details: dict = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        if self.status not in STATUSES:
            raise ValueError(f"verdict status must be one of {STATUSES}, got {self.status!r}")
        if self.margin is not None:
            m = float(self.margin)
            if not math.isfinite(m):
                raise ValueError(f"verdict margin must be finite or None, got {m}")
            object.__setattr__(self, "margin", m)
        if not isinstance(self.reason, str):
            raise TypeError("verdict reason must be a string")
        object.__setattr__(self, "details", to_jsonable(dict(self.details)))

    @property
    def holds(self) -> bool:
        return self.status == "holds"

    def to_dict(self) -> dict:
        return {"status": self.status, "margin": self.margin, "reason": self.reason,
                "details": self.details}

    @classmethod
    def from_dict(cls, data: dict) -> "Verdict":
        if not isinstance(data, dict):
            raise ValueError("a verdict must be a JSON object")
        keys = {"status", "margin", "reason", "details"}
        extra = set(data) - keys
        if extra or "status" not in data:
            raise ValueError(f"bad verdict keys: {sorted(extra) or 'missing status'}")
        return cls(status=data["status"], margin=data.get("margin"),
                   reason=data.get("reason", ""), details=data.get("details", {}) or {})

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> "Verdict":
        return cls.from_dict(json.loads(text))


def combine(verdicts: list[Verdict], reason: str = "") -> Verdict:
    """A property's verdict from its claims: violated if any is, holds if all do, else unknown.

    The margin is the smallest margin among the claims that have one.
    """
    if not verdicts:
        return Verdict("unknown", None, reason or "no claims support this property")
    margins = [v.margin for v in verdicts if v.margin is not None]
    margin = min(margins) if margins else None
    statuses = [v.status for v in verdicts]
    if "violated" in statuses:
        status: Status = "violated"
    elif all(s == "holds" for s in statuses):
        status = "holds"
    else:
        status = "unknown"
    return Verdict(status, margin, reason or f"{statuses.count(status)} of {len(statuses)} "
                   f"claims {status}")
