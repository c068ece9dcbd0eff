"""The certificate file: claims, their verdicts, property verdicts and the hashes of every input.

Layout (format ``hybridverify-certificate``, version 2: version 1 had no ``scope``)::

    {
      "format": "hybridverify-certificate", "version": 2,
      "inputs": {
        "package_version": {"value": "0.1.0", "sha256": sha256(value)},
        "vehicle": {"parameters": {...LAUV().parameters()...},
                    "sha256": sha256(canonical(parameters))},
        "automaton": {"path": "...", "sha256": "..."} | null,
        "reach_spec": {"path": "...", "sha256": "..."} | null
      },
      "claims": [{"id": "...", "kind": "...", "data": {...}, "verdict": {...}}, ...],
      "properties": {"name": {"claims": [ids], "verdict": {...}}, ...},
      "scope": {"cases", "formal_claims", "envelope", "statement"},   # certificates/scope.py
      "sha256": sha256(canonical(document without "sha256" and "unhashed")),
      "unhashed": {...}            # optional, e.g. timings; not covered by any hash
    }

Canonical bytes: ``json.dumps(obj, sort_keys=True, separators=(",", ":"),
ensure_ascii=True, allow_nan=False)``; floats are written by ``repr`` (shortest round-trip
form), so parsing and re-serializing gives the same bytes.  The file on disk is a pretty
layout of the same data (lists of numbers on one line), deterministic too; the hash never
depends on the layout.

Claim kinds and their issuers (``ISSUERS``; the independent checkers live in
:mod:`hybridverify.certificates.checker`):

* ``lyapunov_lmi``: P, alpha and the vertex matrices of a decay-rate LMI (2.62)-(2.63);
* ``sliding_condition``: the verified box and cells of (2.69) for an autopilot surface;
* ``crosstrack_sliding``: the same for the cross-track surface (5.22)-(5.23);
* ``matching``: B, E and the unmatched part (2.92);
* ``attainability``: eps, w1, w2 series and margins of Theorem 6 (5.48);
* ``reach_tube``: a docking tube's spec, strategy, disturbance terms and certified cells
  (``certificates/tube_claims.py``; docs/certificates.md, "reach_tube");
* other kinds (reach tubes, simulation traces) are added with :func:`register_issuer` here and
  :func:`hybridverify.certificates.checker.register_checker` there.
"""

from __future__ import annotations

import os

import hashlib
import json
import math
import tomllib
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hybridverify import __version__
from hybridverify.certificates.scope import certificate_scope
from hybridverify.errors import InputError
from hybridverify.vehicles.lauv import LAUV
from hybridverify.verdicts import Verdict, combine_verdicts, to_jsonable

if TYPE_CHECKING:
    from hybridverify.control.autopilot import LAUVAutopilot

FORMAT = "hybridverify-certificate"
VERSION = 2


def canonical_bytes(obj: Any) -> bytes:
    """The canonical JSON bytes that hashes are taken over."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=True,
                      allow_nan=False).encode("ascii")


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def file_input(path: str | Path, *, relative_to: str | Path | None = None) -> dict:
    """{"path", "sha256"} of an input file (the path stored relative to ``relative_to``)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read input file: {exc.strerror}", file=str(path)) from exc
    shown = str(p)
    if relative_to is not None:
        try:   # relative, also upwards (../automata/problem5.toml), POSIX separators
            shown = Path(os.path.relpath(p.resolve(), Path(relative_to).resolve())).as_posix()
        except ValueError:   # another drive
            shown = str(p.resolve())
    return {"path": shown, "sha256": sha256_hex(data)}


def automaton_toml(path: str | Path) -> dict:
    """The parsed automaton file (for the certificate's scope: its ``[envelope]``)."""
    try:
        return tomllib.loads(Path(path).read_bytes().decode("utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read input file: {exc.strerror}", file=str(path)) from exc
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"the automaton file is not TOML: {exc}", file=str(path),
                         hint="give the automaton file the problem was loaded from") from exc


def vehicle_input(lauv: LAUV | None = None) -> dict:
    params = (lauv or LAUV()).parameters()
    return {"parameters": params, "sha256": sha256_hex(canonical_bytes(params))}


def version_input(version: str | None = None) -> dict:
    v = __version__ if version is None else version
    return {"value": v, "sha256": sha256_hex(v.encode("utf-8"))}


