"""The certificate file: determinism, verification, tamper detection, registry, exit codes."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from hybridverify.certificates import checker
from hybridverify.certificates.attainability import attainability_margin
from hybridverify.certificates.document import (Claim, build_certificate, certificate_bytes,
                                                   certify_regulation, document_hash, issue,
                                                   register_issuer, sha256_hex,
                                                   canonical_bytes)
from hybridverify.certificates.checker import Derived, register_checker, verify_document
from hybridverify.certificates.verify import exit_code, verify
from hybridverify.errors import InputError
from hybridverify.vehicles import LAUV
from hybridverify.verdicts import Verdict

SMALL_CLAIMS = ("lyapunov.steering.closed_loop_nominal", "lyapunov.diving.sliding_nominal",
                "lyapunov.steering.closed_loop_speed", "sliding.diving",
                "matching.diving.ground", "matching.steering.relative")


def _claims_of(doc, ids):
    return [Claim(c["id"], c["kind"], c["data"], Verdict.from_dict(c["verdict"]))
            for c in doc["claims"] if c["id"] in ids]


def _attainability_claim():
    t = np.linspace(0.0, 5.0, 26)
    eps = 0.1 * np.cos(t)
    w1, w2 = 0.4 + 0.0 * t, 0.3 + 0.02 * t
    res = attainability_margin(t, eps, w1, w2, rate_bound=0.5)
    data = {"t": t.tolist(), "eps": eps.tolist(), "w1": w1.tolist(), "w2": w2.tolist(),
            "window": [0.0, 5.0], "rate_bound": 0.5,
            "min_margin": res.verdict.details["min_margin"]}
    return Claim("attainability.case1", "attainability", data, res.verdict)


@pytest.fixture(scope="module")
def small_doc(certificate_doc):
    """A small certificate (fast to verify) with every claim kind."""
    claims = _claims_of(certificate_doc, SMALL_CLAIMS) + [_attainability_claim()]
    return build_certificate(claims, properties={
        "stable": ["lyapunov.steering.closed_loop_nominal", "lyapunov.diving.sliding_nominal",
                   "lyapunov.steering.closed_loop_speed"],
        "reaching": ["sliding.diving"], "matched": ["matching.diving.ground",
                                                    "matching.steering.relative"],
        "attainable": ["attainability.case1"]})


def _reseal(doc):
    doc["sha256"] = document_hash(doc)
    return doc


def _fails(doc) -> bool:
    try:
        return not verify_document(doc).ok
    except checker.MalformedCertificate:
        return True


def _leaves(obj, path=()):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _leaves(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _leaves(v, path + (i,))
    else:
        yield path, obj


def _set(doc, path, value):
    node = doc
    for p in path[:-1]:
        node = node[p]
    node[path[-1]] = value


def _perturb(value, rng):
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + int(rng.choice([-1, 1]))
    if isinstance(value, float):
        kind = rng.integers(3)
        if kind == 0:
            return value * (1 + 1e-6) + 1e-7
        if kind == 1:
            return -value if value != 0 else 1e-3
        return value + float(rng.choice([-1.0, 1.0])) * (abs(value) * 0.05 + 0.01)
    if isinstance(value, str):
        if value in ("holds", "violated", "unknown"):
            return {"holds": "unknown", "unknown": "holds", "violated": "holds"}[value]
        return value[:-1] + ("0" if value[-1:] != "0" else "1")
    return 1.0


# -- the regulation certificate ------------------------------------------------------------

def test_issued_certificate_verifies(certificate_file):
    report = verify(certificate_file)
    assert report.ok, report.summary()
    assert report.exit_code == 0 and exit_code(certificate_file) == 0
    kinds = {i.kind for i in report.items}
    assert {"lyapunov_lmi", "sliding_condition", "crosstrack_sliding", "matching",
            "document", "input", "property"} <= kinds


def test_reissuing_gives_identical_bytes(certificate_bytes_, autopilot):
    assert certificate_bytes(certify_regulation(autopilot)) == certificate_bytes_


def test_hash_covers_the_canonical_body(certificate_doc):
    body = {k: v for k, v in certificate_doc.items() if k not in ("sha256", "unhashed")}
    assert certificate_doc["sha256"] == sha256_hex(canonical_bytes(body))
    assert "unhashed" not in certificate_doc            # no timestamps in the hashed part


def test_file_layout_round_trips(certificate_bytes_):
    doc = json.loads(certificate_bytes_)
    assert certificate_bytes(doc) == certificate_bytes_
    assert document_hash(doc) == doc["sha256"]


def test_unhashed_section_does_not_change_the_hash(small_doc):
    doc = copy.deepcopy(small_doc)
    doc["unhashed"] = {"issued_in_seconds": 3.2}
    assert verify_document(doc).ok


# -- tampering ------------------------------------------------------------------------------

def test_any_single_edit_fails(small_doc):
    assert verify_document(small_doc).ok
    leaves = [(p, v) for p, v in _leaves(small_doc) if v is not None]
    rng = np.random.default_rng(2024)
    picks = rng.choice(len(leaves), size=120, replace=False)
    for i in picks:
        path, value = leaves[int(i)]
        doc = copy.deepcopy(small_doc)
        _set(doc, path, _perturb(value, rng))
        assert _fails(doc), f"edit of {path} went undetected"


SEMANTIC = {
    "P entry": lambda p: p[-3:-2] == ("P",) or (len(p) > 2 and p[-3] == "P"),
    "alpha": lambda p: p[-1] == "alpha",
    "vertex entry": lambda p: "vertices" in p,
    "gain K": lambda p: "K" in p,
    "sdot at a cell centre": lambda p: "sdot_center" in p,
    "claim margin": lambda p: p[0] == "claims" and p[-2:] == ("verdict", "margin"),
    "claim status": lambda p: p[0] == "claims" and p[-1] == "status",
    "property status": lambda p: p[0] == "properties" and p[-1] == "status",
    "matching E": lambda p: "E" in p,
    "pinned state": lambda p: "pinned" in p and p[-1] in ("v", "p", "r"),
}
# Not in this list, because a consistent forgery of them can leave the claim true: the raw
# eps / w series of an attainability claim (their source is a simulation and a reach set: the
# trace checkers that re-simulate are the registry's hook), pinned variables the dynamics
# do not depend on (x, y), and an increased gradient bound of a cell that is not the tightest.
# The document hash catches those edits (test_any_single_edit_fails).


@pytest.mark.parametrize("what", sorted(SEMANTIC))
def test_semantic_edits_fail_even_with_the_hash_recomputed(small_doc, what):
    """A forger who recomputes the hash is still caught by the re-derivation."""
    leaves = [(p, v) for p, v in _leaves(small_doc)
              if v is not None and SEMANTIC[what](p) and not isinstance(v, bool)]
    assert leaves, what
    rng = np.random.default_rng(hash(what) % 2 ** 32)
    for i in rng.choice(len(leaves), size=min(5, len(leaves)), replace=False):
        path, value = leaves[int(i)]
        doc = copy.deepcopy(small_doc)
        if isinstance(value, float):
            # a visible change (a forgery that moves a number by 1e-12 may leave the claim
            # true; the hash alone catches that)
            new = value + float(rng.choice([-1.0, 1.0])) * (0.05 * abs(value) + 0.01)
        else:
            new = _perturb(value, rng)
        _set(doc, path, new)
        assert _fails(_reseal(doc)), f"resealed edit of {path} went undetected"


def test_data_on_uncertified_cells_is_refused(certificate_doc):
    c = next(c for c in certificate_doc["claims"] if c["id"] == "sliding.steering")
    cells = c["data"]["cells"]
    i = cells["status"].index("vacuous")
    for key, value in (("grad", [1.0] * len(cells["grad"][i])), ("sdot_center", -1.0),
                       ("side", 1)):
        doc = build_certificate(_claims_of(certificate_doc, ("sliding.steering",)))
        doc["claims"][0]["data"]["cells"][key][i] = value
        assert _fails(_reseal(doc)), key


def test_vehicle_parameter_edit_fails_even_with_all_hashes_recomputed(small_doc):
    doc = copy.deepcopy(small_doc)
    doc["inputs"]["vehicle"]["parameters"]["N_r"] *= 1.05
    params = doc["inputs"]["vehicle"]["parameters"]
    doc["inputs"]["vehicle"]["sha256"] = sha256_hex(canonical_bytes(params))
    report = verify_document(_reseal(doc))
    assert not report.ok
    assert any(i.kind == "lyapunov_lmi" for i in report.failures)


# -- stable vs unstable ---------------------------------------------------------------------

def test_forged_certificate_for_an_unstable_system_is_refused(certificate_doc):
    """Gains designed for the LAUV applied to a vehicle whose rudder acts the other way:
    the closed loop is unstable, so a 'holds' claim copied from the real vehicle must fail."""
    bad = LAUV().scaled({"N_uudr": -1.0, "Y_uudr": -1.0})
    claims = _claims_of(certificate_doc, ("lyapunov.steering.closed_loop_nominal",))
    doc = build_certificate(claims, vehicle=bad)
    report = verify_document(doc)
    assert not report.ok
    problems = " ".join(p for i in report.failures for p in i.problems)
    assert "eigenvalue" in problems or "differs" in problems


def test_issuer_reports_the_unstable_system_as_violated():
    from hybridverify.certificates import polytopes as poly
    from hybridverify.certificates.lyapunov import max_decay_rate
    from hybridverify.control.autopilot import LAUVAutopilot

    design = LAUVAutopilot().steering
    bad = LAUV().scaled({"N_uudr": -1.0, "Y_uudr": -1.0})
    res = max_decay_rate(poly.nominal_vertices(bad, "steering", design, 1.5))
    assert res.verdict.status == "violated"


# -- malformed files, unknown kinds, registry, inputs --------------------------------------

@pytest.mark.parametrize("content", [b"not json", b"[]", b'{"format": "x"}', b'{"a": NaN}'])
def test_malformed_files_are_input_errors(tmp_path, content):
    p = tmp_path / "bad.json"
    p.write_bytes(content)
    with pytest.raises(InputError):
        verify(p)
    assert exit_code(p) == 2


def test_missing_file_is_input_error(tmp_path):
    assert exit_code(tmp_path / "none.json") == 2


def test_unknown_claim_kind_fails_by_name(small_doc):
    claims = _claims_of(small_doc, ("matching.steering.relative",))
    claims.append(Claim("tube.case1", "reach_set_outer", {"samples": [1.0]},
                        Verdict("holds", 0.1, "")))
    report = verify_document(build_certificate(claims))
    assert not report.ok
    assert [i.id for i in report.failures] == ["tube.case1", "property:tube.case1"]
    assert "no checker registered" in report.failures[0].problems[0]


def test_a_new_claim_kind_plugs_in(small_doc):
    def issue_toy(values):
        m = float(min(values))
        status = "holds" if m > 0 else "violated"
        return [Claim("toy.positive", "toy_positive", {"values": list(values), "min": m},
                      Verdict(status, m, "all values positive"))]

    def check_toy(data, ctx):
        m = float(min(data["values"]))
        problems = () if m == data["min"] else ("stored min differs",)
        return Derived("holds" if m > 0 else "violated", m, problems)

    register_issuer("toy_positive", issue_toy)
    register_checker("toy_positive", check_toy)
    try:
        doc = build_certificate(issue("toy_positive", values=[0.5, 0.2, 0.9]))
        assert verify_document(doc).ok
        doc["claims"][0]["data"]["values"][1] = -0.2
        assert not verify_document(_reseal(doc)).ok
    finally:
        checker.CHECKERS.pop("toy_positive", None)


def test_input_files_are_hashed_and_rechecked(tmp_path, small_doc):
    spec = tmp_path / "problem.toml"
    spec.write_text("name = 'x'\n")
    claims = _claims_of(small_doc, ("matching.steering.relative",))
    doc = build_certificate(claims, automaton=spec, relative_to=tmp_path)
    assert doc["inputs"]["automaton"]["path"] == "problem.toml"
    cert = tmp_path / "c.json"
    cert.write_bytes(certificate_bytes(doc))
    assert verify(cert).ok
    spec.write_text("name = 'y'\n")
    report = verify(cert)
    assert [i.id for i in report.failures] == ["inputs.automaton"]
    spec.unlink()
    assert exit_code(cert) == 1
