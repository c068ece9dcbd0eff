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


# -------------------------------------------------------------- second order (Hermite) bounds

from hybridverify.automata.between_samples import hermite_bounds, hermite_lower  # noqa: E402
from hybridverify.automata.trace import BetweenSamples  # noqa: E402


def _jet_trace(times, d, slope, curvature, end_reason="terminal", rates=None, **signals):
    tr = _trace(times, end_reason=end_reason, rates=rates, d=d, **signals)
    tr.between = BetweenSamples(derivatives={"d": np.asarray(slope, dtype=float)},
                                curvature={"d": np.asarray(curvature, dtype=float)},
                                assumes="a stated curvature bound")
    return tr


def test_second_order_turns_a_tiny_sampled_margin_into_unknown():
    # d = 1.21 at both samples, falling at 0.5 m/s at the first and rising at the second:
    # between them it must dip; with |d''| <= 1 the dip can reach 1.21 - 0.25 / 2 - ... < 1.2
    tr = _jet_trace([0.0, 1.0], [1.21, 1.21], [-0.5, 0.5], [[-1.0, 1.0]])
    r = evaluate_property("always d > radius", tr)
    assert r.status == "unknown" and r.margin is None
    assert "holds at the samples (margin 0.01)" in r.reason
    lower = hermite_lower(np.array([1.21]), np.array([1.21]), np.array([-0.5]),
                          np.array([0.5]), np.array([-1.0]), np.array([1.0]))[0]
    assert f"fall to {lower - 1.2:.6g}" in r.reason
    assert r.between_samples.startswith("bounds between samples: second-order (d)")
    assert "Assumes: a stated curvature bound" in r.between_samples


def test_second_order_keeps_a_margin_the_first_order_bound_loses():
    # circling at 1.22 m at 2 m/s, sampled at 20 Hz: the distance is 1.22 at every sample with
    # slope 0.  The first-order bound (|d'| <= 2) lets it dip 2 * 0.05 / 2 = 0.05 m between
    # samples; the second-order one (|d''| <= 1) at most 1 * 0.05^2 / 8
    t = np.arange(0.0, 0.5001, 0.05)
    d = np.full(len(t), 1.22)
    first = evaluate_property("always d > radius",
                              _trace(t, rates={"d": np.full(len(t) - 1, 2.0)}, d=d))
    assert first.status == "unknown" and "fall to -0.03" in first.reason
    second = evaluate_property("always d > radius",
                               _jet_trace(t, d, np.zeros(len(t)),
                                          np.tile([-1.0, 1.0], (len(t) - 1, 1))))
    assert second.status == "holds"
    assert second.margin == pytest.approx(0.02 - 0.05 ** 2 / 8)


def test_an_or_with_an_unbounded_part_keeps_the_bounded_part():
    # `flag or d > radius`: flag has no bound (it can flip), but d's bound alone suffices
    tr = _jet_trace([0.0, 1.0], [1.5, 1.5], [0.0, 0.0], [[-0.1, 0.1]], flag=[False, False])
    r = evaluate_property("always (flag or d > radius)", tr)
    assert r.status == "holds" and r.margin == pytest.approx(0.3 - 0.1 / 8)
    assert "none (flag)" in r.between_samples
    # `and` needs both: the flag's flip makes it unknown, and the reason names it
    r = evaluate_property("always (not flag and d > radius)", tr)
    assert r.status == "unknown" and "no rate bound for `flag`" in r.reason


def test_steady_quantities_and_the_note_of_other_verdicts():
    tr = _jet_trace([0.0, 1.0, 2.0], [1.5, 1.6, 1.7], [0.1, 0.1, 0.1], [[0.0, 0.0]] * 2,
                    lim=[1.3, 1.3, 1.3])
    tr.between = BetweenSamples(tr.between.derivatives, tr.between.curvature,
                                steady=frozenset({"lim"}), assumes="x")
    r = evaluate_property("always d > lim", tr)
    assert r.status == "holds" and r.margin == pytest.approx(0.2)
    assert "steady (lim)" in r.between_samples
    assert evaluate_property("always d > 1.6", tr).between_samples.startswith("none needed")
    plain = evaluate_property("always d > 1", _trace([0.0, 1.0], d=[1.5, 1.5]))
    assert plain.between_samples.startswith("none: judged at the trace points only")


def _circle(t, R=2.0, c=3.0, w=1.5):
    """Relative motion on a circle of radius R about (c, 0): p, p', p''."""
    p = np.stack([c + R * np.cos(w * t), R * np.sin(w * t)], axis=-1)
    v = np.stack([-R * w * np.sin(w * t), R * w * np.cos(w * t)], axis=-1)
    a = -w * w * (p - np.array([c, 0.0]))
    return p, v, a


