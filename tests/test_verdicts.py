"""The one verdict vocabulary (hybridverify.verdicts): Status, Kleene combine, parse_status,
the Verdict record, and its agreement with the trusted checker's own copy."""

import itertools
import json

import numpy as np
import pytest

import hybridverify.certificates as certificates
from hybridverify.automata.model import Property
from hybridverify.automata.properties import PropertyResult
from hybridverify.certificates.checker import core as checker_core
from hybridverify.errors import InputError
from hybridverify.verdicts import Status, Verdict, combine, combine_verdicts, parse_status

H, V, U = Status.HOLDS, Status.VIOLATED, Status.UNKNOWN

# Kleene conjunction (false < unknown < true), written out rather than computed
TRUTH_TABLE = {
    (H, H): H, (H, U): U, (H, V): V,
    (U, H): U, (U, U): U, (U, V): V,
    (V, H): V, (V, U): V, (V, V): V,
}


def test_three_words_in_order():
    assert [s.value for s in Status] == ["holds", "violated", "unknown"]


@pytest.mark.parametrize(("a", "b"), list(TRUTH_TABLE))
def test_combine_truth_table(a, b):
    assert combine([a, b]) is TRUTH_TABLE[(a, b)]
    assert combine([a.value, b.value]) is TRUTH_TABLE[(a, b)]     # plain words too


def test_combine_is_associative_and_commutative_on_all_triples():
    for triple in itertools.product(Status, repeat=3):
        expected = TRUTH_TABLE[(TRUTH_TABLE[(triple[0], triple[1])], triple[2])]
        for perm in itertools.permutations(triple):
            assert combine(perm) is expected


def test_combine_of_nothing_holds_but_a_property_without_claims_is_unknown():
    assert combine([]) is Status.HOLDS                    # identity of the conjunction
    assert combine(iter([])) is Status.HOLDS
    empty = combine_verdicts([])
    assert empty.status is Status.UNKNOWN and "no claims" in empty.reason


def test_combine_single():
    for s in Status:
        assert combine([s]) is s


@pytest.mark.parametrize("bad", ["true", "HOLDS", "", "hold"])
def test_combine_refuses_a_word_outside_the_three(bad):
    with pytest.raises(ValueError):
        combine([Status.HOLDS, bad])


def test_combine_verdicts_margin_and_reason():
    v = combine_verdicts([Verdict(H, 1.0, ""), Verdict(U, None, ""), Verdict(H, 0.5, "")])
    assert v.status is U and v.margin == 0.5 and v.reason == "1 of 3 claims unknown"


@pytest.mark.parametrize("word", ["holds", "violated", "unknown"])
def test_parse_status_accepts_the_three_words(word):
    s = parse_status(word, where="[[property]] #1, line 3")
    assert s is Status(word) and s == word


def test_parse_status_suggests_the_close_word():
    with pytest.raises(InputError) as e:
        parse_status("hold", where="[[property]] #1 (in_band), line 7", file="p.toml")
    assert e.value.file == "p.toml" and e.value.location == "[[property]] #1 (in_band), line 7"
    assert "unknown verdict `hold`" in e.value.message and "`holds`" in e.value.hint
    assert e.value.one_line().startswith("p.toml: [[property]] #1 (in_band), line 7: ")
    assert "\n" not in e.value.one_line()


@pytest.mark.parametrize("bad", ["HOLDS", "true", ""])
def test_parse_status_names_the_choices_when_nothing_is_close(bad):
    with pytest.raises(InputError) as e:
        parse_status(bad, where="expect")
    assert e.value.hint == "one of holds, violated, unknown"


@pytest.mark.parametrize("bad", [1, None, True, ["holds"]])
def test_parse_status_refuses_non_strings(bad):
    with pytest.raises(InputError) as e:
        parse_status(bad, where="expect")
    assert "must be a string" in e.value.message


def test_json_is_the_old_plain_words():
    assert json.dumps(list(Status)) == '["holds", "violated", "unknown"]'
    assert json.dumps({"verdict": V}, sort_keys=True) == '{"verdict": "violated"}'
    assert json.loads(json.dumps({"v": U}))["v"] == "unknown"
    assert Status(json.loads(json.dumps(H))) is H                  # round trip
    assert f"{H}" == "holds" and str(V) == "violated" and H.upper() == "HOLDS"


def test_status_compares_and_hashes_as_its_word():
    assert H == "holds" and V != "holds"
    assert {"holds": 1}[H] == 1 and {H: 1}["holds"] == 1           # dict lookups both ways
    assert set(["holds", "unknown"]) <= {H, U, V}


def test_verdict_record_stores_plain_words():
    v = Verdict("violated", np.float64(-0.5), "x", {"at": np.array([1.0, 2.0])})
    assert v.status is V
    d = v.to_dict()
    assert type(d["status"]) is str and d["status"] == "violated"
    assert json.loads(v.to_json()) == {"status": "violated", "margin": -0.5, "reason": "x",
                                       "details": {"at": [1.0, 2.0]}}
    assert Verdict.from_json(v.to_json()) == v


def test_model_and_results_hold_status_members():
    from hybridverify.automata.expr import Bool
    p = Property("p", Bool(True), "true", expect="violated")
    assert p.expect is V
    r = PropertyResult("p", "true", "unknown", None, "x", expected="violated")
    assert r.status is U and r.expected is V and not r.as_expected
    with pytest.raises(ValueError):
        PropertyResult("p", "true", "maybe", None, "x")


def test_exactly_one_verdict_type():
    import hybridverify.automata.model as model
    assert not hasattr(model, "Verdict")
    assert "Verdict" not in certificates._EXPORTS and "combine" not in certificates._EXPORTS
    for name in certificates._EXPORTS:          # every lazy export of the package resolves
        assert getattr(certificates, name) is not None, name


def test_checker_keeps_its_own_copy_that_agrees():
    """The trusted checker does not import hybridverify.verdicts (see
    tests/certificates/test_checker_isolation.py); its words and rule must agree."""
    assert checker_core.STATUSES == tuple(s.value for s in Status)
    for n in range(4):
        for parts in itertools.product(Status, repeat=n):
            margins = [float(i) if s is not U else None for i, s in enumerate(parts)]
            st, m = checker_core._combine([s.value for s in parts], margins)
            ref = combine_verdicts([Verdict(s, mg, "") for s, mg in zip(parts, margins)])
            assert st == ref.status and m == ref.margin


def test_verdicts_is_a_leaf():
    """stdlib and the errors leaf only, so that every layer may import it."""
    import ast
    import sys
    from pathlib import Path

    import hybridverify.verdicts as verdicts
    tree = ast.parse(Path(verdicts.__file__).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            names = [node.module or ""]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            assert name == "hybridverify.errors" or top in sys.stdlib_module_names, name
