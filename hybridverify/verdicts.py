"""The verdict vocabulary of every layer: :class:`Status`, its one Kleene :func:`combine`, and
the :class:`Verdict` record (a status with its margin, reason and details).

Three values (docs/automata-format.md, "Properties"; docs/certificates.md): ``holds`` (within
what the reason and the evidence say is covered), ``violated`` (a counterexample was found) and
``unknown`` (the method could not decide; the reason says why).  An ``unknown`` is never
rounded up to ``holds``.

What a verdict rests on is its :class:`Evidence` (docs/check.md, "Evidence"): ``proof`` (a
certificate about a stated model: tube, LMIs, sliding conditions), ``search`` (an envelope
searched with no counterexample found in N runs: evidence, not proof) or ``trace`` (one
sampled run).  A ``holds`` resting on ``search`` or ``trace`` is never a proof.

Naming rule, the same in every layer: an attribute called ``status`` holds a :class:`Status`;
an attribute called ``verdict`` holds a :class:`Verdict` record.  JSON keys are a file format and
keep their historical names (``"verdict": "holds"`` in report.json and campaign rows).

``Status`` is a :class:`enum.StrEnum`: a member *is* its word, so JSON output, certificate bytes,
CSV cells and comparisons with plain strings (``status == "holds"``) are unchanged.

This module is a leaf (stdlib only).  The trusted certificate checker
(:mod:`hybridverify.certificates.checker`) deliberately keeps its own copy of the three words
and of the combination rule, so that it stays independent of the code it checks
(docs/certificates.md, "Verify"); ``tests/test_verdicts.py`` checks that the two agree.
"""

from __future__ import annotations

import enum
import json
import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

from hybridverify.errors import InputError, did_you_mean

__all__ = ["Status", "Evidence", "EVIDENCE_MEANING", "combine", "parse_status", "Verdict",
           "combine_verdicts", "to_jsonable"]


class Status(enum.StrEnum):
    """The three-valued outcome of a check, ordered violated < unknown < holds."""

    HOLDS = "holds"
    VIOLATED = "violated"
    UNKNOWN = "unknown"


class Evidence(enum.StrEnum):
    """What a verdict rests on (docs/check.md, "Evidence"); kept apart, never merged."""

    PROOF = "proof"       # a certificate about a stated model (tube, LMIs, sliding conditions)
    SEARCH = "search"     # an envelope searched: no counterexample in N runs (not a proof)
    TRACE = "trace"       # one sampled run (a case)


#: One line per kind of evidence, for reports: what a ``holds`` resting on it means.
EVIDENCE_MEANING: dict[Evidence, str] = {
    Evidence.PROOF: "a proof about its stated model (the model's assumptions are its scope)",
    Evidence.SEARCH: "evidence, not proof: no counterexample found in the runs searched; "
                     "points between them were not checked",
    Evidence.TRACE: "one sampled run of one case",
}


_WORDS: tuple[str, ...] = tuple(s.value for s in Status)
# Kleene order, false < unknown < true (docs/automata-format.md, "Properties")
_RANK = {Status.VIOLATED: 0, Status.UNKNOWN: 1, Status.HOLDS: 2}


def combine(statuses: Iterable[str]) -> Status:
    """The Kleene conjunction of ``statuses``: violated if any is violated, else unknown if any
    is unknown, else holds (the minimum in violated < unknown < holds).

    An empty list gives ``HOLDS``, the identity of the conjunction (nothing is violated and
    nothing is undecided).  Callers for which "no evidence" must not count as proof, such as
    a certificate property with no claims, test for emptiness first (:func:`combine_verdicts`
    gives ``UNKNOWN`` then).  A word outside the three raises ``ValueError``: a typo never
    combines to ``holds``.
    """
    worst = Status.HOLDS
    for s in statuses:
        status = Status(s)
        if _RANK[status] < _RANK[worst]:
            worst = status
    return worst


def parse_status(text: Any, *, where: str, file: str | None = None) -> Status:
    """The :class:`Status` named by a data-file value, or an :class:`InputError` located at
    ``where`` (and ``file``) that suggests the closest word."""
    if not isinstance(text, str):
        raise InputError(f"a verdict must be a string, got {type(text).__name__} {text!r}",
                         file=file, location=where, hint="one of " + ", ".join(_WORDS))
    try:
        return Status(text)
    except ValueError:
        raise InputError(f"unknown verdict `{text}`", file=file, location=where,
                         hint=did_you_mean(text, _WORDS) or "one of " + ", ".join(_WORDS)
                         ) from None