@dataclass(frozen=True)
class Claim:
    """One claim: a kind, the data its checker re-checks, and the issuer's verdict."""

    id: str
    kind: str
    data: dict
    verdict: Verdict

    def to_dict(self) -> dict:
        """The stored form; the verdict's details are dropped (everything a checker needs
        is in ``data``, and every stored number must be one that a checker re-derives)."""
        v = self.verdict
        return {"id": self.id, "kind": self.kind, "data": to_jsonable(self.data),
                "verdict": {**v.to_dict(), "details": {}}}


# -- issuer registry ---------------------------------------------------------------------------

Issuer = Callable[..., list[Claim]]
ISSUERS: dict[str, Issuer] = {}


def register_issuer(kind: str, issuer: Issuer) -> None:
    """Register the function that issues claims of ``kind`` (it returns a list of Claims)."""
    if not kind or not isinstance(kind, str):
        raise ValueError("claim kind must be a non-empty string")
    ISSUERS[kind] = issuer


def issue(kind: str, **kwargs: Any) -> list[Claim]:
    """Issue the claims of one kind with its registered issuer."""
    if kind not in ISSUERS:
        raise InputError(f"no issuer registered for claim kind `{kind}`",
                         hint="known: " + ", ".join(sorted(ISSUERS)))
    return ISSUERS[kind](**kwargs)


# -- documents ---------------------------------------------------------------------------------

def document_hash(doc: Mapping) -> str:
    """sha256 of the canonical document without its own hash and the unhashed section."""
    body = {k: v for k, v in doc.items() if k not in ("sha256", "unhashed")}
    return sha256_hex(canonical_bytes(body))


def build_certificate(claims: Sequence[Claim], *,
                      properties: Mapping[str, Sequence[str]] | None = None,
                      vehicle: LAUV | None = None, automaton: str | Path | None = None,
                      reach_spec: str | Path | None = None,
                      relative_to: str | Path | None = None,
                      unhashed: Mapping | None = None) -> dict:
    """Assemble a certificate document (deterministic: same inputs, same bytes).

    ``properties`` maps a property name to the ids of the claims it rests on (default: one
    property per claim, named by its id); each property's verdict combines its claims'
    (violated if any is, holds if all do, else unknown).
    """
    ids = [c.id for c in claims]
    if len(set(ids)) != len(ids):
        raise ValueError("claim ids must be unique")
    by_id = {c.id: c for c in claims}
    props = properties if properties is not None else {i: [i] for i in ids}
    prop_out = {}
    for name, refs in props.items():
        missing = [r for r in refs if r not in by_id]
        if missing:
            raise ValueError(f"property {name} names unknown claims {missing}")
        verdict = combine_verdicts([by_id[r].verdict for r in refs])
        prop_out[name] = {"claims": list(refs),
                          "verdict": {**verdict.to_dict(), "details": {}}}
    doc: dict = {
        "format": FORMAT, "version": VERSION,
        "inputs": {
            "package_version": version_input(),
            "vehicle": vehicle_input(vehicle),
            "automaton": None if automaton is None else file_input(automaton,
                                                                   relative_to=relative_to),
            "reach_spec": None if reach_spec is None else file_input(reach_spec,
                                                                     relative_to=relative_to),
        },
        "claims": [c.to_dict() for c in sorted(claims, key=lambda c: c.id)],
        "properties": prop_out,
    }
    doc = to_jsonable(doc)
    doc["scope"] = to_jsonable(certificate_scope(
        doc["claims"], None if automaton is None else automaton_toml(automaton)))
    doc["sha256"] = document_hash(doc)
    if unhashed:
        doc["unhashed"] = to_jsonable(dict(unhashed))
    return doc


def _pretty(obj: Any, indent: int = 0) -> str:
    pad = " " * indent
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = [f'{pad}  {json.dumps(k)}: {_pretty(obj[k], indent + 2)}' for k in sorted(obj)]
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list):
        if all(not isinstance(x, (dict, list)) for x in obj):
            return "[" + ", ".join(_scalar(x) for x in obj) + "]"
        items = [f"{pad}  {_pretty(x, indent + 2)}" for x in obj]
        return "[\n" + ",\n".join(items) + "\n" + pad + "]"
    return _scalar(obj)


