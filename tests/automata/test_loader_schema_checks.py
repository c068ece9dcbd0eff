"""Checks the loader leaves to the schema (issue 11 point 1): verdict words, event times, case
data keys and the horizon bound, each with its exact located message (file, table, key, line)."""

from __future__ import annotations

import pytest

from hybridverify.automata import load
from hybridverify.errors import InputError
from tests.automata.test_loader import BASE, MANEUVERS, QUANTITIES


def _error(tmp_path, text, **kw):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load(path, maneuvers=MANEUVERS, quantities=QUANTITIES, **kw)
    return err.value, str(path)


def _line(text, marker):
    return next(i for i, line in enumerate(text.splitlines(), 1) if marker in line)


def test_property_expect_is_a_declared_verdict(tmp_path):
    text = BASE.replace('formula = "after', 'expect = "hold"\nformula = "after')
    e, path = _error(tmp_path, text)
    assert e.file == path
    assert e.message == "unknown verdict `hold`" and e.hint == "did you mean `holds`?"
    assert e.location == (f"[[property]] #1 (leaves_zone) key `expect`, "
                          f"line {_line(text, 'expect = ')}")


def test_case_expect_values_are_declared_verdicts(tmp_path):
    text = BASE.replace("number = 1\n", 'number = 1\nexpect = { leaves_zone = "violatd" }\n')
    e, path = _error(tmp_path, text)
    assert e.file == path
    assert e.message == "unknown verdict `violatd`" and e.hint == "did you mean `violated`?"
    assert e.location == (f"[[case]] #1 key `expect.leaves_zone`, "
                          f"line {_line(text, 'expect = ')}")


def test_a_valid_case_expect_loads_as_words(tmp_path):
    path = tmp_path / "ok.toml"
    path.write_text(BASE.replace("number = 1\n",
                                 'number = 1\nexpect = { leaves_zone = "unknown" }\n'))
    case = load(path, maneuvers=MANEUVERS, quantities=QUANTITIES).case(1)
    assert case.expect == {"leaves_zone": "unknown"}


def test_event_time_is_declared_non_negative(tmp_path):
    text = BASE.replace("time = 30.0", "time = -1.0")
    e, path = _error(tmp_path, text)
    assert e.file == path
    assert e.message == "event at negative time -1: event time must be >= 0"
    assert e.location == f"[[case]] #1 key `events[0].time`, line {_line(text, 'events = [{')}"


def test_case_data_keys_are_located_at_the_key_path_with_the_case_label(tmp_path):
    text = BASE.replace("auv_position", "auv_postion")
    e, path = _error(tmp_path, text, case_keys=("auv_position", "current"))
    assert e.file == path
    assert e.message == "unknown case data key `auv_postion`"
    assert e.hint == "did you mean `auv_position`?"
    assert e.location == (f"[[case]] #1 (case1) key `data.auv_postion`, "
                          f"line {_line(text, 'data = ')}")


@pytest.mark.parametrize("where, old, new, shown", [
    ("[automaton] key `t_final`", "t_final = 100.0", "t_final = 1e300", "1e+300"),
    ("[[case]] #1 key `t_final`", "number = 1\n", "number = 1\nt_final = 2e6\n", "2e+06"),
])
def test_t_final_has_an_upper_bound(tmp_path, where, old, new, shown):
    text = BASE.replace(old, new)
    e, _ = _error(tmp_path, text)
    assert e.message == ("t_final must be positive and at most 1e6 s (runs are simulated "
                         f"sample by sample), got {shown}")
    assert e.location == f"{where}, line {_line(text, new.strip().splitlines()[-1])}"
