"""Tube claims with a zero-order hold and with a declared model mismatch (issue 13, items 2-3).

A held tube (the law sampled every 0.05 s, declared rudder step 1.5 deg, as docking_6dof.toml
without [mismatch]) and a tube with a [mismatch] table, both on a coarse grid without the
optimal-control boundary.  Each is issued and verified; each forgery recomputes every hash
(the document's, the spec's, and where it edits the hashed reach-spec file, that file's), so
only the checker's own re-derivation can catch it.
"""

from __future__ import annotations

import copy
import math

import pytest

from hybridverify.certificates.tube_claims import tube_claim
from hybridverify.reach import compute_tube, load_spec
from tube_documents import SMALL_SPEC, failing_item, issue_small, reseal, verify_items

HOLD = "[hold]\nperiod = 0.05\nrudder_step_deg = {step}\n"
MISMATCH = ("[mismatch]\nx = 0.01\ny = 0.02\nyaw = 0.03\nsafety_factor = 1.5\n"
            'measured_by = "a test: not measured"\n')


def _issue(d, name: str, extra: str):
    path, _, doc = issue_small(d, name, "tube.t", vcy=0.0, extra=extra)
    return path, doc


@pytest.fixture(scope="module")
def held(tmp_path_factory):
    d = tmp_path_factory.mktemp("held")
    return (d, *_issue(d, "held", HOLD.format(step=1.5)))


@pytest.fixture(scope="module")
def mismatched(tmp_path_factory):
    d = tmp_path_factory.mktemp("mismatch")
    return (d, *_issue(d, "mismatch", MISMATCH))


def _reseal(doc, d=None, path=None, text=None):
    return reseal(doc, path, text)


def _failing(doc, d):
    return failing_item(doc, d, "tube.t")


def _lateral(data, term):
    return [e for e in data["disturbances"]["lateral"] if e["term"] == term]


def test_held_tube_claim_states_its_terms_and_verifies(held):
    d, _, doc = held
    claim = doc["claims"][0]
    data = claim["data"]
    assert claim["verdict"]["status"] == "holds"
    assert sum(len(g["cells"]) for g in data["slices"]["cells"]) // 4 > 50
    (hold,) = _lateral(data, "hold")
    U, b = data["model"]["surge"], data["model"]["b"]
    assert hold["input"] == [0.0, 0.0, pytest.approx(U * abs(b))]
    assert hold["bound"] == pytest.approx(math.radians(1.5))
    assert data["disturbances"]["sample_time"] == 0.05
    assert "PROVED" in data["disturbances"]["sources"]["hold"]
    text = " ".join(data["assumptions"])
    assert "sample time 0.05 s" in text and "1.5 deg" in text
    assert all(e["bound"] == 0.0 for e in _lateral(data, "mismatch"))
    report, _ = verify_items(doc, d)
    assert report.ok, report.failures


def test_mismatch_tube_claim_says_its_bounds_are_measured_and_verifies(mismatched):
    d, _, doc = mismatched
    data = doc["claims"][0]["data"]
    assert doc["claims"][0]["verdict"]["status"] == "holds"
    y, yaw = _lateral(data, "mismatch")
    assert (y["input"], y["bound"]) == ([1.0, 0.0, 0.0], 0.02)
    assert (yaw["input"], yaw["bound"]) == ([0.0, 0.0, data["model"]["surge"]], 0.03)
    along = {e["term"]: e["bound"] for e in data["disturbances"]["along"]}
    assert along == {"current": 0.1, "mismatch": 0.01, "hold": 0.0}
    src = data["disturbances"]["sources"]["mismatch"]
    assert "MEASURED" in src and "conformance" in src and "a test: not measured" in src
    assert any(a.startswith("MEASURED, not proved") for a in data["assumptions"])
    assert data["disturbances"]["sample_time"] is None
    report, _ = verify_items(doc, d)
    assert report.ok, report.failures


