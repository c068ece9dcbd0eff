"""A certificate states what its verdicts cover (docs/certificates.md, "Scope"): its cases and
formal claims, not the operating envelope of its automaton file, which `certify` does not
search.  The checker derives the scope on its own; a forged scope fails even with the document
hash recomputed, and `verify` prints it."""

from __future__ import annotations

import copy
import hashlib
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from hybridverify.certificates.checker import verify_document
from hybridverify.certificates.document import (Claim, build_certificate, canonical_bytes,
                                                certificate_bytes, document_hash)
from hybridverify.certificates.scope import certificate_scope
from hybridverify.verdicts import Verdict

ROOT = Path(__file__).resolve().parents[2]
AUTOMATON = """name = "scoped"
[[case]]
number = 1
data = {{ current = [0.0, 0.2, 0.0] }}

[envelope]
claim = "{claim}"
runs = 40
base_case = 1
[envelope.start]
shape = "box"
x = [-60.0, -15.0]
y = [-15.0, 15.0]
"""


def _claims_of(doc: dict, ids: tuple[str, ...]) -> list[Claim]:
    return [Claim(c["id"], c["kind"], c["data"], Verdict.from_dict(c["verdict"]))
            for c in doc["claims"] if c["id"] in ids]


@pytest.fixture()
def scoped(tmp_path, certificate_doc):
    """A certificate with two formal claims and an automaton file declaring an envelope."""
    path = tmp_path / "scoped.toml"
    path.write_text(AUTOMATON.format(claim="docks from any start 15 to 60 m behind"))
    claims = _claims_of(certificate_doc, ("matching.steering.relative",
                                          "lyapunov.steering.sliding_nominal"))
    assert len(claims) == 2
    doc = build_certificate(claims, automaton=path, relative_to=tmp_path)
    return doc, tmp_path, path


def _reseal(doc: dict) -> dict:
    doc["sha256"] = document_hash(doc)
    return doc


def _scope_item(doc: dict, d: Path):
    report = verify_document(doc, base_dirs=[d])
    return report, {i.id: i for i in report.items}["scope"]


def test_the_scope_names_the_envelope_it_does_not_cover(scoped):
    doc, d, path = scoped
    scope = doc["scope"]
    table = tomllib.loads(path.read_text())["envelope"]
    assert scope["cases"] == [] and sum(scope["formal_claims"].values()) == 2
    assert scope["envelope"] == {
        "covered": False, "sha256": hashlib.sha256(canonical_bytes(table)).hexdigest(),
        "claim": "docks from any start 15 to 60 m behind", "base_case": 1, "runs": 40}
    text = scope["statement"]
    assert "do not cover the operating envelope declared in the automaton file" in text
    assert scope["envelope"]["sha256"] in text and "docks from any start" in text
    report, item = _scope_item(doc, d)
    assert report.ok and item.ok, report.summary()
    assert report.scope == text


def test_the_regulation_certificate_names_no_envelope(certificate_doc):
    scope = certificate_doc["scope"]
    assert scope["envelope"] is None and scope["cases"] == []
    assert scope["statement"].endswith("It names no automaton: no cases and no operating "
                                       "envelope.")
    assert verify_document(certificate_doc).ok


def test_the_cases_are_those_of_the_trace_claims():
    claims = [{"id": f"trace.case{k}", "kind": "trace", "data": {"case": k}} for k in "12"]
    claims.append({"id": "tube.x", "kind": "reach_tube", "data": {}})
    scope = certificate_scope(claims, {"name": "p"})
    assert scope["cases"] == ["1", "2"] and scope["formal_claims"] == {"reach_tube": 1}
    assert scope["envelope"] is None
    assert scope["statement"] == (
        "The verdicts of this certificate cover its 2 listed cases (1, 2: one simulated run "
        "each) and its 1 formal claim (reach_tube 1), each about its stated model. The "
        "automaton file declares no operating envelope.")


