"""The trusted core: read a certificate, recompute every hash, re-check every claim.

Order of checks: the document's structure (a malformed document raises
:class:`MalformedCertificate`, exit 2); the document hash; the input hashes (package version,
vehicle parameters, input files found next to the certificate or in the working directory);
each claim with the checker registered for its kind (an unknown kind fails); the claim's
stored verdict against the re-derived one (status exactly, margin to 1e-9 relative); each
property's verdict against the combination of its claims' verdicts; the scope (what the
verdicts cover, checker/scope.py) against the one the checker derives; the case keys of
every tube claim a case uses against that case's data (checker/tube_cases.py).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify.certificates.checker import claim_kinds
from hybridverify.certificates.checker.canonical import body_hash, canonical, sha256
from hybridverify.certificates.checker.input_files import find_input
from hybridverify.certificates.checker.models import vehicle_from
from hybridverify.certificates.checker.report import (ClaimReport, Derived, MalformedCertificate,
                                                      VerifyReport)
from hybridverify.certificates.checker.scope import ENVELOPE_KEYS, SCOPE_KEYS, scope_problems
from hybridverify.certificates.checker.tube_cases import tube_case_items

FORMAT = "hybridverify-certificate"
VERSION = 2
TOP_KEYS = {"format", "version", "inputs", "claims", "properties", "scope", "sha256"}
# The checker's own spelling of hybridverify.verdicts.Status, and below its own copy of the
# Kleene combination: the trusted core imports nothing of the code it checks
# (docs/certificates.md, "Verify"); tests/test_verdicts.py checks that the two agree.
STATUSES = ("holds", "violated", "unknown")


def _require(cond: bool, msg: str) -> None:
    if not cond:
        raise MalformedCertificate(msg)


def _verdict(v: Any, where: str) -> dict:
    _require(isinstance(v, dict) and set(v) == {"status", "margin", "reason", "details"},
             f"{where}: a verdict needs exactly status, margin, reason, details")
    _require(v["status"] in STATUSES, f"{where}: verdict status must be one of {STATUSES}")
    m = v["margin"]
    _require(m is None or (isinstance(m, (int, float)) and not isinstance(m, bool)
                           and math.isfinite(m)), f"{where}: margin must be a number or null")
    return v


def validate_structure(doc: Any) -> None:
    """Raise MalformedCertificate unless ``doc`` has the certificate layout."""
    _require(isinstance(doc, dict), "a certificate must be a JSON object")
    _require(doc.get("format") == FORMAT, f"not a {FORMAT} document")
    _require(doc.get("version") == VERSION,   # first: an older file lacks newer keys
             f"unsupported certificate version {doc.get('version')!r}")
    keys = set(doc)
    missing = TOP_KEYS - keys
    extra = keys - TOP_KEYS - {"unhashed"}
    _require(not missing, f"missing top-level keys: {sorted(missing)}")
    _require(not extra, f"unknown top-level keys: {sorted(extra)}")
    _require(isinstance(doc["sha256"], str), "sha256 must be a string")
    inputs = doc["inputs"]
    _require(isinstance(inputs, dict) and set(inputs) == {"package_version", "vehicle",
                                                          "automaton", "reach_spec"},
             "inputs must hold package_version, vehicle, automaton, reach_spec")
    _require(isinstance(inputs["vehicle"], dict)
             and isinstance(inputs["vehicle"].get("parameters"), dict),
             "inputs.vehicle.parameters missing")
    claims = doc["claims"]
    _require(isinstance(claims, list), "claims must be a list")
    seen = set()
    for i, c in enumerate(claims):
        _require(isinstance(c, dict) and set(c) == {"id", "kind", "data", "verdict"},
                 f"claim {i} needs exactly id, kind, data, verdict")
        _require(isinstance(c["id"], str) and isinstance(c["kind"], str),
                 f"claim {i}: id and kind must be strings")
        _require(c["id"] not in seen, f"duplicate claim id {c['id']}")
        seen.add(c["id"])
        _require(isinstance(c["data"], dict), f"claim {c['id']}: data must be an object")
        _verdict(c["verdict"], f"claim {c['id']}")
    props = doc["properties"]
    _require(isinstance(props, dict), "properties must be an object")
    for name, p in props.items():
        _require(isinstance(p, dict) and set(p) == {"claims", "verdict"},
                 f"property {name} needs exactly claims, verdict")
        _require(isinstance(p["claims"], list) and all(r in seen for r in p["claims"]),
                 f"property {name} names unknown claims")
        _verdict(p["verdict"], f"property {name}")
    scope = doc["scope"]
    _require(isinstance(scope, dict) and set(scope) == SCOPE_KEYS,
             f"scope needs exactly {sorted(SCOPE_KEYS)}")
    env = scope["envelope"]
    _require(env is None or (isinstance(env, dict) and set(env) == ENVELOPE_KEYS),
             f"scope.envelope must be null or hold exactly {sorted(ENVELOPE_KEYS)}")
    _require(isinstance(scope["statement"], str), "scope.statement must be a string")


def _margin_matches(stored: float | None, derived: float | None) -> bool:
    if stored is None or derived is None:
        return stored is None and derived is None
    return abs(stored - derived) <= 1e-9 * (1.0 + abs(derived))


def _combine(statuses: list[str], margins: list[float | None]) -> tuple[str, float | None]:
    if not statuses:
        return "unknown", None
    ms = [m for m in margins if m is not None]
    if "violated" in statuses:
        s = "violated"
    elif all(x == "holds" for x in statuses):
        s = "holds"
    else:
        s = "unknown"
    return s, (min(ms) if ms else None)


def _input_items(doc: dict, base_dirs: list[Path]) -> list[ClaimReport]:
    out = []
    inputs = doc["inputs"]
    pv = inputs["package_version"]
    ok = isinstance(pv, dict) and isinstance(pv.get("value"), str) and \
        sha256(pv["value"].encode("utf-8")) == pv.get("sha256")
    out.append(ClaimReport("inputs.package_version", "input", ok,
                           () if ok else ("package version hash mismatch",)))
    veh = inputs["vehicle"]
    ok = sha256(canonical(veh["parameters"])) == veh.get("sha256")
    out.append(ClaimReport("inputs.vehicle", "input", ok,
                           () if ok else ("vehicle parameter hash mismatch",)))
    for key in ("automaton", "reach_spec"):
        item = inputs[key]
        if item is None:
            continue
        if not (isinstance(item, dict) and isinstance(item.get("path"), str)):
            out.append(ClaimReport(f"inputs.{key}", "input", False, ("bad input record",)))
            continue
        found = find_input(item, base_dirs)
        if found is None:
            out.append(ClaimReport(f"inputs.{key}", "input", False,
                                   (f"input file {item['path']} not found",)))
            continue
        ok = sha256(found.read_bytes()) == item.get("sha256")
        out.append(ClaimReport(f"inputs.{key}", "input", ok,
                               () if ok else (f"{item['path']} changed since issuing",)))
    return out


def verify_document(doc: Any, *, path: str = "<certificate>",
                    base_dirs: list[Path] | None = None) -> VerifyReport:
    """Re-check a parsed certificate."""
    validate_structure(doc)
    items: list[ClaimReport] = []
    ok = body_hash(doc) == doc["sha256"]
    items.append(ClaimReport("sha256", "document", ok,
                             () if ok else ("document hash mismatch: the file was edited",)))
    items += _input_items(doc, base_dirs or [Path.cwd()])
    problems = scope_problems(doc, base_dirs or [Path.cwd()])
    items.append(ClaimReport("scope", "scope", not problems, tuple(problems)))
    try:
        vehicle = vehicle_from(doc["inputs"]["vehicle"]["parameters"])
    except (TypeError, ValueError) as exc:
        items.append(ClaimReport("inputs.vehicle", "input", False,
                                 (f"bad vehicle parameters: {exc}",)))
        return VerifyReport(path, tuple(items), doc["scope"]["statement"])
    derived: dict[str, Derived] = {}
    for c in doc["claims"]:
        stored = c["verdict"]
        fn = claim_kinds.get(c["kind"])
        if fn is None:
            items.append(ClaimReport(c["id"], c["kind"], False,
                                     (f"no checker registered for claim kind {c['kind']!r}",),
                                     stored["status"]))
            continue
        seed = int(sha256(canonical(c))[:12], 16)
        ctx = claim_kinds.Context(vehicle, seed, c["id"], doc["inputs"],
                               tuple(base_dirs or [Path.cwd()]))
        try:
            d = fn(c["data"], ctx)
        except (KeyError, TypeError, ValueError, IndexError, AttributeError, OverflowError,
                ZeroDivisionError, RuntimeError, np.linalg.LinAlgError) as exc:
            items.append(ClaimReport(c["id"], c["kind"], False,
                                     (f"claim data cannot be checked: {type(exc).__name__}: "
                                      f"{exc}",), stored["status"]))
            continue
        derived[c["id"]] = d
        problems = list(d.problems)
        if stored["details"]:
            problems.append("stored verdict details must be empty (data holds the claim)")
        if d.status != stored["status"]:
            problems.append(f"stored verdict {stored['status']!r}, re-derived {d.status!r}")
        elif not _margin_matches(stored["margin"], d.margin):
            problems.append(f"stored margin {stored['margin']!r}, re-derived {d.margin!r}")
        items.append(ClaimReport(c["id"], c["kind"], not problems, tuple(problems),
                                 stored["status"], d.status))
    for name, p in doc["properties"].items():
        parts = [derived.get(r) for r in p["claims"]]
        if any(x is None for x in parts):
            items.append(ClaimReport(f"property:{name}", "property", False,
                                     ("rests on a claim that could not be checked",)))
            continue
        st, m = _combine([x.status for x in parts], [x.margin for x in parts])
        v = p["verdict"]
        ok = st == v["status"] and _margin_matches(v["margin"], m) and not v["details"]
        items.append(ClaimReport(f"property:{name}", "property", ok,
                                 () if ok else (f"stored {v['status']!r}, re-derived {st!r}",),
                                 v["status"], st))
    items += tube_case_items(doc, base_dirs or [Path.cwd()])
    return VerifyReport(path, tuple(items), doc["scope"]["statement"])


def _no_constants(name: str) -> Any:
    raise ValueError(f"{name} is not allowed in a certificate")


def verify_bytes(data: bytes, *, path: str = "<certificate>",
                 base_dirs: list[Path] | None = None) -> VerifyReport:
    try:
        doc = json.loads(data.decode("utf-8"), parse_constant=_no_constants)
    except (UnicodeDecodeError, ValueError) as exc:
        raise MalformedCertificate(f"not valid JSON: {exc}") from exc
    return verify_document(doc, path=path, base_dirs=base_dirs)


def check_file(path: str | Path, input_dirs: tuple[str | Path, ...] = ()) -> VerifyReport:
    """Read and re-check a certificate file; inputs are looked up beside it, then in each of
    ``input_dirs``, then in cwd (input_files.find_input)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise MalformedCertificate(f"cannot read {p}: {exc.strerror}") from exc
    return verify_bytes(data, path=str(p),
                        base_dirs=[p.resolve().parent, *map(Path, input_dirs), Path.cwd()])
