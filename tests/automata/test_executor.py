"""The executor: bisection of guard crossings, resets, events, priorities, invariants, Zeno."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hybridverify.automata import (
    Case, Executor, ODESystem, ZenoError, execute, load_automaton, loads, parse,
    simulate_ode_automaton,
)
from hybridverify.errors import InputError

G, C, V_STOP = 9.81, 0.8, 0.5


def analytic_bounces(h: float, n: int) -> np.ndarray:
    t1 = math.sqrt(2 * h / G)
    times = [t1]
    for k in range(1, n):
        times.append(times[-1] + 2 * C ** k * t1)
    return np.array(times)


# -------------------------------------------------------------------------- bouncing ball

@pytest.mark.parametrize("sample_time", [0.1, 0.05, 0.01, 0.0037])
def test_ball_bounce_times_match_analytic(sample_time):
    ball = load_automaton("bouncing_ball")
    trace = simulate_ode_automaton(ball, "drop10", sample_time=sample_time)
    bounces = trace.jump_times("bounce")
    impact0 = math.sqrt(2 * G * 10.0)
    expected_n = sum(1 for k in range(100) if impact0 * C ** k >= V_STOP)
    assert len(bounces) == expected_n == 15
    np.testing.assert_allclose(bounces, analytic_bounces(10.0, expected_n), rtol=0, atol=1e-5)
    # then it comes to rest at the next impact, in the terminal mode
    rest = trace.jump_times("stop")
    assert len(rest) == 1
    assert rest[0] == pytest.approx(analytic_bounces(10.0, expected_n + 1)[-1], abs=1e-5)
    assert trace.end_reason == "terminal" and trace.final_mode == "rest"
    assert trace.quantities["bounces"][-1] == 15
    assert not trace.invariant_violations


def test_ball_jump_times_do_not_depend_on_the_sample_time():
    ball = load_automaton("bouncing_ball")
    a = simulate_ode_automaton(ball, 1, sample_time=0.05).jump_times()
    b = simulate_ode_automaton(ball, 1, sample_time=0.0123).jump_times()
    np.testing.assert_allclose(a, b, rtol=0, atol=1e-7)


def test_ball_reset_flips_and_scales_velocity():
    ball = load_automaton("bouncing_ball")
    trace = simulate_ode_automaton(ball, "drop2")
    for j in trace.jumps:
        if j.edge.name == "bounce":
            assert j.state_before[1] < 0 < j.state_after[1]
            assert j.state_after[1] == pytest.approx(-C * j.state_before[1], rel=1e-12)
            assert abs(j.state_before[0]) < 1e-6


def test_ball_without_rest_edge_is_stopped_as_zeno():
    ball = load_automaton("bouncing_ball")
    bounce = dataclasses.replace(ball.edge("bounce"), guard=parse("h <= 0 and v < 0"))
    zeno_ball = dataclasses.replace(ball, edges=(bounce,))
    with pytest.raises(ZenoError) as err:
        simulate_ode_automaton(zeno_ball, "drop10", sample_time=0.01, t_final=30.0)
    e = err.value
    assert e.cycle == ("bounce",)
    t1 = math.sqrt(2 * 10.0 / G)
    assert e.time == pytest.approx(t1 * (1 + C) / (1 - C), abs=0.05)   # the Zeno point
    assert e.trace.end_reason == "zeno" and len(e.trace.jumps) > 100


ZENO_INSTANT = '''\
[automaton]
name = "pingpong"
initial_mode = "a"
t_final = 1.0
[[variable]]
name = "x"
kind = "continuous"
range = [0, 1]
[[mode]]
name = "a"
ode = { x = "0" }
[[mode]]
name = "b"
ode = { x = "0" }
[[edge]]
source = "a"
target = "b"
guard = "x >= 0"
[[edge]]
source = "b"
target = "a"
guard = "true"
'''


@pytest.mark.parametrize("max_jumps", [5, 100])
def test_jumping_back_and_forth_at_one_instant_is_a_zeno_error(max_jumps):
    a = loads(ZENO_INSTANT)
    with pytest.raises(ZenoError, match="at one instant") as err:
        simulate_ode_automaton(a, max_jumps=max_jumps)
    e = err.value
    assert set(e.cycle) == {"a->b", "b->a"} and len(e.cycle) == 2
    assert e.time == 0.0
    assert len(e.trace.jumps) == max_jumps + 1


# ----------------------------------------------------------------------------- thermostat

def test_thermostat_switches_at_analytic_times_and_stays_in_band():
    th = load_automaton("thermostat")
    trace = simulate_ode_automaton(th, "start_in_band", sample_time=0.05)
    k, heater, ambient, lo, hi = 0.1, 30.0, 10.0, 18.0, 22.0
    first = math.log((heater - 20.0) / (heater - hi)) / k
    heat = math.log((heater - lo) / (heater - hi)) / k
    cool = math.log((hi - ambient) / (lo - ambient)) / k
    expected = [first]
    while expected[-1] < 60:
        expected.append(expected[-1] + (cool if len(expected) % 2 else heat))
    expected = [t for t in expected if t <= 60]
    np.testing.assert_allclose(trace.jump_times(), expected, rtol=0, atol=1e-6)
    temps = trace.quantities["T"]
    assert temps.min() >= lo - 1e-6 and temps.max() <= hi + 1e-6
    assert trace.end_reason == "t_final" and trace.t_end == pytest.approx(60.0)
    assert not trace.invariant_violations
    assert trace.quantities["switches"][-1] == len(expected)
    assert trace.mode_sequence()[:3] == ["heating", "cooling", "heating"]


def test_thermostat_initial_edge_is_chosen_by_guard():
    th = load_automaton("thermostat")
    warm = simulate_ode_automaton(th, "start_warm")
    assert warm.modes[0] == "cooling"
    assert warm.jumps[0].source is None and warm.jumps[0].target == "cooling"
    cold = simulate_ode_automaton(th, Case("cold", initial={"T": 5.0}))
    assert cold.modes[0] == "heating"


# --------------------------------------------------------------- custom continuous system

def test_jump_time_is_located_by_bisection_independent_of_sample_time(line_system,
                                                                     line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 1.2345"\n')
    for ts in (0.1, 0.05, 0.013):
        trace = execute(a, line_system(ts), Case("c"))
        (jump,) = [j for j in trace.jumps if j.source == "move"]
        assert jump.time == pytest.approx(1.2345, abs=1e-8)
        assert jump.state_before[0] == pytest.approx(1.2345, abs=1e-8)
        assert trace.final_mode == "halt" and trace.complete


def test_protocol_calls_hold_once_per_sample_and_enter_mode_per_entry(line_system,
                                                                      line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 0.33"\n')
    system = line_system(0.1)
    execute(a, system, Case("c"))
    assert system.entries == [("move", 0.0), ("halt", pytest.approx(0.33, abs=1e-8))]
    move_holds = [t for m, t in system.holds if m == "move"]
    np.testing.assert_allclose(move_holds, [0.0, 0.1, 0.2, 0.3], atol=1e-12)


def test_events_enable_their_edge_only_at_their_instant(line_system, line_automaton):
    a = line_automaton('[[edge]]\nname = "stop"\nsource = "move"\ntarget = "halt"\n'
                       'guard = "p > 2"\nevent = "stop_cmd"\n')
    case = Case("c", events=(("stop_cmd", 1.234), ("stop_cmd", 3.21)))
    trace = execute(a, line_system(), case)
    assert [(e.time, e.accepted_by) for e in trace.events] == [(1.234, None), (3.21, "stop")]
    (jump,) = [j for j in trace.jumps if j.source]
    assert jump.time == pytest.approx(3.21, abs=1e-12)
    latch = trace.quantities["stop_cmd_received"]
    assert not latch[trace.times < 1.234].any() and latch[trace.times >= 1.234].all()


def test_latched_event_quantity_can_enable_a_later_jump(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\n'
                       'guard = "stop_cmd_received and p >= 4"\n')
    trace = execute(a, line_system(), Case("c", events=(("stop_cmd", 1.0),)))
    assert trace.events[0].accepted_by is None
    assert trace.jump_times().tolist() == [pytest.approx(4.0, abs=1e-8)]


def test_highest_priority_wins_and_ties_go_to_the_first_declared(line_system, line_automaton):
    extra = '''
[[mode]]
name = "other"
maneuver = "halt"
terminal = true
[[edge]]
name = "low"
source = "move"
target = "halt"
guard = "p >= 1"
[[edge]]
name = "high"
source = "move"
target = "other"
guard = "p >= 0.5"
priority = 2
'''
    a = line_automaton(extra)
    trace = execute(a, line_system(), Case("c"))
    assert [j.edge.name for j in trace.jumps if j.source] == ["high"]
    # both become enabled in the same instant: priority decides
    b = line_automaton(extra.replace('guard = "p >= 0.5"', 'guard = "p >= 1"'))
    assert [j.edge.name for j in execute(b, line_system(), Case("c")).jumps if j.source] == ["high"]
    # equal priority: the first declared fires
    c = line_automaton(extra.replace('guard = "p >= 0.5"', 'guard = "p >= 1"')
                       .replace("priority = 2", "priority = 0"), strict=True)
    assert [j.edge.name for j in execute(c, line_system(), Case("c")).jumps if j.source] == ["low"]
    assert any(f.code == "possibly-overlapping" for f in c.findings)


def test_resets_of_continuous_discrete_and_timer_variables(line_system, line_automaton):
    extra = '''
[[variable]]
name = "laps"
kind = "discrete"
range = [0, 100]
[[variable]]
name = "clock"
kind = "timer"
range = [0, 100]
[[edge]]
name = "wrap"
source = "move"
target = "move"
guard = "p >= 1"
reset = { p = "p - 1", laps = "laps + 1", clock = "0" }
[[edge]]
name = "done"
source = "move"
target = "halt"
guard = "laps >= 3 and clock >= 0.5"
priority = 1
'''
    a = line_automaton(extra)
    trace = execute(a, line_system(), Case("c"))
    wraps = trace.jump_times("wrap")
    np.testing.assert_allclose(wraps, [1.0, 2.0, 3.0], atol=1e-7)
    assert trace.jump_times("done")[0] == pytest.approx(3.5, abs=1e-7)
    assert trace.quantities["laps"][-1] == 3
    assert trace.quantities["p"].max() <= 1.0 + 1e-7
    after = trace.jumps[-2]
    assert after.state_after[0] == pytest.approx(0.0, abs=1e-7)


def test_t_mode_guard_fires_at_its_exact_time(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "t_mode >= 0.77"\n')
    trace = execute(a, line_system(0.05), Case("c"))
    assert trace.jump_times()[0] == pytest.approx(0.77, abs=1e-8)


def test_invariant_violation_is_recorded_not_raised(line_system, line_automaton, line_header):
    text = line_header.replace('params = { speed = 1.0 }',
                               'params = { speed = 1.0 }\ninvariant = "p < 3"')
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 50"\n',
                       header=text)
    trace = execute(a, line_system(), Case("c"))
    assert len(trace.invariant_violations) == 1
    v = trace.invariant_violations[0]
    assert v.mode == "move" and v.invariant == "p < 3" and 3.0 <= v.time <= 3.05 + 1e-9
    assert trace.end_reason == "t_final" and trace.t_end == pytest.approx(10.0)


def test_no_enabled_initial_edge_is_an_input_error():
    text = ('[automaton]\nname = "i"\nt_final = 1\n[[variable]]\nname = "x"\nkind = "continuous"\n'
            'range = [-5, 5]\n[[mode]]\nname = "a"\node = { x = "0" }\nterminal = true\n'
            '[[initial]]\ntarget = "a"\nguard = "x > 0"\n')
    a = loads(text)
    assert simulate_ode_automaton(a, Case("pos", initial={"x": 1.0})).modes[0] == "a"
    with pytest.raises(InputError, match="no initial edge is enabled"):
        simulate_ode_automaton(a, Case("neg", initial={"x": -1.0}))


def test_run_needs_a_horizon_and_known_case_names(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 50"\n')
    a = dataclasses.replace(a, t_final=None)
    with pytest.raises(InputError, match="t_final"):
        execute(a, line_system(), Case("c"))
    with pytest.raises(InputError, match="unknown event"):
        execute(a, line_system(), Case("c", events=(("nope", 1.0),)), t_final=1.0)
    with pytest.raises(InputError, match="unknown variable"):
        execute(a, line_system(), Case("c", initial={"q": 1.0}), t_final=1.0)


def test_trace_records_timeline_and_points(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 1"\n')
    trace = execute(a, line_system(0.25), Case("c"))
    assert trace.mode_sequence() == ["move", "halt"]
    tl = trace.timeline()
    assert [i.mode for i in tl] == ["move", "halt"]
    assert tl[0].end == pytest.approx(1.0) and tl[1].start == pytest.approx(1.0)
    assert np.all(np.diff(trace.times) >= 0)
    j = trace.jumps[-1]
    assert trace.modes[j.index] == "halt" and trace.modes[j.index - 1] == "move"
    assert trace.times[j.index] == trace.times[j.index - 1]
    pt = trace.point(0)
    assert pt["mode"] == "move" and pt["quantities"]["p"] == 0.0
    assert set(trace.quantities) >= {"p", "near", "t", "t_mode", "stop_cmd_received"}


def test_executor_is_reusable_across_cases(line_system, line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 2"\n')
    ex = Executor(a, line_system())
    t1 = ex.run(Case("a", initial={"p": 0.0})).jump_times()[0]
    t2 = ex.run(Case("b", initial={"p": 1.5})).jump_times()[0]
    assert t1 == pytest.approx(2.0, abs=1e-8) and t2 == pytest.approx(0.5, abs=1e-8)


def test_ode_system_rejects_maneuver_modes(line_automaton):
    a = line_automaton('[[edge]]\nsource = "move"\ntarget = "halt"\nguard = "p >= 2"\n')
    with pytest.raises(InputError, match="maneuver flow"):
        ODESystem(a)


def test_guard_evaluation_error_names_edge_time_and_mode(line_system, line_automaton):
    from hybridverify.automata import EvaluationError
    a = line_automaton('[[edge]]\nname = "div"\nsource = "move"\ntarget = "halt"\n'
                       'guard = "1 / (p - 0.5) > 100"\n')
    with pytest.raises(EvaluationError, match="guard of edge `div` at t = 0.5 s in mode `move`"):
        execute(a, line_system(0.5), Case("c"))