def test_problem4s_certificate_is_silent_about_its_envelope():
    """Problem 4 holds in its certificate (cases and claims) and is violated over its envelope
    by `check`: the scope says which envelope the certificate does not cover."""
    toml = tomllib.loads((ROOT / "hybridverify/data/automata/problem4.toml").read_text())
    scope = certificate_scope([], toml)
    assert scope["envelope"]["covered"] is False
    assert scope["envelope"]["claim"] == toml["envelope"]["claim"]
    assert scope["envelope"]["base_case"] == toml["envelope"]["base_case"]
    assert "They do not cover the operating envelope" in scope["statement"]


FORGERIES = {
    "envelope covered": lambda s: s["envelope"].__setitem__("covered", True),
    "envelope covered as 0": lambda s: s["envelope"].__setitem__("covered", 0),
    "envelope dropped": lambda s: s.__setitem__("envelope", None),
    "another envelope": lambda s: s["envelope"].__setitem__("sha256", "0" * 64),
    "another claim": lambda s: s["envelope"].__setitem__("claim", "docks from anywhere"),
    "statement claims the envelope": lambda s: s.__setitem__(
        "statement", s["statement"].replace("They do not cover", "They cover")),
    "a case added": lambda s: s.__setitem__("cases", ["1"]),
    "a claim kind added": lambda s: s["formal_claims"].__setitem__("envelope_search", 1),
}


@pytest.mark.parametrize("what", sorted(FORGERIES))
def test_a_forged_scope_fails_with_the_hash_recomputed(scoped, what):
    doc, d, _ = scoped
    forged = copy.deepcopy(doc)
    FORGERIES[what](forged["scope"])
    report, item = _scope_item(_reseal(forged), d)
    assert {i.id: i for i in report.items}["sha256"].ok        # the forger recomputed it
    assert not item.ok and not report.ok, what
    if "covered" in what:
        assert "the scope says the operating envelope is covered" in item.problems[0]


def test_the_envelope_digest_is_the_hashed_files(scoped):
    """Another [envelope] in the automaton file (its input hash recomputed too): the stored
    scope speaks of the old envelope and fails."""
    doc, d, path = scoped
    path.write_text(AUTOMATON.format(claim="docks from anywhere"))
    forged = copy.deepcopy(doc)
    forged["inputs"]["automaton"]["sha256"] = hashlib.sha256(path.read_bytes()).hexdigest()
    report, item = _scope_item(_reseal(forged), d)
    assert {i.id: i for i in report.items}["inputs.automaton"].ok
    assert not item.ok and any("scope envelope" in p for p in item.problems)


def test_verify_prints_the_scope(scoped, tmp_path):
    doc, d, _ = scoped
    cert = d / "scoped.json"
    cert.write_bytes(certificate_bytes(doc))
    run = subprocess.run([sys.executable, "-m", "hybridverify", "verify", str(cert)],
                         capture_output=True, text=True, cwd=ROOT)
    assert run.returncode == 0, run.stdout + run.stderr
    assert f"scope: {doc['scope']['statement']}\n" in run.stdout
    run = subprocess.run([sys.executable, "-m", "hybridverify", "verify", str(cert), "--json"],
                         capture_output=True, text=True, cwd=ROOT)
    assert json.loads(run.stdout)["scope"] == doc["scope"]["statement"]


def test_a_version_1_file_without_scope_is_refused(scoped):
    from hybridverify.certificates.checker import MalformedCertificate
    doc, d, _ = scoped
    old = copy.deepcopy(doc)
    del old["scope"]
    old["version"] = 1
    with pytest.raises(MalformedCertificate, match="unsupported certificate version 1"):
        verify_document(_reseal(old), base_dirs=[d])
    old["version"] = 2
    with pytest.raises(MalformedCertificate, match=r"missing top-level keys: \['scope'\]"):
        verify_document(_reseal(old), base_dirs=[d])
