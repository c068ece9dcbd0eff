"""The checker's own derivation of a certificate's ``scope``: what its verdicts cover.

Syntax:   problems = scope_problems(doc, base_dirs)
Rule (docs/certificates.md, "Scope"): the verdicts cover the cases of the trace claims (one
simulated run each) and the formal claims (every other claim), each about its stated model;
never the operating envelope (``[envelope]``) of the automaton file, which ``certify`` does not
search (no claim kind covers an envelope).  The checker derives the whole scope, the statement
word for word, from the document's claims and the hashed automaton file (its ``[envelope]``
table, canonical JSON, sha256) and compares it with the stored one: a scope saying the envelope
is covered, naming another envelope or leaving it out does not verify.  The issuer
(certificates/scope.py) writes the same; the wording is copied here on purpose, so that a change
there the checker is not told of makes verify fail, never pass.  When the automaton file is
missing or changed, its input item fails already (core.py) and the envelope is not compared.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hybridverify.certificates.checker.canonical import canonical, sha256
from hybridverify.certificates.checker.input_files import hashed_toml

SCOPE_KEYS = {"cases", "formal_claims", "envelope", "statement"}
ENVELOPE_KEYS = {"covered", "sha256", "claim", "base_case", "runs"}


def _envelope(table: dict) -> dict[str, Any]:
    return {"covered": False, "sha256": sha256(canonical(table)), "claim": table.get("claim"),
            "base_case": table.get("base_case"), "runs": table.get("runs")}


def _statement(cases: list[str], formal: dict[str, int], envelope: dict | None,
               automaton: bool) -> str:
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


def scope_problems(doc: dict, base_dirs: list[Path] | tuple) -> list[str]:
    """What is wrong with the stored scope (empty when it is the checker's own)."""
    stored = doc["scope"]
    cases = [str(c["data"].get("case")) for c in doc["claims"] if c["kind"] == "trace"]
    formal: dict[str, int] = {}
    for c in doc["claims"]:
        if c["kind"] != "trace":
            formal[c["kind"]] = formal.get(c["kind"], 0) + 1
    item = doc["inputs"]["automaton"]
    out = []
    env = stored.get("envelope")
    if env is not None and not (isinstance(env, dict) and env.get("covered") is False):
        out.append("the scope says the operating envelope is covered: no certificate covers "
                   "it (certify does not search it)")
    envelope = None
    if item is not None:
        toml, _ = hashed_toml(item, base_dirs)
        if toml is None:       # missing or changed: the input item fails (core.py)
            envelope = env
        elif isinstance(toml.get("envelope"), dict):
            try:
                envelope = _envelope(toml["envelope"])
            except (TypeError, ValueError) as exc:   # a TOML date, say: not canonical JSON
                return out + [f"the automaton's [envelope] cannot be hashed: {exc}"]
    want = {"cases": cases, "formal_claims": dict(sorted(formal.items())), "envelope": envelope,
            "statement": _statement(cases, formal, envelope, item is not None)}
    for key in ("cases", "formal_claims", "envelope", "statement"):
        if stored.get(key) != want[key]:
            out.append(f"scope {key}: stored {stored.get(key)!r}, re-derived {want[key]!r}")
    return out