def test_a_smaller_rudder_step_is_caught_by_the_box_check(held):
    """Delta 0.2 deg in the claim, its spec and the hashed file alike: only the checker's own
    rudder-rate bound on the node boxes can reject it."""
    d, path, doc = held
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    small = math.radians(0.2)
    data["spec"]["hold"]["rudder_step"] = small
    _lateral(data, "hold")[0]["bound"] = small
    original = path.read_text()
    try:
        item = _failing(_reseal(doc, d, path, original.replace("rudder_step_deg = 1.5",
                                                               "rudder_step_deg = 0.2")), d)
        assert any("claimed margin" in p for p in item.problems)
        assert not any("hashed reach spec" in p for p in item.problems)
    finally:
        path.write_text(original)


def test_a_smaller_rudder_step_in_the_claim_alone_is_caught(held):
    d, _, doc = held
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    data["spec"]["hold"]["rudder_step"] = math.radians(1.0)
    _lateral(data, "hold")[0]["bound"] = math.radians(1.0)
    item = _failing(_reseal(doc), d)
    assert any("rudder_step" in p for p in item.problems)


@pytest.mark.parametrize("where", ["term", "table"])
def test_a_dropped_hold_is_caught(held, where):
    d, _, doc = held
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    if where == "term":
        _lateral(data, "hold")[0]["bound"] = 0.0
    else:   # the whole hold gone from the claim: its spec, its term, its sample time
        del data["spec"]["hold"]
        _lateral(data, "hold")[0]["bound"] = 0.0
        data["disturbances"]["sample_time"] = None
    item = _failing(_reseal(doc), d)
    word = "hold bound" if where == "term" else "[hold]"
    assert any(word in p for p in item.problems), item.problems


def test_a_hold_term_on_another_channel_is_caught(held):
    d, _, doc = held
    doc = copy.deepcopy(doc)
    hold = _lateral(doc["claims"][0]["data"], "hold")[0]
    hold["input"] = [hold["input"][2], 0.0, 0.0]
    item = _failing(_reseal(doc), d)
    assert any("hold input" in p for p in item.problems)


@pytest.mark.parametrize("component", ["y", "yaw", "x"])
def test_a_smaller_mismatch_bound_is_caught(mismatched, component):
    d, _, doc = mismatched
    doc = copy.deepcopy(doc)
    data = doc["claims"][0]["data"]
    data["spec"]["mismatch"][component] = 0.001
    if component == "x":
        data["disturbances"]["along"][1]["bound"] = 0.001
    else:
        _lateral(data, "mismatch")[0 if component == "y" else 1]["bound"] = 0.001
    item = _failing(_reseal(doc), d)
    assert any(f"mismatch.{component}" in p for p in item.problems), item.problems


def test_a_mismatch_term_left_out_of_the_envelope_is_caught(mismatched):
    """The claim's terms but not its spec changed: the checker derives the terms itself."""
    d, _, doc = mismatched
    doc = copy.deepcopy(doc)
    _lateral(doc["claims"][0]["data"], "mismatch")[1]["bound"] = 0.0
    item = _failing(_reseal(doc), d)
    assert any("mismatch bound" in p for p in item.problems)


@pytest.mark.parametrize("which", ["held", "mismatched"])
def test_a_raised_cell_margin_is_caught(held, mismatched, which):
    d, _, doc = held if which == "held" else mismatched
    doc = copy.deepcopy(doc)
    group = max(doc["claims"][0]["data"]["slices"]["cells"], key=lambda g: len(g["cells"]))
    k = max(range(len(group["cells"]) // 4), key=lambda q: group["cells"][4 * q + 3])
    group["cells"][4 * k + 3] += 300                     # +3 cm on its best cell
    item = _failing(_reseal(doc), d)
    assert any("claimed margin" in p for p in item.problems)


def test_a_term_the_checker_cannot_rederive_is_refused(held, monkeypatch, tmp_path):
    """Fail loudly in certify: never a claim verify could wrongly accept."""
    import hybridverify.certificates.tube_claims as issuer
    monkeypatch.setitem(issuer.CHECKABLE, "lauv-yaw", {"current", "mismatch"})
    path = tmp_path / "held.toml"
    path.write_text(SMALL_SPEC.format(name="held", vcy=0.0, extra=HOLD.format(step=1.5)))
    with pytest.raises(ValueError, match="cannot re-derive the hold"):
        tube_claim(compute_tube(load_spec(path)), "tube.t")
