"""What a certificate's verdicts cover, stated in the certificate: its ``scope``.

Syntax:   scope = certificate_scope(claims, automaton_toml)   # claims: stored claim dicts
Why (docs/certificates.md, "Scope"): ``certify`` issues the cases (one trace claim each) and
the formal claims (LMIs, sliding, matching, attainability, reach tubes), each about its stated
model.  It does not run the envelope search of ``check`` (docs/check.md), so a certificate
whose properties hold says nothing about the operating envelope the automaton file declares,
where ``check`` may find a counterexample (problem 4 over its envelope).  The scope says so in
the hashed body:

* ``cases``: the case keys of the trace claims, in claim order: the runs the verdicts cover;
* ``formal_claims``: the number of the other claims by kind;
* ``envelope``: null when the automaton declares no ``[envelope]`` (or there is no
  automaton), else ``covered: false`` with the table's sha256 (of its canonical JSON as TOML
  parses it), its ``claim``, ``base_case`` and ``runs``: which envelope it is silent about;
* ``statement``: the same in one paragraph, which ``verify`` prints.

The trusted checker re-derives all of it from the claims and the hashed automaton file with its
own code and wording (``checker/scope.py``); a scope that says more (the envelope covered, or
another envelope) does not verify.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from typing import Any

TRACE_KIND = "trace"


def envelope_summary(table: Mapping[str, Any]) -> dict[str, Any]:
    """Which ``[envelope]`` this is (sha256 of its canonical JSON, its claim, base case and
    runs), and that the certificate does not cover it."""
    body = json.dumps(table, sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False).encode("ascii")
    return {"covered": False, "sha256": hashlib.sha256(body).hexdigest(),
            "claim": table.get("claim"), "base_case": table.get("base_case"),
            "runs": table.get("runs")}


def scope_statement(cases: Sequence[str], formal: Mapping[str, int],
                    envelope: Mapping[str, Any] | None, automaton: bool) -> str:
    """The scope in words (the checker writes the same words on its own)."""
    n = sum(formal.values())
    kinds = ", ".join(f"{k} {v}" for k, v in sorted(formal.items())) or "none"
    listed = (f"its {len(cases)} listed case{'s' if len(cases) != 1 else ''} "
              f"({', '.join(cases)}: one simulated run each)" if cases else "no case")
    text = (f"The verdicts of this certificate cover {listed} and its {n} formal "
            f"claim{'s' if n != 1 else ''} ({kinds}), each about its stated model.")
    if envelope is not None:
        text += (" They do not cover the operating envelope declared in the automaton file "
                 f"([envelope], sha256 {envelope['sha256']}, base case "
                 f"{envelope['base_case']}, claim: {envelope['claim']!r}): certify does not "
                 "search it; `hybridverify check` does, and what it finds there is search "
                 "evidence, not part of this certificate.")
    elif automaton:
        text += " The automaton file declares no operating envelope."
    else:
        text += " It names no automaton: no cases and no operating envelope."
    return text


def certificate_scope(claims: Sequence[Mapping[str, Any]],
                      automaton_toml: Mapping[str, Any] | None) -> dict[str, Any]:
    """The ``scope`` of a certificate with these stored ``claims`` (in document order) and
    this parsed automaton file (None: the certificate names no automaton)."""
    cases = [str(c["data"]["case"]) for c in claims if c["kind"] == TRACE_KIND]
    formal: dict[str, int] = {}
    for c in claims:
        if c["kind"] != TRACE_KIND:
            formal[c["kind"]] = formal.get(c["kind"], 0) + 1
    table = None if automaton_toml is None else automaton_toml.get("envelope")
    envelope = envelope_summary(table) if isinstance(table, Mapping) else None
    return {"cases": cases, "formal_claims": dict(sorted(formal.items())), "envelope": envelope,
            "statement": scope_statement(cases, formal, envelope, automaton_toml is not None)}