def to_jsonable(value: Any) -> Any:
    """``value`` with JSON types only: tuples as lists, numpy arrays and scalars (anything
    with ``tolist()``) as lists and numbers, a :class:`Status` as its plain word; finite floats
    only (JSON has no NaN), so the bytes are deterministic."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, bool):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        x = float(value)
        if not math.isfinite(x):
            raise ValueError(f"non-finite number {x} cannot be stored in JSON")
        return x
    if value is None:
        return None
    if isinstance(value, str):
        return str(value)
    if hasattr(value, "tolist"):          # numpy arrays and scalars, without importing numpy
        return to_jsonable(value.tolist())
    raise TypeError(f"cannot store {type(value).__name__} in a verdict or certificate")


@dataclass(frozen=True)
class Verdict:
    """The outcome of one check: ``status``, a signed ``margin`` (positive: how much room is
    left), a human-readable ``reason``, JSON-able ``details`` (a counterexample: state,
    time, parameter point) and, when stated, the :class:`Evidence` it rests on (None: not
    stated, as in the certificate claims, whose kind says it; ``to_dict`` then leaves the key
    out, so certificate bytes do not change)."""

    status: Status
    margin: float | None
    reason: str
    details: dict = field(default_factory=dict, hash=False)
    evidence: Evidence | None = None

    def __post_init__(self) -> None:
        try:
            object.__setattr__(self, "status", Status(self.status))
        except ValueError:
            raise ValueError(f"verdict status must be one of {_WORDS}, "
                             f"got {self.status!r}") from None
        if self.margin is not None:
            m = float(self.margin)
            if not math.isfinite(m):
                raise ValueError(f"verdict margin must be finite or None, got {m}")
            object.__setattr__(self, "margin", m)
        if not isinstance(self.reason, str):
            raise TypeError("verdict reason must be a string")
        object.__setattr__(self, "details", to_jsonable(dict(self.details)))
        if self.evidence is not None:
            try:
                object.__setattr__(self, "evidence", Evidence(self.evidence))
            except ValueError:
                raise ValueError("verdict evidence must be one of "
                                 f"{tuple(e.value for e in Evidence)}, got {self.evidence!r}"
                                 ) from None

    @property
    def holds(self) -> bool:
        return self.status is Status.HOLDS

    def to_dict(self) -> dict:
        out = {"status": self.status.value, "margin": self.margin, "reason": self.reason,
               "details": self.details}
        if self.evidence is not None:
            out["evidence"] = self.evidence.value
        return out

    @classmethod
    def from_dict(cls, data: dict) -> "Verdict":
        if not isinstance(data, dict):
            raise ValueError("a verdict must be a JSON object")
        keys = {"status", "margin", "reason", "details", "evidence"}
        extra = set(data) - keys
        if extra or "status" not in data:
            raise ValueError(f"bad verdict keys: {sorted(extra) or 'missing status'}")
        return cls(status=data["status"], margin=data.get("margin"),
                   reason=data.get("reason", ""), details=data.get("details", {}) or {},
                   evidence=data.get("evidence"))

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), sort_keys=True, allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> "Verdict":
        return cls.from_dict(json.loads(text))


def combine_verdicts(verdicts: Sequence[Verdict], reason: str = "") -> Verdict:
    """A property's verdict from the verdicts of the claims it rests on.

    The status is :func:`combine` of theirs; the margin is the smallest margin among the
    claims that have one.  No claims give ``UNKNOWN`` ("no claims support this property"):
    a property with no evidence is not proved.
    """
    if not verdicts:
        return Verdict(Status.UNKNOWN, None, reason or "no claims support this property")
    margins = [v.margin for v in verdicts if v.margin is not None]
    margin = min(margins) if margins else None
    statuses = [v.status for v in verdicts]
    status = combine(statuses)
    return Verdict(status, margin, reason or f"{statuses.count(status)} of {len(statuses)} "
                   f"claims {status}")
