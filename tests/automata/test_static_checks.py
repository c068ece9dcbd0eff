"""Static checks: references, reachability, dead ends, sampled overlap of guards."""

from __future__ import annotations

import dataclasses

from hybridverify.automata import check, loads, parse
from hybridverify.automata.model import ODE, Automaton, Edge, Maneuver, Mode, Variable
from hybridverify.automata.system import Quantity

HEADER = '''\
[automaton]
name = "c"
initial_mode = "a"
t_final = 10
[[variable]]
name = "x"
kind = "continuous"
range = [-10, 10]
[[mode]]
name = "a"
ode = { x = "1" }
[[mode]]
name = "b"
ode = { x = "0" }
terminal = true
[[mode]]
name = "c"
ode = { x = "0" }
terminal = true
'''


def codes(automaton):
    return [(f.severity, f.code) for f in automaton.findings]


def test_exclusive_guards_are_not_reported():
    a = loads(HEADER + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x >= 2"\n'
                       '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x < 2"\n')
    assert codes(a) == []


def test_overlapping_guards_with_equal_priority_are_possibly_overlapping():
    a = loads(HEADER + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 2"\n'
                       '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x > 3 and x < 3.2"\n')
    (f,) = a.findings
    assert f.code == "possibly-overlapping" and f.severity == "warning"
    assert "possibly overlapping" in f.message and "sampling" in f.message
    assert "a->b" in f.message and "a->c" in f.message
    witness = float(f.message.split("x=")[1].split()[0])
    assert 3 < witness < 3.2
    assert f.location and "line" in f.location


def test_different_priorities_or_events_are_not_overlapping():
    text = HEADER.replace('t_final = 10', 't_final = 10\nevents = ["go"]')
    a = loads(text + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 2"\npriority = 1\n'
                     '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x > 3"\n')
    assert "possibly-overlapping" not in [c for _, c in codes(a)]
    b = loads(text + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 2"\nevent = "go"\n'
                     '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x > 3"\n')
    assert "possibly-overlapping" not in [c for _, c in codes(b)]


def test_sampling_is_deterministic():
    text = HEADER + ('[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 2"\n'
                     '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x > 3"\n')
    assert [str(f) for f in loads(text).findings] == [str(f) for f in loads(text).findings]


def test_unsatisfiable_guard_is_a_warning():
    a = loads(HEADER + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 3 and x < 2"\n'
                       '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x > 5"\n')
    assert ("warning", "possibly-unsatisfiable") in codes(a)


def test_overlap_over_boolean_and_ranged_quantities():
    text = '''\
[automaton]
name = "q"
initial_mode = "a"
[[mode]]
name = "a"
maneuver = "m"
[[mode]]
name = "b"
maneuver = "m"
terminal = true
[[mode]]
name = "c"
maneuver = "m"
terminal = true
[[edge]]
source = "a"
target = "b"
guard = "inside_brs"
[[edge]]
source = "a"
target = "c"
guard = "dist < 5"
'''
    qs = {"inside_brs": Quantity("inside_brs", "boolean"),
          "dist": Quantity("dist", "number", (0.0, 100.0))}
    a = loads(text, maneuvers={"m"}, quantities=qs)
    assert ("warning", "possibly-overlapping") in codes(a)
    b = loads(text.replace('"dist < 5"', '"not inside_brs and dist < 5"'), maneuvers={"m"},
              quantities=qs)
    assert ("warning", "possibly-overlapping") not in codes(b)


def test_checks_on_a_programmatic_automaton():
    a = Automaton(
        name="p", variables=(Variable("x", "continuous", (0.0, 1.0)),),
        modes=(Mode("a", Maneuver("fly")), Mode("b", ODE({"x": parse("0")})),
               Mode("z", ODE({"y": parse("1")}), terminal=True)),
        edges=(Edge("a", "q", parse("x > 1")), Edge("a", "b", parse("w > 0"), event="go",
                                                     reset={"k": parse("1")})),
        initial_mode="a")
    found = {(f.code, f.message.split("`")[1]) for f in check(a, maneuvers={"swim"},
                                                              quantities=set())}
    assert ("unknown-mode", "a->q") in found
    assert ("unknown-event", "a->b") in found
    assert ("unknown-variable", "a->b") in found          # reset of k
    assert ("unknown-maneuver", "a") in found
    assert ("unknown-variable", "z") in found             # ODE of y
    assert ("unknown-name", "guard of edge ") in found or any(c == "unknown-name" for c, _ in found)
    assert ("unreachable-mode", "z") in found
    assert ("dead-end", "b") in found


def test_terminal_mode_with_exit_and_unused_event_are_warnings():
    text = HEADER.replace('t_final = 10', 't_final = 10\nevents = ["go", "unused"]')
    a = loads(text + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x > 2"\nevent = "go"\n'
                     '[[edge]]\nsource = "b"\ntarget = "c"\nguard = "x > 3"\n')
    assert ("warning", "terminal-exit") in codes(a)
    assert ("warning", "unused-event") in codes(a)
    assert all(s == "warning" for s, _ in codes(a))


def test_replace_keeps_checks_usable():
    a = loads(HEADER + '[[edge]]\nsource = "a"\ntarget = "b"\nguard = "x >= 2"\n'
                       '[[edge]]\nsource = "a"\ntarget = "c"\nguard = "x < 2"\n')
    b = dataclasses.replace(a, edges=a.edges[:1])
    assert ("error", "unreachable-mode") in [(f.severity, f.code) for f in check(b)]