def _scalar(x: Any) -> str:
    if isinstance(x, float) and not math.isfinite(x):
        raise ValueError("non-finite number in a certificate")
    return json.dumps(x, ensure_ascii=True, allow_nan=False)


def certificate_bytes(doc: Mapping) -> bytes:
    """The bytes written to disk: a deterministic pretty layout, newline-terminated."""
    return (_pretty(to_jsonable(dict(doc))) + "\n").encode("ascii")


def write_certificate(doc: Mapping, path: str | Path) -> bytes:
    """Write a certificate; returns the bytes written."""
    data = certificate_bytes(doc)
    Path(path).write_bytes(data)
    return data


# -- the built-in issuers ----------------------------------------------------------------------

def _issue_lyapunov(autopilot=None, cache: bool = False, **kwargs) -> list[Claim]:
    """The Lyapunov claims; with ``cache``, the LMI solutions come from the solution cache
    where it has them (``certificates/solution_cache.py``), and every claim built on a cached
    solution must pass the independent checker; the entries of those that fail are dropped
    and their claims solved again (docs/certificates.md, "The LMI solution cache")."""
    from hybridverify.certificates.lyapunov import certify_autopilot

    def claims(use_cache: bool) -> tuple[list[Claim], dict[str, str]]:
        out, cached = [], {}
        for c in certify_autopilot(autopilot, cache=use_cache, **kwargs):
            data = c.claim_data()
            data["min_alpha"] = 0.0
            out.append(Claim(c.name, "lyapunov_lmi", data, c.result.verdict))
            if c.result.from_cache and c.result.cache_key:
                cached[c.name] = c.result.cache_key
        return out, cached

    vehicle = autopilot.vehicle if autopilot is not None else None
    for _ in range(2):                  # the rejected ones are solved again (and stored)
        out, cached = claims(cache)
        rejected = rejected_claims([c for c in out if c.id in cached], vehicle)
        if not rejected:
            return out
        from hybridverify.certificates import solution_cache
        for cid in rejected:
            solution_cache.forget(cached[cid])
    return claims(False)[0]             # the cache keeps failing: do without it


def rejected_claims(claims: Sequence[Claim], vehicle: LAUV | None = None) -> list[str]:
    """The ids of the claims the independent checker does not accept as stated (the checks
    and the verdict comparison of `verify`, ``certificates/checker/core.py``)."""
    if not claims:
        return []
    from hybridverify.certificates.checker import verify_document
    report = verify_document(build_certificate(claims, vehicle=vehicle))
    ids = {c.id for c in claims}
    bad = {item.id for item in report.items if item.id in ids and not item.ok}
    bad |= {item.id.split(":", 1)[1] for item in report.items
            if item.id.startswith("property:") and item.id.split(":", 1)[1] in ids
            and not item.ok}
    return sorted(bad)


def _issue_sliding(autopilot=None, boxes: Mapping[str, Any] | None = None,
                   eta_c: Mapping[str, float] | None = None, settings=None) -> list[Claim]:
    from hybridverify.certificates import sliding as sl
    from hybridverify.certificates.cover import CoverSettings
    from hybridverify.control.autopilot import LAUVAutopilot

    ap = autopilot or LAUVAutopilot()
    trim = sl.trim_state(ap)
    boxes = boxes or {"steering": sl.box_around(trim, sl.STEERING_BOX),
                      "diving": sl.box_around(trim, sl.DIVING_BOX)}
    rates = {"steering": 0.002, "diving": 0.05, **(eta_c or {})}
    out = []
    for surface, box in boxes.items():
        res = sl.check_sliding_condition(ap, surface, box, eta_c=rates[surface],
                                         settings=settings or CoverSettings())
        out.append(Claim(f"sliding.{surface}", "sliding_condition", res.claim_data(),
                         res.verdict))
    return out


