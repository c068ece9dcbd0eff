"""A tube claim is the tube of the case that uses it: its case keys tied to the case's data.

Syntax:   items = tube_case_items(doc, base_dirs)     # one ClaimReport per "tube.case<key>"
Rule (docs/certificates.md, "reach_tube", "Tied to its cases"): property ``tube.case<key>``
says that case <key> flies through the named ``reach_tube`` claims.  Each such claim's spec
states the case keys of its reach problem (check/tubes.py: the scenario's, which the tube
checker range-checks only), and here they are tied to the case: the case is the ``[[case]]``
of the hashed automaton file (``number`` or ``name`` = key; read only when its sha256 is the
certificate's, checker/input_files.py), and its data give
* the nominal current [ucx, vcy]: the case's ``current`` in the ROV frame at the start (the ROV
  starts at heading 0 in every case, Table 6.1, so its first two entries);
* the ROV surge: the case's ``rov_surge``;
* the LAUV's surge through the water on the final approach:
  U = sqrt((final_surge - ucx)^2 + vcy^2), crabbing into the drift (check/tubes.py).
The claim's spec and model must state these numbers (to 1e-12 relative).  The defaults of the
three data keys are the checker's own copy of the case format (sim/docking_system.py,
``CaseData``); a change there that the checker is not told of makes verify fail, never pass.
A tube claim re-pointed at a case with another current fails here even when every hash and
verdict was recomputed to match.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from hybridverify.certificates.checker.input_files import hashed_toml
from hybridverify.certificates.checker.report import ClaimReport

PREFIX = "tube.case"
#: the case format's defaults of the data a tube depends on (the checker's own copy)
CASE_DEFAULTS = {"current": [0.0, 0.0, 0.0], "final_surge": 1.0, "rov_surge": 0.0}
REL = 1e-12


def _close(a: Any, b: float) -> bool:
    return (isinstance(a, (int, float)) and not isinstance(a, bool)
            and abs(float(a) - b) <= REL * max(1.0, abs(float(a)), abs(b)))


def _case(toml: dict, key: str) -> dict | None:
    for case in toml.get("case", []) if isinstance(toml.get("case"), list) else []:
        # the issuer's key: the number, else the name (never "None" for a missing number)
        if isinstance(case, dict) and str(case["number"] if case.get("number") is not None
                                          else case.get("name")) == key:
            return case
    return None


def case_tube_keys(case: dict) -> dict[str, Any]:
    """The nominal current, ROV surge and LAUV surge a case's tube must have (module
    docstring)."""
    data = {**CASE_DEFAULTS, **(case.get("data") or {})}
    current = [float(v) for v in data["current"]]
    if len(current) != 3 or not all(math.isfinite(v) for v in current):
        raise ValueError("a case's current must be three finite numbers")
    ucx, vcy = current[0], current[1]
    final = float(data["final_surge"])
    return {"current_nominal": [ucx, vcy], "rov_surge": float(data["rov_surge"]),
            "surge": math.hypot(final - ucx, vcy)}


def tie_problems(claim_data: dict, want: dict[str, Any], key: str) -> list[str]:
    """Where a tube claim's spec or model differs from case ``key``'s keys ``want``."""
    spec, model = claim_data["spec"], claim_data["model"]
    stated = {
        "current_nominal": [("spec current.nominal", spec["current"]["nominal"]),
                            ("model current_nominal", model["current_nominal"])],
        "rov_surge": [("spec model.rov_surge", spec["model"]["rov_surge"]),
                      ("model rov_surge", model["rov_surge"])],
        "surge": [("spec model.surge", spec["model"]["surge"]),
                  ("model surge", model["surge"])],
    }
    out = []
    for name, places in stated.items():
        for where, value in places:
            if isinstance(want[name], list):
                ok = (isinstance(value, list) and len(value) == len(want[name])
                      and all(_close(v, w) for v, w in zip(value, want[name])))
            else:
                ok = _close(value, want[name])
            if not ok:
                out.append(f"{where} = {value!r}, case {key} gives {want[name]!r}")
    return out


def tube_case_items(doc: dict, base_dirs: list[Path] | tuple) -> list[ClaimReport]:
    """One item per property ``tube.case<key>`` resting on ``reach_tube`` claims."""
    claims = {c["id"]: c for c in doc["claims"]}
    items = []
    toml = why = None
    for name, prop in sorted(doc["properties"].items()):
        tubes = [claims[r] for r in prop["claims"] if claims[r]["kind"] == "reach_tube"]
        if not name.startswith(PREFIX) or not tubes:
            continue
        key = name[len(PREFIX):]
        if toml is None and why is None:
            item = doc["inputs"]["automaton"]
            toml, why = (None, "the certificate hashes no automaton") if item is None else \
                hashed_toml(item, base_dirs)
        problems: list[str] = []
        if toml is None:
            problems.append(f"cannot tie the tube to case {key}: {why}")
        elif (case := _case(toml, key)) is None:
            problems.append(f"the automaton file has no case {key}")
        else:
            try:
                want = case_tube_keys(case)
                for c in tubes:
                    problems += [f"{c['id']}: {p}" for p in tie_problems(c["data"], want, key)]
            except (KeyError, TypeError, ValueError) as exc:
                problems.append(f"case {key} cannot be tied: {type(exc).__name__}: {exc}")
        items.append(ClaimReport(f"case_data:{name}", "tube_case", not problems,
                                 tuple(problems)))
    return items
