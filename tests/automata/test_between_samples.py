"""Between samples: rate bounds turn a sampled `holds` into `unknown` when the margin could
vanish between two trace points, and leave it `holds` (with the bounded margin) when it cannot."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridverify.automata import evaluate_property, parse
from hybridverify.automata.between_samples import envelope, robustness_rate
from hybridverify.automata.trace import Trace


def _trace(times, rates=None, end_reason="terminal", aliases=None, **signals):
    times = np.asarray(times, dtype=float)
    n = len(times)
    quantities = {k: np.asarray(v) for k, v in signals.items()}
    quantities["t"] = times
    return Trace("constructed", None, times, np.zeros((n, 1)), np.zeros(n, dtype=int), ("m",),
                 quantities, [], [], [], end_reason, float(times[-1]),
                 constants={"radius": 1.2},
                 robustness_aliases={k: parse(v) for k, v in (aliases or {}).items()},
                 rate_bounds={k: np.asarray(v, dtype=float) for k, v in (rates or {}).items()})


# a distance sampled at 1.5 both times, moving at most 1 m/s: between the samples it can dip
# to (1.5 + 1.5 - 1 * 1) / 2 = 1.0
DIP = dict(times=[0.0, 1.0], d=[1.5, 1.5])


def test_a_tiny_sampled_margin_becomes_unknown_with_the_reason():
    sampled = evaluate_property("always d > radius", _trace(**DIP))
    assert sampled.status == "holds" and sampled.margin == pytest.approx(0.3)
    r = evaluate_property("always d > radius", _trace(rates={"d": [1.0, 1.0]}, **DIP))
    assert r.status == "unknown" and r.margin is None
    assert "holds at the samples (margin 0.3)" in r.reason and "fall to -0.2" in r.reason


def test_a_margin_that_survives_the_bound_holds_with_the_bounded_margin():
    tr = _trace(rates={"d": [1.0, 1.0]}, **DIP)
    r = evaluate_property("always d > 0.9", tr)
    assert r.status == "holds" and r.margin == pytest.approx(0.1)
    # the same through a negation: the worst value of `d < 0.9` is its highest
    n = evaluate_property("not eventually d < 0.9", tr)
    assert n.status == "holds" and n.margin == pytest.approx(0.1)
    # a witness is not made worse by what happens between samples
    e = evaluate_property("eventually d > 1.4", tr)
    assert e.status == "holds" and e.margin == pytest.approx(0.1)
    # a slower signal keeps more of its margin
    slow = evaluate_property("always d > radius", _trace(rates={"d": [0.2, 0.2]}, **DIP))
    assert slow.status == "holds" and slow.margin == pytest.approx(0.2)


def test_sampled_violations_and_unknowns_stand():
    tr = _trace(rates={"d": [1.0, 1.0]}, **DIP)
    assert evaluate_property("always d > 2", tr).status == "violated"
    cut = _trace(rates={"d": [1.0, 1.0]}, end_reason="t_final", **DIP)
    assert evaluate_property("always d > 0.9", cut).status == "unknown"


def test_a_boolean_without_a_rate_bound_is_unknown_and_named():
    tr = _trace(rates={"d": [0.0, 0.0]}, flag=[True, True], **DIP)
    r = evaluate_property("always (flag and d > 1)", tr)
    assert r.status == "unknown" and "no rate bound for `flag`" in r.reason
    # through its robustness alias the boolean gets the alias's rate
    al = _trace(rates={"d": [0.2, 0.2]}, aliases={"near": "d - 1"}, near=[True, True], **DIP)
    r = evaluate_property("always near", al)
    assert r.status == "holds" and r.margin == pytest.approx(0.4)      # 0.5 - 0.2 / 2


def test_jumps_have_no_time_between_their_two_sides():
    tr = _trace([0.0, 1.0, 1.0, 2.0], rates={"d": [0.0, math.inf, 0.0, 0.0]},
                d=[2.0, 2.0, 3.0, 3.0])
    r = evaluate_property("always d > 1.5", tr)
    assert r.status == "holds" and r.margin == pytest.approx(0.5)


def test_rate_of_expressions_and_the_envelope():
    rates = {"a": np.array([1.0]), "b": np.array([2.0])}
    consts = {"k": 3.0}
    rate = lambda text: float(robustness_rate(parse(text), rates, consts, {}, 1)[0])  # noqa: E731
    assert rate("a > 1") == 1.0
    assert rate("a - b < k") == 3.0
    assert rate("2 * a + b / 4 > 0") == 2.5
    assert rate("k * a >= b") == 5.0
    assert rate("abs(a) > 0 and max(a, b) < 4") == 2.0
    assert rate("norm(a, b) > 1") == pytest.approx(math.sqrt(5.0))
    assert rate("t > 3") == 1.0
    assert math.isinf(rate("a * b > 1")) and math.isinf(rate("c > 0"))
    lower, upper = envelope(np.array([1.0, 3.0]), np.array([4.0]), np.array([1.0]))
    assert lower[0] == 0.0 and upper[0] == 4.0
    # an inconsistent (too small) bound never claims more than the samples show
    lower, upper = envelope(np.array([1.0, 3.0]), np.array([0.0]), np.array([1.0]))
    assert lower[0] == 1.0 and upper[0] == 3.0


def test_leaving_a_zone_until_outside_it_has_no_margin_in_dense_time():
    # `zone until (always not zone)` switches from a predicate to its negation: at the crossing
    # both are 0, so only the sampling gives it a positive margin (problem 5's abort_leaves_zone)
    tr = _trace([0.0, 1.0, 2.0, 3.0], rates={"d": [0.3, 0.3, 0.3]}, aliases={"zone": "radius - d"},
                d=[0.6, 0.9, 1.25, 1.55], zone=[True, True, False, False])
    sampled = evaluate_property("zone until[0, 5] (always not zone)", _trace(
        [0.0, 1.0, 2.0, 3.0], aliases={"zone": "radius - d"}, d=[0.6, 0.9, 1.25, 1.55],
        zone=[True, True, False, False]))
    assert sampled.status == "holds" and sampled.margin == pytest.approx(0.05)
    r = evaluate_property("zone until[0, 5] (always not zone)", tr)
    assert r.status == "unknown" and "fall to -0.05" in r.reason