def _issue_crosstrack(autopilot=None, boxes=None, eta_c: float = 0.01, gains=None,
                      settings=None) -> list[Claim]:
    from hybridverify.certificates import sliding as sl
    from hybridverify.certificates.cover import CoverSettings
    from hybridverify.certificates.crosstrack import CrossTrackGains
    from hybridverify.certificates.matching import check_crosstrack_sliding, crosstrack_slab
    from hybridverify.control.autopilot import LAUVAutopilot

    ap = autopilot or LAUVAutopilot()
    gains = gains or CrossTrackGains()
    if boxes is None:
        trim = sl.trim_state(ap)
        boxes = {name: crosstrack_slab(trim, side, sl.CROSSTRACK_BOX,
                                       sigma_max=sl.CROSSTRACK_SIGMA_MAX, gains=gains)
                 for name, side in (("upper", 1), ("lower", -1))}
    out = []
    for name, box in boxes.items():
        res = check_crosstrack_sliding(ap, box, eta_c=eta_c, gains=gains,
                                       settings=settings or CoverSettings())
        out.append(Claim(f"sliding.crosstrack.{name}", "crosstrack_sliding",
                         res.claim_data(), res.verdict))
    return out


def _issue_matching(vehicle: LAUV | None = None, U0: float = 1.5,
                    tol: float = 1e-9) -> list[Claim]:
    from hybridverify.certificates.matching import (CURRENT_NAMES, SUBSYSTEMS,
                                                    current_linearization, matching_condition)

    lauv = vehicle or LAUV()
    out = []
    for formulation in ("relative", "ground"):
        for sub in SUBSYSTEMS:
            lin = current_linearization(lauv, sub, U0, formulation=formulation)
            v = matching_condition(lin.B, lin.E, tol=tol, states=lin.states,
                                   disturbances=CURRENT_NAMES)
            data = {"subsystem": sub, "formulation": formulation, "U0": float(U0),
                    "states": list(lin.states), "disturbances": list(CURRENT_NAMES),
                    "tol": tol, "B": lin.B.tolist(), "E": lin.E.tolist(),
                    "residual": v.details["residual"], "gamma": v.details["Gamma"]}
            out.append(Claim(f"matching.{sub}.{formulation}", "matching", data,
                             Verdict(v.status, v.margin, v.reason, {})))
    return out


def _issue_attainability(t, eps, w1, w2, *, name: str = "attainability", t0=None,
                         t_dock=None, rate_bound=None) -> list[Claim]:
    import numpy as np

    from hybridverify.certificates.attainability import attainability_margin

    res = attainability_margin(t, eps, w1, w2, t0=t0, t_dock=t_dock, rate_bound=rate_bound)
    t_a = np.asarray(t, dtype=float)
    window = (float(t_a[0] if t0 is None else t0), float(t_a[-1] if t_dock is None else t_dock))
    data = {"t": t_a.tolist(), "eps": np.asarray(eps, float).tolist(),
            "w1": np.asarray(w1, float).tolist(), "w2": np.asarray(w2, float).tolist(),
            "window": list(window), "rate_bound": rate_bound,
            "min_margin": res.verdict.details.get("min_margin")}
    return [Claim(name, "attainability", data, res.verdict)]


register_issuer("lyapunov_lmi", _issue_lyapunov)
register_issuer("sliding_condition", _issue_sliding)
register_issuer("crosstrack_sliding", _issue_crosstrack)
register_issuer("matching", _issue_matching)
register_issuer("attainability", _issue_attainability)


def certify_regulation(autopilot: "LAUVAutopilot | None" = None, *,
                       extra_claims: Iterable[Claim] = (),
                       automaton: str | Path | None = None,
                       reach_spec: str | Path | None = None,
                       relative_to: str | Path | None = None,
                       properties: Mapping[str, Sequence[str]] | None = None,
                       unhashed: Mapping | None = None) -> dict:
    """The regulation-layer certificate: Lyapunov, sliding, cross-track and matching claims
    (plus ``extra_claims``, e.g. attainability on traces), one property per claim unless
    ``properties`` says otherwise."""
    from hybridverify.control.autopilot import LAUVAutopilot

    ap = autopilot or LAUVAutopilot()
    claims = (issue("lyapunov_lmi", autopilot=ap) + issue("sliding_condition", autopilot=ap)
              + issue("crosstrack_sliding", autopilot=ap)
              + issue("matching", vehicle=ap.vehicle, U0=ap.gains.design_speed)
              + list(extra_claims))
    return build_certificate(claims, properties=properties, vehicle=ap.vehicle,
                             automaton=automaton, reach_spec=reach_spec,
                             relative_to=relative_to, unhashed=unhashed)
