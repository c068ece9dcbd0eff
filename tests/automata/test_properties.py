"""Temporal properties: parsing, three-valued verdicts, robustness margins, counterexamples."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hybridverify.automata import (
    Case, evaluate_properties, evaluate_property, execute, load_automaton, parse_formula,
    simulate_ode_automaton,
)
from hybridverify.automata.properties import (
    After, Always, Eventually, InMode, Until, _Evaluator, check_formula,
)
from hybridverify.automata.trace import Trace
from hybridverify.errors import InputError


@pytest.fixture(scope="module")
def thermo_trace():
    th = load_automaton("thermostat")
    return th, simulate_ode_automaton(th, "start_in_band", sample_time=0.05)


@pytest.fixture(scope="module")
def ball_trace():
    ball = load_automaton("bouncing_ball")
    return ball, simulate_ode_automaton(ball, "drop10", sample_time=0.01)


# ------------------------------------------------------------------------------- parsing

def test_formula_structure_and_precedence():
    f = parse_formula("always x > 0 and eventually[0, 5] y")
    assert f.to_text() == "always x > 0 and eventually[0, 5] y"
    assert isinstance(f.operands[0], Always) and isinstance(f.operands[1], Eventually)
    assert f.operands[1].bounds == (0.0, 5.0)
    g = parse_formula("after abort_cmd: always not in_safety_zone")
    assert isinstance(g, After) and g.event.name == "abort_cmd" and isinstance(g.body, Always)
    u = parse_formula("p until[1, inf] q")
    assert isinstance(u, Until) and u.bounds == (1.0, math.inf)
    e = parse_formula("after enter(escape): eventually in_mode(docked)")
    assert e.event.kind == "enter" and isinstance(e.body.body, InMode)
    for text in ["always (x > 0 and y < 1)", "not eventually[2, 3] (a or b)", "(p until q) or r",
                 "after enter(m): always[0, 30] not z"]:
        assert parse_formula(parse_formula(text).to_text()) == parse_formula(text)


@pytest.mark.parametrize("text, fragment", [
    ("always[5, 1] x", "inverted"),
    ("always[-1, 2] x", "cannot be negative"),
    ("always (after e: x)", "outermost"),
    ("enter(m)", "can only follow `after`"),
    ("p until q until r", "does not chain"),
    ("after : x", "expected an event name"),
    ("always", "unexpected end"),
    ("", "empty"),
])
def test_bad_formulas(text, fragment):
    with pytest.raises(InputError) as err:
        parse_formula(text, location="p")
    assert fragment in err.value.message


def test_check_formula_types_and_references():
    types = {"x": "number", "flag": "boolean"}
    kw = dict(events=["e"], modes=["m"], known=set(types))
    check_formula(parse_formula("always (x > 0 or flag) until in_mode(m)"), types, **kw)
    with pytest.raises(InputError, match="must be a condition"):
        check_formula(parse_formula("always x + 1"), types, **kw)
    with pytest.raises(InputError, match="names no mode"):
        check_formula(parse_formula("eventually in_mode(n)"), types, **kw)
    with pytest.raises(InputError, match="unknown name `y`"):
        check_formula(parse_formula("always y > 0"), types, **kw)


# ------------------------------------------------------------------ verdicts on real traces

def test_declared_properties_of_the_examples(thermo_trace, ball_trace):
    th, trace = thermo_trace
    res = evaluate_properties(th, trace)
    assert res["in_band"].status == "holds"
    assert res["in_band"].margin == pytest.approx(0.1, abs=1e-6)     # it touches 18 and 22
    assert res["keeps_heating"].status == "holds"
    ball, btrace = ball_trace
    res = evaluate_properties(ball, btrace)
    assert {k: r.status for k, r in res.items()} == {
        "above_ground": "holds", "comes_to_rest": "holds", "energy_does_not_grow": "holds"}


def test_unbounded_always_on_a_cut_trace_is_unknown_not_holds(thermo_trace):
    _, trace = thermo_trace
    r = evaluate_property("always T >= 0", trace)
    assert r.status == "unknown" and r.margin is None and "t_final" in r.reason
    bounded = evaluate_property("always[0, 60] T >= 0", trace)
    assert bounded.status == "holds"
    assert bounded.margin == pytest.approx(trace.quantities["T"].min(), abs=1e-9)
    beyond = evaluate_property("always[0, 61] T >= 0", trace)
    assert beyond.status == "unknown"


def test_eventually_three_valued(thermo_trace):
    _, trace = thermo_trace
    assert evaluate_property("eventually T > 25", trace).status == "unknown"
    assert evaluate_property("eventually[0, 100] T > 25", trace).status == "unknown"
    r = evaluate_property("eventually[0, 30] T > 25", trace)
    assert r.status == "violated"
    t_max = trace.quantities["T"][trace.times <= 30].max()
    assert r.margin == pytest.approx(t_max - 25.0, abs=1e-9)        # closest approach
    assert r.counterexample.values["T"] == pytest.approx(t_max)
    ok = evaluate_property("eventually T >= 22", trace)
    assert ok.status == "holds" and ok.margin == pytest.approx(0.0, abs=1e-7)


def test_kleene_connectives_keep_unknown(thermo_trace):
    _, trace = thermo_trace
    both = evaluate_property("always[0, 60] T >= 0 and eventually T > 25", trace)
    assert both.status == "unknown"
    assert evaluate_property("always[0, 60] T >= 0 or eventually T > 25", trace).status == "holds"
    assert evaluate_property("always[0, 60] T >= 30 and eventually T > 25",
                             trace).status == "violated"
    assert evaluate_property("not eventually T > 25", trace).status == "unknown"


def test_complete_trace_decides_unbounded_operators(ball_trace):
    _, trace = ball_trace
    assert trace.complete
    r = evaluate_property("always h >= 0.5", trace)
    assert r.status == "violated"
    first = trace.times[np.argmax(trace.quantities["h"] < 0.5)]
    assert r.counterexample.time == pytest.approx(first)
    assert r.counterexample.mode == "fly"
    assert r.margin == pytest.approx(trace.quantities["h"].min() - 0.5, abs=1e-9)
    never = evaluate_property("eventually h > 20", trace)
    assert never.status == "violated" and never.margin == pytest.approx(-10.0, abs=1e-9)
    assert never.counterexample.time == 0.0


def test_duality_of_always_and_eventually(ball_trace, thermo_trace):
    for _, trace in (ball_trace, thermo_trace):
        for pred in ("h > 1", "v < -3") if "h" in trace.quantities else ("T > 20", "T < 19"):
            a = evaluate_property(f"not eventually[0, 20] {pred}", trace)
            b = evaluate_property(f"always[0, 20] not {pred}", trace)
            assert a.status == b.status
            assert a.margin == b.margin


def test_until_bounded_and_unbounded_agree(ball_trace):
    _, trace = ball_trace
    for p, q in [("h > 0.1", "v < -5"), ("v > -5", "in_mode(rest)"), ("h > 2", "h < 1")]:
        u = evaluate_property(f"({p}) until ({q})", trace)
        b = evaluate_property(f"({p}) until[0, 1e9] ({q})", trace)
        assert u.status == b.status and u.margin == pytest.approx(b.margin)
    assert evaluate_property("h > 0.1 until v < -5", trace).status == "holds"
    assert evaluate_property("v > -5 until in_mode(rest)", trace).status == "violated"


def test_bounded_window_semantics_on_a_line(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 50"\n')
    trace = execute(a, line_system(0.1), Case("c"))          # p = t, cut at t = 10
    r = evaluate_property("always[2, 4] p >= 2", trace)
    assert r.status == "holds" and r.margin == pytest.approx(0.0, abs=1e-9)
    r = evaluate_property("eventually[2, 4] p >= 3.5", trace)
    assert r.status == "holds" and r.margin == pytest.approx(0.5, abs=1e-9)
    r = evaluate_property("always[0, 5] (eventually[0, 1] p >= 6)", trace)
    assert r.status == "violated"                            # at t < 5, p + 1 < 6
    # the first failing inner `eventually` is at t = 0; its closest approach is at t = 1
    assert r.counterexample.time == pytest.approx(1.0)
    assert r.margin == pytest.approx(1.0 - 6.0)
    r = evaluate_property("always[0, 9.5] (eventually[0, 1] p >= 1)", trace)
    assert r.status == "holds"             # decided: a witness lies inside the observed part
    r = evaluate_property("always[9.1, 9.5] (eventually[0, 1] p >= 10.2)", trace)
    assert r.status == "unknown"           # no witness yet, and every window passes the end
    r = evaluate_property("always[9, 9.5] (eventually[0, 1] p >= 10.2)", trace)
    assert r.status == "violated"          # the window [9, 10] is fully observed


def test_robustness_alias_gives_metric_margin(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 7"\n')
    trace = execute(a, line_system(0.1), Case("c"))          # complete: ends in halt at p = 7
    r = evaluate_property("eventually near", trace)
    assert r.status == "holds" and r.margin == pytest.approx(2.0, abs=1e-7)   # p - 5 at p = 7
    r = evaluate_property("always not near", trace)
    assert r.status == "violated" and r.margin == pytest.approx(-2.0, abs=1e-7)
    assert 5.0 < r.counterexample.values["p"] <= 5.1 + 1e-9


def test_after_event_and_after_mode_entry(line_system, line_automaton):
    a = line_automaton('[[edge]]\nname = "stop"\nsource = "move"\ntarget = "halt"\n'
                       'guard = "p > 2"\nevent = "stop_cmd"\n')
    trace = execute(a, line_system(), Case("c", events=(("stop_cmd", 1.0), ("stop_cmd", 3.0))))
    r = evaluate_property("after stop_cmd: p >= 1", trace)      # at both receptions
    assert r.status == "holds" and r.margin == pytest.approx(0.0, abs=1e-9)
    r = evaluate_property("after stop_cmd: p >= 2", trace)      # false at the first (ignored) one
    assert r.status == "violated" and r.counterexample.time == pytest.approx(1.0)
    r = evaluate_property("after enter(halt): always p == 3", trace)
    assert r.status == "holds"
    r = evaluate_property("after enter(move): p == 0", trace)   # the initial entry counts
    assert r.status == "holds"


def test_after_an_event_that_never_happens_is_vacuous(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 2"\n')
    trace = execute(a, line_system(), Case("c"))
    r = evaluate_property("after stop_cmd: always p < 0", trace)
    assert r.status == "holds" and r.vacuous and r.margin is None and "never" in r.reason


def test_case_expectations_and_json(thermo_trace):
    th = load_automaton("thermostat")
    case = th.case("start_warm")
    trace = simulate_ode_automaton(th, case)
    res = evaluate_properties(th, trace, case)
    assert res["in_band"].status == "violated" and res["in_band"].expected == "violated"
    assert res["in_band"].as_expected
    assert res["in_band"].counterexample.time == 0.0
    text = json.dumps({k: r.to_dict() for k, r in res.items()})
    assert '"verdict": "violated"' in text


def test_missing_quantity_gives_unknown_with_reason(thermo_trace):
    _, trace = thermo_trace
    r = evaluate_property("always[0, 10] dist_rov > 1", trace)
    assert r.status == "unknown" and "dist_rov" in r.reason


# --------------------------------------------- three-valued logic on constructed traces

def _signal_trace(times, end_reason="t_final", **signals):
    """A one-mode trace carrying the given signals (``t`` included), ended for ``end_reason``."""
    times = np.asarray(times, dtype=float)
    n = len(times)
    quantities = {k: np.asarray(v, dtype=float) for k, v in signals.items()}
    quantities["t"] = times
    return Trace("constructed", None, times, np.zeros((n, 1)), np.zeros(n, dtype=int), ("m",),
                 quantities, [], [], [], end_reason, float(times[-1]))


# p > 0 everywhere and q > 0 nowhere on [0, 3]: nothing decides `p until q` before the cut
_CUT = dict(times=[0.0, 1.0, 2.0, 3.0], p=[1.0, 2.0, 1.5, 1.0], q=[-1.0, -2.0, -0.5, -1.0])


@pytest.mark.parametrize("formula", [
    "p > 0 until q > 0",
    "p > 0 until[0, inf] q > 0",
    "p > 0 until[1, inf] q > 0",
    "p > 0 until[0, 5] q > 0",
    "p > 0 until[2, 4] q > 0",
    "p > 0 until[4, 5] q > 0",           # the whole window lies past the cut
    "always p > 0",
    "always[0, 5] p > 0",
    "always[2, 3.5] p > 0",
    "eventually q > 0",
    "eventually[0, 5] q > 0",
    "eventually[3.5, 9] q > 0",
    "not (p > 0 until q > 0)",
    "always[0, 1] (p > 0 until q > 0)",
])
def test_undecided_formulas_on_a_cut_trace_are_unknown_with_no_margin(formula):
    trace = _signal_trace(**_CUT)
    r = evaluate_property(formula, trace)
    assert r.status == "unknown", (formula, r.status, r.margin)
    assert r.margin is None and r.counterexample is None
    assert "t_final = 3" in r.reason
    # the same signals on a complete trace decide every one of them
    done = evaluate_property(formula, _signal_trace(end_reason="terminal", **_CUT))
    assert done.status != "unknown"


def test_until_on_a_cut_trace_is_decided_only_by_what_was_observed():
    trace = _signal_trace(**_CUT)
    # the window [0, 3] is fully observed and q never holds in it
    r = evaluate_property("p > 0 until[0, 3] q > 0", trace)
    assert r.status == "violated" and r.margin == -0.5
    # p fails at t = 2 before any q: no continuation can save it
    failing = _signal_trace(_CUT["times"], p=[1.0, 1.0, -3.0, 1.0], q=_CUT["q"])
    for f in ("p > 0 until q > 0", "p > 0 until[0, 5] q > 0", "p > 0 until[1, inf] q > 0"):
        r = evaluate_property(f, failing)
        assert r.status == "violated" and r.margin is not None and r.margin < 0, f
        assert r.counterexample.time == 2.0
    # q holds at t = 2 with p before it: decided although the trace is cut
    witness = _signal_trace(_CUT["times"], p=_CUT["p"], q=[-1.0, -2.0, 0.25, -1.0])
    for f in ("p > 0 until q > 0", "p > 0 until[0, 5] q > 0", "p > 0 until[2, inf] q > 0"):
        r = evaluate_property(f, witness)
        assert r.status == "holds" and r.margin == 0.25, f
    # ... but not when the witness lies before the window
    r = evaluate_property("p > 0 until[2.5, 5] q > 0", witness)
    assert r.status == "unknown" and r.margin is None


def test_after_an_event_on_a_cut_trace_is_unknown_with_no_margin(line_system, line_automaton):
    a = line_automaton('[[edge]]\nname = "stop"\nsource = "move"\ntarget = "halt"\n'
                       'guard = "p > 50"\nevent = "stop_cmd"\n')
    trace = execute(a, line_system(), Case("c", events=(("stop_cmd", 1.0), ("stop_cmd", 3.0))))
    assert not trace.complete and trace.end_reason == "t_final"      # p = t, cut at t = 10
    for f in ("after stop_cmd: eventually p >= 20", "after stop_cmd: always p >= 0",
              "after stop_cmd: p >= 0 until p >= 20", "after stop_cmd: always[0, 8] p >= 0",
              "after stop_cmd: eventually[0, 9.5] p >= 20", "after enter(move): eventually p > 50"):
        r = evaluate_property(f, trace)
        assert r.status == "unknown" and r.margin is None, f
        assert r.counterexample is None and not r.vacuous, f
    # a violation at one occurrence decides it; the undecided other one does not matter
    r = evaluate_property("after stop_cmd: p >= 2 until p >= 20", trace)
    assert r.status == "violated" and r.counterexample.time == pytest.approx(1.0)


def _brute_until(times, p, q, bounds, complete):
    """(three-valued value, margin) of ``p > 0 until[a, b] q > 0`` at t = 0, from the definition:
    the best j in the window of min(q_j, min_{k < j} p_k); past the end of a cut trace each
    point is unknown (value 0), so an open window adds min(0, every observed p)."""
    a, b = bounds
    value, margin = -1.0, -math.inf
    for j in range(len(times)):
        if not (a - 1e-9 <= times[j] <= b + 1e-9):
            continue
        before_v = min([1.0] + [1.0 if p[k] > 0 else -1.0 for k in range(j)])
        before_r = min([math.inf] + [p[k] for k in range(j)])
        value = max(value, min(1.0 if q[j] > 0 else -1.0, before_v))
        margin = max(margin, min(q[j], before_r))
    if not complete and b > times[-1] + 1e-9:
        value = max(value, min([0.0] + [1.0 if v > 0 else -1.0 for v in p]))
    return value, margin


def test_until_verdict_and_margin_match_a_brute_force_max_min():
    rng = np.random.default_rng(20261215)
    decided = {"holds": 0, "violated": 0, "unknown": 0}
    for _ in range(400):
        n = int(rng.integers(1, 9))
        steps = rng.choice([0.0, 0.5, 1.0, 1.5], size=n - 1)  # 0: equal times, as at a jump
        times = np.concatenate(([0.0], np.cumsum(steps)))
        p = rng.normal(0.5, 1.0, n)
        q = rng.normal(-0.5, 1.0, n)
        complete = bool(rng.integers(2))
        trace = _signal_trace(times, "terminal" if complete else "t_final", p=p, q=q)
        lo = float(rng.choice([0.0, 0.5, 1.0, 2.0]))
        hi = float(rng.choice([lo, lo + 1.0, lo + 2.5, math.inf]))
        for bounds in ((0.0, math.inf), (lo, hi)):
            text = ("p > 0 until q > 0" if bounds == (0.0, math.inf)
                    else f"p > 0 until[{lo}, {hi}] q > 0")
            r = evaluate_property(text, trace)
            value, margin = _brute_until(times, p, q, bounds, complete)
            expected = {1.0: "holds", 0.0: "unknown", -1.0: "violated"}[value]
            assert r.status == expected, (text, times, p, q, complete)
            decided[expected] += 1
            if expected == "unknown":
                assert r.margin is None
            elif math.isfinite(margin):
                assert abs(r.margin - margin) <= 1e-12, (text, times, p, q, complete)
                assert (r.margin > 0) == (expected == "holds")
            else:
                assert r.margin is None     # an empty window: no robustness to report
    assert min(decided.values()) >= 50, decided        # every verdict was exercised


def test_until_at_every_trace_point_matches_the_brute_force_with_jumps():
    # at the second side of a jump (a point with the time of the one before it) the witness
    # must still lie at or after the point: the earlier point of the same time is the past
    rng = np.random.default_rng(7)
    for _ in range(200):
        n = int(rng.integers(2, 8))
        times = np.concatenate(([0.0], np.cumsum(rng.choice([0.0, 1.0], size=n - 1))))
        p = rng.normal(0.5, 1.0, n)
        q = rng.normal(-0.5, 1.0, n)
        complete = bool(rng.integers(2))
        trace = _signal_trace(times, "terminal" if complete else "t_final", p=p, q=q)
        lo = float(rng.choice([0.0, 1.0]))
        hi = float(rng.choice([lo, lo + 1.0, lo + 3.0]))
        for bounds in ((0.0, math.inf), (lo, hi)):
            node = parse_formula("p > 0 until q > 0" if bounds == (0.0, math.inf)
                                 else f"p > 0 until[{lo}, {hi}] q > 0")
            val, rob = _Evaluator(trace).sig(node)
            for i in range(n):
                t = times[i:] - times[i]
                want_v, want_r = _brute_until(t, p[i:], q[i:], bounds, complete)
                assert val[i] == want_v, (node.to_text(), i, times, p, q, complete)
                if math.isfinite(want_r):
                    assert abs(rob[i] - want_r) <= 1e-12, (node.to_text(), i, times, p, q)
