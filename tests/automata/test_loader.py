"""The TOML loader: a valid file with maneuvers and events, and 40+ distinct malformed ones."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybridverify.automata import load, loads
from hybridverify.automata.expr import Name
from hybridverify.automata.model import Maneuver
from hybridverify.automata.system import Quantity
from hybridverify.automata.tomlpos import SourceMap
from hybridverify.errors import InputError

MANEUVERS = {"los": {"surge", "final_surge"}, "follow_track": None, "abort_escape": None}
QUANTITIES = {"dist_rov": Quantity("dist_rov", "number", (0.0, 200.0)),
              "dist_dock": Quantity("dist_dock", "number", (0.0, 200.0)),
              "in_safety_zone": Quantity("in_safety_zone", "boolean")}

BASE = '''\
[automaton]
name = "mini"
initial_mode = "approach"
events = ["abort_cmd"]
t_final = 100.0
outcomes = ["docked", "aborted"]

[constants]
r_safe = 5.0

[robustness]
in_safety_zone = "r_safe - dist_rov"

[[variable]]
name = "aborts"
kind = "discrete"
range = [0, 10]
initial = 0

[[mode]]
name = "approach"
maneuver = "los"
params = { surge = 1.5 }
invariant = "dist_rov >= 0"

[[mode]]
name = "escape"
maneuver = "abort_escape"
terminal = true

[[edge]]
name = "abort"
source = "approach"
target = "escape"
guard = "dist_dock > r_safe"
event = "abort_cmd"
reset = { aborts = "aborts + 1" }
priority = 1

[[property]]
name = "leaves_zone"
formula = "after enter(escape): eventually[0, 30] not in_safety_zone"

[[case]]
number = 1
expected = "aborted"
events = [{ name = "abort_cmd", time = 30.0 }]
data = { auv_position = [-20.0, 10.0, -5.0] }
'''

ODE_BASE = '''\
[automaton]
name = "ode"
initial_mode = "a"

[[variable]]
name = "x"
kind = "continuous"
range = [-10, 10]
initial = 1

[[variable]]
name = "n"
kind = "discrete"
range = [0, 5]

[[mode]]
name = "a"
ode = { x = "-x" }
terminal = true
'''


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


def _load(path: Path, **kw):
    kw.setdefault("maneuvers", MANEUVERS)
    kw.setdefault("quantities", QUANTITIES)
    return load(path, **kw)


def test_valid_file_loads(tmp_path):
    a = _load(write(tmp_path, BASE))
    assert a.name == "mini" and a.initial_mode == "approach" and a.events == ("abort_cmd",)
    assert a.mode("approach").flow == Maneuver("los", {"surge": 1.5})
    assert a.mode("escape").terminal
    e = a.edge("abort")
    assert e.event == "abort_cmd" and e.priority == 1 and set(e.reset) == {"aborts"}
    assert e.guard.to_text() == "dist_dock > r_safe"
    assert a.constants["r_safe"] == 5.0
    assert a.robustness_aliases["in_safety_zone"].to_text() == "r_safe - dist_rov"
    c = a.case(1)
    assert c.name == "case1" and c.events == (("abort_cmd", 30.0),) and c.expected == "aborted"
    assert c.data["auv_position"] == [-20.0, 10.0, -5.0]
    assert a.prop("leaves_zone").text.startswith("after enter(escape)")
    assert a.source == str(tmp_path / "bad.toml")
    assert "line 31" in a.locations["edge:abort"]


def test_guard_over_latched_event_quantity(tmp_path):
    text = BASE.replace('guard = "dist_dock > r_safe"\nevent = "abort_cmd"',
                        'guard = "abort_cmd_received and dist_dock > r_safe"')
    a = _load(write(tmp_path, text))
    assert Name("abort_cmd_received") in list(a.edge("abort").guard.children()[0:1])
    assert a.edge("abort").guard.to_text() == "abort_cmd_received and dist_dock > r_safe"
    assert a.edge("abort").event is None


def test_source_map_finds_tables_and_keys():
    src = SourceMap(BASE)
    assert src.line("automaton", None, "events") == 4
    assert src.line("mode", 1, "terminal") == 29
    assert src.line("edge", 0, "guard") == 35
    assert src.line("edge", 0, "reset.aborts") == 37
    assert src.line("case", 0) == 44
    assert src.line("mode", 7) is None


def sub(old: str, new: str, count: int = 1):
    def f(text: str) -> str:
        assert old in text, old
        return text.replace(old, new, count)
    return f


def append(extra: str):
    return lambda text: text + extra


# (id, mutation, message fragment, line marker (text of the line the location must give),
#  hint fragment, extra load kwargs)
BAD = [
    ("toml-syntax", sub('name = "mini"', 'name = "mini'), "TOML syntax error", None, None, {}),
    ("unknown-top-level", append("\n[modez]\nx = 1\n"), "unknown top-level key `modez`",
     "[modez]", "did you mean `mode`?", {}),
    ("no-automaton", lambda t: t.split("[constants]")[1].join(["[constants]", ""]),
     "missing [automaton] table", None, None, {}),
    ("unknown-automaton-key", sub("initial_mode =", "inital_mode ="), "unknown key `inital_mode`",
     "inital_mode", "did you mean `initial_mode`?", {}),
    ("no-name", sub('name = "mini"\n', ""), "[automaton] has no `name`", "[automaton]", None, {}),
    ("bad-kind", sub('kind = "discrete"', 'kind = "discret"'), "unknown variable kind `discret`",
     'kind = "discret"', "did you mean `discrete`?", {}),
    ("inverted-range", sub("range = [0, 10]", "range = [10, 0]"), "range of `aborts` is inverted",
     "range = [10, 0]", "[0, 10]", {}),
    ("nan-range", sub("range = [0, 10]", "range = [nan, 10]"), "must be finite, got nan",
     "range = [nan", "nan and inf", {}),
    ("inf-initial", sub("initial = 0", "initial = inf"), "must be finite, got inf",
     "initial = inf", None, {}),
    ("initial-outside-range", sub("initial = 0", "initial = 11"), "outside its range",
     "initial = 11", None, {}),
    ("duplicate-variable", sub("[[mode]]", '[[variable]]\nname = "aborts"\nkind = "discrete"\n'
                               'range = [0, 1]\n\n[[mode]]'), "duplicate variable `aborts`",
     None, "already declared", {}),
    ("duplicate-mode", sub('name = "escape"', 'name = "approach"'),
     "duplicate mode name `approach`",
     None, "already declared", {}),
    ("two-flows", sub('maneuver = "abort_escape"', 'maneuver = "abort_escape"\node = {}'),
     "has both `maneuver` and `ode`", None, None, {}),
    ("no-flow", sub('maneuver = "abort_escape"\n', ""), "mode `escape` has no flow", None,
     "maneuver", {}),
    ("unknown-maneuver", sub('maneuver = "abort_escape"', 'maneuver = "follow_trak"'),
     "unknown maneuver `follow_trak`", 'maneuver = "follow_trak"', "did you mean `follow_track`?",
     {}),
    ("unknown-param", sub("params = { surge = 1.5 }", "params = { surg = 1.5 }"),
     "maneuver `los` has no parameter `surg`", "params =", "did you mean `surge`?", {}),
    ("params-without-maneuver", sub('maneuver = "abort_escape"', 'params = { a = 1 }\node = {}'),
     "has `params` but no `maneuver`", None, None, {}),
    ("no-maneuvers-known", lambda t: t, "unknown maneuver `los`", 'maneuver = "los"',
     "no maneuvers are registered", {"maneuvers": None}),
    ("unknown-target", sub('target = "escape"', 'target = "escap"'), "edge target `escap` is not a "
     "mode", 'target = "escap"', "did you mean `escape`?", {}),
    ("guard-syntax", sub('"dist_dock > r_safe"', '"dist_dock >> r_safe"'), "bad guard", "guard =",
     None, {}),
    ("guard-unknown-name", sub('"dist_dock > r_safe"', '"dist_dok > r_safe"'),
     "uses unknown name `dist_dok`", "guard =", "did you mean `dist_dock`?", {}),
    ("guard-injection", sub('"dist_dock > r_safe"', '''"__import__('os').system('true')"'''),
     "strings are not allowed", "guard =", None, {}),
    ("guard-is-number", sub('"dist_dock > r_safe"', '"dist_dock + 1"'), "must be a condition",
     "guard =", "dist_dock + 1 > 0", {}),
    ("guard-type-mixup", sub('"dist_dock > r_safe"', '"in_safety_zone + 1 > 0"'),
     "`+` needs numbers, but `in_safety_zone` is a condition", "guard =", None, {}),
    ("undeclared-event", sub('event = "abort_cmd"', 'event = "abort"'),
     "undeclared event `abort`", 'event = "abort"', "did you mean `abort_cmd`?", {}),
    ("reset-unknown-var", sub('{ aborts = "aborts + 1" }', '{ abort = "1" }'),
     "reset of undeclared variable `abort`", "reset =", "did you mean `aborts`?", {}),
    ("reset-time", sub('{ aborts = "aborts + 1" }', '{ t = "0" }'), "`t` cannot be reset",
     "reset =", None, {}),
    ("priority-float", sub("priority = 1", "priority = 1.5"), "priority must be an integer",
     "priority = 1.5", None, {}),
    ("both-initials", append('\n[[initial]]\ntarget = "approach"\n'),
     "both `initial_mode` and [[initial]]", 'initial_mode = "approach"', None, {}),
    ("no-initial", sub('initial_mode = "approach"\n', ""), "no initial mode", "[automaton]",
     "initial_mode", {}),
    ("initial-mode-unknown", sub('initial_mode = "approach"', 'initial_mode = "aproach"'),
     "initial mode `aproach` does not exist", "initial_mode", "did you mean `approach`?", {}),
    ("property-unknown-event", sub("after enter(escape):", "after abort_cmdd:"),
     "names no declared event", "formula =", "did you mean `abort_cmd`?", {}),
    ("property-unknown-mode", sub("after enter(escape):", "after enter(escap):"),
     "`enter(escap)` names no mode", "formula =", "did you mean `escape`?", {}),
    ("property-temporal-in-arithmetic",
     sub('"after enter(escape): eventually[0, 30] not in_safety_zone"',
         '"(always dist_rov > 1) + 1 > 0"'), "temporal operator is used inside", "formula =",
     None, {}),
    ("property-inverted-bounds", sub("eventually[0, 30]", "eventually[30, 0]"),
     "inverted or empty", "formula =", None, {}),
    ("property-nested-after", sub('"after enter(escape): eventually[0, 30] not in_safety_zone"',
                                  '"always (after abort_cmd: dist_rov > 1)"'),
     "`after` must be the outermost operator", "formula =", None, {}),
    ("case-unknown-event", sub('events = [{ name = "abort_cmd"', 'events = [{ name = "abrt_cmd"'),
     "case event `abrt_cmd` is not declared", "events = [{", "did you mean `abort_cmd`?", {}),
    ("case-negative-event-time", sub("time = 30.0", "time = -1.0"), "at negative time",
     "events = [{", None, {}),
    ("case-no-id", sub("number = 1\n", ""), "case has neither `name` nor `number`", "[[case]]",
     None, {}),
    ("case-unknown-outcome", sub('expected = "aborted"', 'expected = "abortd"'),
     "unknown outcome `abortd`", 'expected = "abortd"', "did you mean `aborted`?", {}),
    ("case-expect-unknown-property",
     sub("number = 1\n", 'number = 1\nexpect = { leave = "holds" }\n'),
     "unknown property `leave`", "expect =", "did you mean `leaves_zone`?", {}),
    ("cases-required", lambda t: t.split("[[case]]")[0], "the automaton has no [[case]]", None,
     None, {"require_cases": True}),
    ("case-data-key", sub("auv_position", "auv_postion"), "unknown case data key `auv_postion`",
     "data =", "did you mean `auv_position`?", {"case_keys": {"auv_position", "current"}}),
    ("case-data-nan", sub("-5.0]", "nan]"), "non-finite number nan", "data =", None, {}),
    ("case-name-is-a-number", lambda t: t + '\n[[case]]\nname = "1"\nexpected = "aborted"\n',
     "case name `1` is also another case's number", 'name = "1"', "not a number of another", {}),
    ("alias-for-number", sub('in_safety_zone = "r_safe - dist_rov"', 'dist_rov = "1"'),
     "only boolean quantities take a robustness alias", 'dist_rov = "1"', None, {}),
    ("reserved-constant", sub("r_safe = 5.0", "r_safe = 5.0\nsqrt = 2.0"),
     "constant `sqrt` is a reserved word", "sqrt = 2.0", None, {}),
    ("constant-clashes-variable", sub("r_safe = 5.0", "r_safe = 5.0\naborts = 1.0"),
     "variable `aborts` clashes with the constant", None, None, {}),
    ("unreachable-mode", append('\n[[mode]]\nname = "orphan"\nmaneuver = "los"\nterminal = true\n'),
     "mode `orphan` is unreachable", ("[[mode]]", 3), "add an edge into it", {}),
    ("dead-end-mode", sub("terminal = true", "terminal = false"),
     "mode `escape` is not terminal and has no outgoing edge", ("[[mode]]", 2), "terminal = true",
     {}),
    ("mode-not-array", lambda t: t.replace("[[mode]]", "[mode]", 1).replace(
        '[[mode]]\nname = "escape"\nmaneuver = "abort_escape"\nterminal = true\n', ""),
     "`mode` must be an array of tables", None, "[[mode]]", {}),
    ("bad-variable-name", sub('name = "aborts"', 'name = "2x"'),
     "variable name `2x` is not a valid name", 'name = "2x"', None, {}),
    ("empty-guard", sub('"dist_dock > r_safe"', '""'), "empty guard", "guard =", None, {}),
    ("t-final-negative", sub("t_final = 100.0", "t_final = -1.0"), "t_final must be positive",
     "t_final = -1.0", None, {}),
    ("unknown-edge-key", sub("priority = 1", "priorty = 1"), "unknown key `priorty`",
     "priorty = 1", "did you mean `priority`?", {}),
]

ODE_BAD = [
    ("ode-discrete", sub('ode = { x = "-x" }', 'ode = { x = "-x", n = "1" }'),
     "ODE for discrete variable `n`", "ode = {", "timers grow at rate 1", {}),
    ("ode-missing-variable", sub('[[mode]]', '[[variable]]\nname = "y"\nkind = "continuous"\n'
                                 'range = [0, 1]\n\n[[mode]]'),
     "gives no ODE for continuous variable `y`", "ode = {", 'y = "0"', {}),
    ("ode-undeclared", sub('ode = { x = "-x" }', 'ode = { x = "-x", z = "1" }'),
     "ODE for undeclared variable `z`", "ode = {", None, {}),
    ("ode-sqrt-of-condition", sub('"-x"', '"sqrt(x > 1)"'), "`sqrt` needs numbers", "ode = {", None,
     {}),
]


def _line_of(text: str, marker: str | tuple[str, int]) -> int:
    marker, nth = marker if isinstance(marker, tuple) else (marker, 1)
    for i, line in enumerate(text.splitlines(), start=1):
        if marker in line:
            nth -= 1
            if nth == 0:
                return i
    raise AssertionError(f"marker {marker!r} not in text")


@pytest.mark.parametrize("case", BAD + ODE_BAD, ids=[b[0] for b in BAD + ODE_BAD])
def test_malformed_file_is_an_input_error(tmp_path, case):
    _id, mutate, fragment, marker, hint, kw = case
    base = ODE_BASE if case in ODE_BAD else BASE
    text = mutate(base)
    path = write(tmp_path, text)
    with pytest.raises(InputError) as err:
        if case in ODE_BAD:
            load(path, **kw)
        else:
            _load(path, **kw)
    e = err.value
    assert fragment in e.message, e.one_line()
    assert e.file == str(path)
    assert e.location, e.one_line()
    if marker is not None:
        assert f"line {_line_of(text, marker)}" in e.location, e.one_line()
    if hint is not None:
        assert e.hint and hint in e.hint, e.one_line()


def test_every_malformed_file_has_its_own_message(tmp_path):
    messages = set()
    for case in BAD + ODE_BAD:
        _id, mutate, _f, _m, _h, kw = case
        base = ODE_BASE if case in ODE_BAD else BASE
        path = write(tmp_path, mutate(base))
        with pytest.raises(InputError) as err:
            if case in ODE_BAD:
                load(path, **kw)
            else:
                _load(path, **kw)
        messages.add(err.value.message)
    assert len(BAD + ODE_BAD) >= 40
    assert len(messages) == len(BAD + ODE_BAD)


def test_missing_file(tmp_path):
    with pytest.raises(InputError, match="not found") as err:
        load(tmp_path / "nope.toml")
    assert err.value.file.endswith("nope.toml")


def test_toml_syntax_error_has_line():
    with pytest.raises(InputError) as err:
        loads('[automaton]\nname = "x"\nbad line here\n', file="s.toml")
    assert "line 3" in err.value.location and err.value.file == "s.toml"


def test_location_names_table_path_and_key(tmp_path):
    text = BASE.replace('"dist_dock > r_safe"', '"dist_dok > r_safe"')
    with pytest.raises(InputError) as err:
        _load(write(tmp_path, text))
    loc = err.value.location
    assert loc.startswith("[[edge]] #1 (abort) key `guard`, line 35")


def test_non_strict_keeps_error_findings(tmp_path):
    text = BASE + '\n[[mode]]\nname = "orphan"\nmaneuver = "los"\nterminal = true\n'
    a = _load(write(tmp_path, text), strict=False)
    codes = [(f.severity, f.code) for f in a.findings]
    assert ("error", "unreachable-mode") in codes


def test_quantities_as_plain_names_are_untyped(tmp_path):
    a = load(write(tmp_path, BASE), maneuvers=MANEUVERS,
             quantities=["dist_rov", "dist_dock", "in_safety_zone"])
    assert a.name == "mini"
    # untyped: a condition used as a number passes here, and is a type error when typed
    text = BASE.replace('guard = "dist_dock > r_safe"',
                        'guard = "in_safety_zone + dist_dock > r_safe"')
    a = load(write(tmp_path, text), maneuvers=MANEUVERS,
             quantities=["dist_rov", "dist_dock", "in_safety_zone"])
    assert a.edge("abort").guard.to_text() == "in_safety_zone + dist_dock > r_safe"
    with pytest.raises(InputError, match="`in_safety_zone` is a condition"):
        _load(write(tmp_path, text))


def test_maneuver_registry_forms(tmp_path):
    import dataclasses

    @dataclasses.dataclass
    class LOSParams:
        surge: float = 1.0
        final_surge: float = 0.5

    def factory(params=None):  # a registry of factories allows any parameters
        return params

    path = write(tmp_path, BASE)
    for registry in ({"los": LOSParams, "abort_escape": None},
                     {"los": factory, "abort_escape": factory}):
        a = load(path, maneuvers=registry, quantities=QUANTITIES)
        assert a.name == "mini"
        assert a.mode("approach").flow == Maneuver("los", {"surge": 1.5})
        assert a.mode("escape").flow == Maneuver("abort_escape", {})
    bad = write(tmp_path, BASE.replace("surge = 1.5", "surgee = 1.5"))
    with pytest.raises(InputError, match="no parameter `surgee`"):
        load(bad, maneuvers={"los": LOSParams, "abort_escape": None}, quantities=QUANTITIES)


def test_loader_rejects_unknown_keyword_arguments(tmp_path):
    with pytest.raises(TypeError):
        load(write(tmp_path, BASE), maneuver=MANEUVERS)  # type: ignore[call-arg]


def test_the_documented_example_loads():
    doc = Path(__file__).resolve().parents[2] / "docs" / "automata-format.md"
    text = doc.read_text().split("```toml\n", 1)[1].split("```", 1)[0]
    a = loads(text, file=str(doc), maneuvers={"los": {"surge"}, "abort_escape": None},
              quantities=QUANTITIES)
    assert a.edge("abort").event == "abort_cmd" and a.mode("escape").terminal
    assert a.findings == ()
