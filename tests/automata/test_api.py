"""The convenience API and the example files shipped as package data."""

from __future__ import annotations

import inspect

import pytest

import hybridverify.automata as A
from hybridverify.errors import InputError


def test_builtin_examples_are_found_by_name():
    names = A.builtin_names()
    assert {"bouncing_ball", "thermostat"} <= set(names)
    assert A.load_automaton("thermostat").name == "thermostat"
    assert A.load_automaton(names["bouncing_ball"]).name == "bouncing_ball"
    th = A.load_automaton("thermostat")                 # the shipped file, all of it
    assert th.source == str(names["thermostat"])
    assert names["thermostat"].parent.name == "examples"
    assert [m.name for m in th.modes] == ["heating", "cooling"]
    assert [e.name for e in th.edges] == ["off", "on"]
    assert [p.name for p in th.properties] == ["in_band", "keeps_heating"]
    ball = A.load_automaton(names["bouncing_ball"])
    assert [m.name for m in ball.modes] == ["fly", "rest"]
    assert [e.name for e in ball.edges] == ["bounce", "stop"]


def test_unknown_builtin_name_suggests_a_close_one():
    with pytest.raises(InputError) as err:
        A.load_automaton("thermostatt")
    assert err.value.hint == "did you mean `thermostat`?"


def test_simulate_by_case_name_number_or_default():
    th = A.load_automaton("thermostat")
    assert A.simulate_ode_automaton(th, "start_warm", t_final=1.0).case == "start_warm"
    assert A.simulate_ode_automaton(th, 2, t_final=1.0).case == "start_warm"
    assert A.simulate_ode_automaton(th, t_final=1.0).case == "start_in_band"
    with pytest.raises(InputError, match="no case `9`"):
        A.simulate_ode_automaton(th, 9)


def test_examples_load_cleanly_without_warnings():
    for name in ("bouncing_ball", "thermostat"):
        assert A.load_automaton(name).findings == ()


@pytest.mark.parametrize("fn", [A.load_automaton, A.load, A.loads, A.simulate_ode_automaton,
                                A.execute, A.check, A.evaluate_property, A.evaluate_properties,
                                A.parse, A.parse_formula])
def test_public_functions_reject_unknown_keyword_arguments(fn):
    sig = inspect.signature(fn)
    assert not any(p.kind is inspect.Parameter.VAR_KEYWORD for p in sig.parameters.values())
    with pytest.raises(TypeError):
        fn(**{"definitely_not_an_option": 1})
