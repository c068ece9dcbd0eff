"""A tube claim is tied to the cases that use it (checker/tube_cases.py, docs/certificates.md,
"reach_tube"): the nominal current, ROV surge and LAUV surge of its spec are the case's own
data in the hashed automaton file.  A tube claim re-pointed at a case with another current is
rejected, even with its property's verdict and every hash recomputed."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest

from hybridverify.certificates.checker.tube_cases import case_tube_keys, tube_case_items
from hybridverify.certificates.document import document_hash
from tube_documents import issue_for_cases, verify_items

CERTS = Path(__file__).resolve().parents[2] / "hybridverify/data/certificates"


@pytest.fixture(scope="module")
def tied(tmp_path_factory):
    d = tmp_path_factory.mktemp("tied")
    doc, automaton = issue_for_cases(d, {1: 0.1, 2: 0.2})
    return doc, d, automaton


def test_each_case_is_tied_to_its_own_tube(tied):
    doc, d, _ = tied
    report, items = verify_items(doc, d)
    assert report.ok, report.summary()
    assert items["case_data:tube.case1"].ok and items["case_data:tube.case2"].ok
    assert items["case_data:tube.case1"].kind == "tube_case"


def test_a_tube_claim_repointed_at_another_case_is_rejected(tied):
    doc, d, _ = tied
    forged = copy.deepcopy(doc)
    one = forged["properties"]["tube.case1"]
    forged["properties"]["tube.case2"] = copy.deepcopy(one)   # case 2 (vcy 0.2) -> case 1's
    forged["sha256"] = document_hash(forged)
    report, items = verify_items(forged, d)
    assert items["sha256"].ok                       # the forger recomputed the hash
    assert items["property:tube.case2"].ok          # and the property's verdict
    assert all(items[c["id"]].ok for c in forged["claims"])   # every claim is true
    bad = items["case_data:tube.case2"]
    assert not bad.ok and not report.ok
    assert any("current.nominal" in p and "case 2 gives [0.0, 0.2]" in p for p in bad.problems)
    assert any("model.surge" in p for p in bad.problems)
    assert items["case_data:tube.case1"].ok


def test_a_changed_case_current_unties_the_tube(tied):
    """The case's data come from the hashed automaton file: a different current there (its
    input hash recomputed) no longer matches the tube claim."""
    import hashlib
    doc, d, automaton = tied
    text = automaton.read_text()
    try:
        automaton.write_text(text.replace("current = [0.0, 0.2, 0.0]",
                                          "current = [0.0, 0.25, 0.0]"))
        forged = copy.deepcopy(doc)
        forged["inputs"]["automaton"]["sha256"] = hashlib.sha256(
            automaton.read_bytes()).hexdigest()
        forged["sha256"] = document_hash(forged)
        report, items = verify_items(forged, d)
        assert items["inputs.automaton"].ok
        assert not items["case_data:tube.case2"].ok and items["case_data:tube.case1"].ok
    finally:
        automaton.write_text(text)


def test_a_case_the_file_does_not_have_is_rejected(tied):
    doc, d, _ = tied
    forged = copy.deepcopy(doc)
    forged["properties"]["tube.case7"] = copy.deepcopy(forged["properties"]["tube.case1"])
    forged["sha256"] = document_hash(forged)
    _, items = verify_items(forged, d)
    assert items["case_data:tube.case7"].problems == ("the automaton file has no case 7",)


def test_the_case_keys_follow_the_pipelines_rule():
    """U = sqrt((final_surge - ucx)^2 + vcy^2), the ROV frame at a start heading 0."""
    keys = case_tube_keys({"data": {"current": [-0.4, 0.7, 0.0], "final_surge": 1.0,
                                    "rov_surge": 0.3}})
    assert keys == {"current_nominal": [-0.4, 0.7], "rov_surge": 0.3,
                    "surge": pytest.approx(1.5652475842498528, rel=1e-15)}
    assert case_tube_keys({}) == {"current_nominal": [0.0, 0.0], "rov_surge": 0.0,
                                  "surge": 1.0}


@pytest.mark.parametrize("n, cases", [(4, 5), (5, 4)])
def test_the_committed_certificates_tubes_are_their_cases(n, cases):
    """The issued certificates of problems 4 and 5 (the check pipeline's tubes) tie."""
    doc = json.loads((CERTS / f"problem{n}.json").read_text())
    items = tube_case_items(doc, [CERTS])
    assert len(items) == cases and all(i.ok for i in items), [i.problems for i in items]


def test_a_case_key_names_the_issuers_case_only():
    """The key is the number, else the name (independent review: a case named "2" shadowed
    case 2, and "None" matched a case without a number)."""
    from hybridverify.certificates.checker.tube_cases import _case
    toml = {"case": [{"name": "2", "data": {}}, {"number": 2, "data": {}}, {"name": "x"}]}
    assert _case(toml, "2") is toml["case"][0]        # the named one: its key is its name
    toml = {"case": [{"number": 1, "name": "2"}, {"number": 2}]}
    assert _case(toml, "2") is toml["case"][1]
    assert _case({"case": [{"name": "x"}]}, "None") is None