@pytest.mark.parametrize("h", [0.05, 0.2, 0.6])
def test_hermite_bound_is_sound_and_tight_on_circular_relative_motion(h):
    # the distance |p| to the origin of a point circling (3, 0) at radius 2: it dips to 1
    R, c, w = 2.0, 3.0, 1.5
    t = np.arange(0.0, 2 * np.pi / w + h, h)
    p, v, _ = _circle(t, R, c, w)
    q = np.linalg.norm(p, axis=1)
    slope = np.sum(p * v, axis=1) / q
    acc, speed = R * w * w, R * w                        # |p''| and |p'| (constant)
    # -|p''| <= |p|'' <= |p''| + |p'|^2 / |p|, with |p| >= c - R = 1 on the circle
    lo2 = np.full(len(t) - 1, -acc)
    hi2 = np.full(len(t) - 1, acc + speed ** 2 / (c - R))
    lower, upper = hermite_bounds(q[:-1], q[1:], slope[:-1], slope[1:], lo2, hi2, np.diff(t))
    for k in range(len(t) - 1):
        fine = np.linspace(t[k], t[k + 1], 401)
        qf = np.linalg.norm(_circle(fine, R, c, w)[0], axis=1)
        assert lower[k] <= qf.min() + 1e-12                         # sound
        assert upper[k] >= qf.max() - 1e-12
        slack = (hi2[k] - lo2[k]) * h * h / 8
        assert qf.min() - lower[k] <= slack + 1e-12                  # tight
        assert upper[k] - qf.max() <= slack + 1e-12


def test_hermite_bound_random_functions_never_exceed_the_true_minimum():
    rng = np.random.default_rng(7)
    for _ in range(200):
        h = rng.uniform(0.01, 1.0)
        amp, freq, phase, lin = rng.uniform(0.1, 2), rng.uniform(0.5, 6), rng.uniform(0, 6), \
            rng.normal()
        f = lambda s: amp * np.sin(freq * s + phase) + lin * s  # noqa: E731
        df = lambda s: amp * freq * np.cos(freq * s + phase) + lin  # noqa: E731
        M = amp * freq * freq
        s = np.linspace(0.0, h, 801)
        lo = hermite_lower(f(0.0), f(h), df(0.0), df(h), -M, h)
        assert lo <= f(s).min() + 1e-12
        assert f(s).min() - lo <= 2 * M * h * h / 8 + 1e-12
        # an inconsistent (too small) bound never claims more than the samples show
        assert hermite_lower(f(0.0), f(h), df(0.0), df(h), 1e3, h) <= min(f(0.0), f(h))
    # no finite bound: nothing is known between the samples
    assert hermite_lower(1.0, 1.0, 0.0, 0.0, -np.inf, 0.1) == -np.inf


def test_a_switch_to_the_negation_is_explained():
    tr = _jet_trace([0.0, 1.0, 2.0, 3.0], [0.6, 0.9, 1.25, 1.55], [0.3] * 4, [[-0.01, 0.01]] * 3,
                    aliases={"zone": "radius - d"}, zone=[True, True, False, False])
    r = evaluate_property("zone until[0, 5] (always not zone)", tr)
    assert r.status == "unknown" and "robustness 0 in dense time" in r.reason
    # without the switch, no such hint
    r = evaluate_property("always d > 0.7", tr)
    assert r.status == "violated"


def test_hermite_bound_is_exact_for_a_parabola_with_its_curvature():
    # q(s) = 2 (s - 0.3)^2 - 1 on [0, 1]: q'' = 4 exactly, minimum -1 at s = 0.3
    q = lambda s: 2 * (s - 0.3) ** 2 - 1  # noqa: E731
    dq = lambda s: 4 * (s - 0.3)  # noqa: E731
    lo, hi = hermite_bounds(q(0.0), q(1.0), dq(0.0), dq(1.0), 4.0, 4.0, 1.0)
    assert lo == pytest.approx(-1.0) and hi == pytest.approx(max(q(0.0), q(1.0)))
    # the mirror image, minimum near the far end
    q2 = lambda s: 2 * (s - 0.8) ** 2  # noqa: E731
    dq2 = lambda s: 4 * (s - 0.8)  # noqa: E731
    assert hermite_lower(q2(0.0), q2(1.0), dq2(0.0), dq2(1.0), 4.0, 1.0) == pytest.approx(0.0)


def test_a_held_input_is_steady_not_smooth():
    # X is recorded at the end of each interval (the held input): inside it takes its end
    # value, so `d + X` is bounded through an interval, never through a smooth sum
    tr = _jet_trace([0.0, 1.0], [1.5, 1.5], [0.0, 0.0], [[0.0, 0.0]], X=[0.5, -0.2])
    tr.between = BetweenSamples(tr.between.derivatives, tr.between.curvature,
                                steady=frozenset({"X"}))
    r = evaluate_property("always d + X > radius", tr)
    assert r.status == "holds" and r.margin == pytest.approx(1.5 - 0.2 - 1.2)
