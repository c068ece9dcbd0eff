"""Verdict: three values, JSON round trip, combination of claims into a property."""

import math

import numpy as np
import pytest

from hybridverify.verdicts import Verdict, combine_verdicts


def test_json_round_trip_with_numpy_details():
    v = Verdict("holds", np.float64(0.25), "ok", {"P": np.eye(2), "n": np.int64(3)})
    w = Verdict.from_json(v.to_json())
    assert w == v
    assert w.details == {"P": [[1.0, 0.0], [0.0, 1.0]], "n": 3}
    assert isinstance(w.margin, float)


@pytest.mark.parametrize("status", ["true", "HOLDS", "", None])
def test_unknown_status_rejected(status):
    with pytest.raises(ValueError):
        Verdict(status, None, "x")


@pytest.mark.parametrize("margin", [math.nan, math.inf])
def test_non_finite_margin_rejected(margin):
    with pytest.raises(ValueError):
        Verdict("holds", margin, "x")


def test_non_finite_detail_rejected():
    with pytest.raises(ValueError):
        Verdict("unknown", None, "x", {"a": [1.0, math.nan]})


def test_frozen():
    v = Verdict("unknown", None, "x")
    with pytest.raises(AttributeError):
        v.status = "holds"


def test_from_dict_rejects_extra_keys():
    with pytest.raises(ValueError):
        Verdict.from_dict({"status": "holds", "margin": None, "reason": "", "details": {},
                           "extra": 1})


def test_combine_is_three_valued():
    h = Verdict("holds", 1.0, "")
    u = Verdict("unknown", None, "")
    x = Verdict("violated", -2.0, "")
    assert combine_verdicts([h, h]).status == "holds"
    assert combine_verdicts([h, u]).status == "unknown"      # never rounded up
    assert combine_verdicts([h, u, x]).status == "violated"
    assert combine_verdicts([h, x]).margin == -2.0
    assert combine_verdicts([]).status == "unknown"
