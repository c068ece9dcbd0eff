"""The envelope of an ODE automaton (hybridverify.automata.envelope): the unit cube to a
rounded named point, the point to RunInputs, the replay command, and the loader's field."""

import math
import pickle

import pytest

from hybridverify.automata import load_automaton, loads
from hybridverify.automata.envelope import (Envelope, EnvelopeDim, OdeEnvelope, RunInputs,
                                            event_column, round_input)
from hybridverify.errors import InputError

BALL = open(load_automaton("bouncing_ball").source).read()


def test_the_loader_sets_the_envelope_of_an_ode_automaton():
    env = load_automaton("bouncing_ball").envelope
    assert isinstance(env, OdeEnvelope) and isinstance(env, Envelope)
    assert env.dims == (EnvelopeDim("h", 0.5, 10.0, "m"), EnvelopeDim("c", 0.7, 0.85, ""),
                        EnvelopeDim("g", 9.78, 9.83, ""))
    assert env.fixed == {"v": 0.0} and env.runs == 100 and env.base_case == 1
    assert env.properties == ("above_ground", "comes_to_rest", "energy_does_not_grow")
    assert "10 m" in env.claim


def test_a_file_without_an_envelope_has_none():
    text = BALL.split("\n[envelope]")[0]
    assert "[envelope" not in text
    assert loads(text).envelope is None


def test_point_is_rounded_and_maps_the_cube_corners_to_the_bounds():
    env = load_automaton("bouncing_ball").envelope
    assert env.point([0.0, 0.0, 0.0]) == {"h": 0.5, "v": 0.0, "c": 0.7, "g": 9.78}
    assert env.point([1.0, 1.0, 1.0]) == {"h": 10.0, "v": 0.0, "c": 0.85, "g": 9.83}
    p = env.point([1 / 3, 1 / 7, 0.5])
    assert p["h"] == round(0.5 + 9.5 / 3, 6) and p["c"] == round(0.7 + 0.15 / 7, 6)
    assert env.point([-1.0, 2.0, 0.5])["h"] == 0.5      # clipped to the cube
    with pytest.raises(ValueError):
        env.point([0.5, 0.5])


def test_inputs_are_plain_picklable_data():
    env = load_automaton("bouncing_ball").envelope
    run = env.inputs(env.point([0.5, 0.5, 0.5]))
    assert run == RunInputs(data={"initial": {"h": 5.25, "v": 0.0},
                                  "constants": {"c": 0.775, "g": 9.805}})
    assert pickle.loads(pickle.dumps(run)) == run
    assert pickle.loads(pickle.dumps(env)).point([0.1, 0.2, 0.3]) == env.point([0.1, 0.2, 0.3])


def test_event_windows_become_event_columns():
    text = BALL.replace("[automaton]\n", '[automaton]\nevents = ["kick"]\n', 1) \
        + "events = { kick = [1.0, 5.0] }\n"
    env = loads(text).envelope
    assert env.dims[-1] == EnvelopeDim("kick_at", 1.0, 5.0, "s")
    p = env.point([0.0, 0.0, 0.0, 0.5])
    assert env.inputs(p).events == (("kick", 3.0),)
    assert env.replay("ball.toml", p).endswith("--event=kick=3.0")
    with pytest.raises(InputError, match="past t_final = 20 s"):
        loads(text.replace("kick = [1.0, 5.0]", "kick = [1.0, 25.0]"))


def test_to_dict_is_json_able():
    import json
    d = load_automaton("thermostat").envelope.to_dict()
    assert json.loads(json.dumps(d)) == d
    assert d["dims"] == [["T", 18.0, 22.0, "degC"], ["K", 0.08, 0.12, ""]]


def test_rounding_and_event_columns():
    assert event_column("abort_cmd") == "abort_at" and event_column("door") == "door_at"
    assert round_input("x", 1.234567) == 1.2346 and round_input("abort_at", 1.23456) == 1.235
    assert round_input("k_Y_v", 1.23456789) == 1.234568 and round_input("ucx", -1e-9) == 0.0
    assert math.copysign(1.0, round_input("x", -0.00001)) == 1.0     # no -0.0


def test_a_supervisor_loaded_without_the_simulation_layer_keeps_no_envelope():
    from hybridverify.sim.docking_system import loader_registry
    maneuvers, quantities, _builder = loader_registry()
    a = load_automaton("problem1", maneuvers=maneuvers, quantities=quantities)
    assert a.envelope is None
