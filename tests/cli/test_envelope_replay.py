"""An envelope point's replay command reproduces its run: the `simulate` flags it writes give
the same case, the same LAUV and the same trace as running the point's RunInputs directly."""

import shlex

import numpy as np
import pytest

from hybridverify.check.run import load_problem, run_case, select_cases, with_overrides
from hybridverify.cli.cmd_simulate import run_inputs
from hybridverify.cli.main import build_parser
from hybridverify.vehicles.lauv import LAUV


def _replayed(command: str):
    tokens = shlex.split(command)
    assert tokens[:2] == ["hybridverify", "simulate"]
    args = build_parser().parse_args(tokens[1:])
    automaton = load_problem(args.problem)
    return automaton, *run_inputs(args, automaton)


def _direct(automaton, env, point):
    inputs = env.inputs(point)
    base = select_cases(automaton, env.base_case)[0]
    case = with_overrides(base, inputs.data, list(inputs.events))
    return case, (LAUV().scaled(inputs.factors) if inputs.factors else None), inputs


def _same_trace(a, b):
    assert a.modes == b.modes and a.outcome == b.outcome and a.duration == b.duration
    for key in set(a.series) & set(b.series):
        x, y = a.series[key], b.series[key]
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=key)
    assert {k: v.margin for k, v in a.properties.items()} == \
        {k: v.margin for k, v in b.properties.items()}


def test_docking_point_with_factor_replays_exactly(tmp_path):
    text = open(load_problem("problem1").source).read()
    old = "rov_surge = 0.0\n\n[envelope.start]"
    assert old in text
    path = tmp_path / "p1.toml"
    path.write_text(text.replace(old, "rov_surge = 0.0\nfactors = { Y_v = [0.8, 1.2] }\n"
                                      "\n[envelope.start]", 1).replace("t_final = 200.0",
                                                                        "t_final = 12.0", 1))
    automaton = load_problem(path)
    env = automaton.envelope
    point = env.point([0.37, 0.81, 0.55, 0.123, 0.9])
    assert point["k_Y_v"] != 1.0
    command = env.replay(str(path), point)
    assert "--factor=Y_v=" in command and "--auv-attitude=" in command
    replay_automaton, case, lauv = _replayed(command)
    direct_case, direct_lauv, inputs = _direct(automaton, env, point)
    assert case.data == direct_case.data and case.events == direct_case.events
    assert lauv == direct_lauv and lauv.Y_v == pytest.approx(LAUV().Y_v * point["k_Y_v"])
    _same_trace(run_case(replay_automaton, case, lauv=lauv),
                run_case(automaton, direct_case, lauv=direct_lauv))


def test_abort_point_replays_with_abort_at():
    automaton = load_problem("problem5")
    env = automaton.envelope
    point = env.point([0.5] * len(env.dims))
    command = env.replay("problem5", point)
    assert f"--abort-at={point['abort_at']!r}" in command
    _, case, lauv = _replayed(command)
    direct_case, _, _ = _direct(automaton, env, point)
    assert case.events == direct_case.events == (("abort_cmd", point["abort_at"]),)
    assert case.data == direct_case.data and lauv is None


def test_ode_point_replays_initial_values_and_constants():
    automaton = load_problem("bouncing_ball")
    env = automaton.envelope
    point = env.point([0.2, 0.9, 0.4])
    command = env.replay("bouncing_ball", point)
    assert "--set=h=" in command and "--set=c=" in command
    replay_automaton, case, lauv = _replayed(command)
    direct_case, _, _ = _direct(automaton, env, point)
    assert dict(case.initial) == dict(direct_case.initial) == {"h": point["h"], "v": 0.0}
    assert dict(case.constants) == {"c": point["c"], "g": point["g"]}
    a, b = run_case(replay_automaton, case), run_case(automaton, direct_case)
    _same_trace(a, b)
    nominal = run_case(automaton, select_cases(automaton, 1)[0])
    assert a.duration != nominal.duration        # the point's values took effect


def test_cli_replay_end_to_end(cli):
    automaton = load_problem("thermostat")
    env = automaton.envelope
    point = env.point([0.9, 0.1])
    code, out, err = cli(*shlex.split(env.replay("thermostat", point))[1:], "--json")
    assert code == 0, err
    import json
    got = json.loads(out)
    direct_case, _, _ = _direct(automaton, env, point)
    direct = run_case(automaton, direct_case)
    assert got["property_margins"] == {k: v.margin for k, v in direct.properties.items()}
    assert got["duration"] == direct.duration
