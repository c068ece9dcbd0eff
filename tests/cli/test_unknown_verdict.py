"""`check` on a problem whose verdict is `unknown`: exit 1, and 0 with --allow-unknown; the
output says unknown and never holds (the three verdicts of docs/automata-format.md)."""

from __future__ import annotations

import json

import pytest

# Heats towards 30 degC but switches off at 22, so T never passes 25; the property asks about
# [0, 100] s while the run is cut at t_final = 60 s, so no run of it can decide the property.
UNDECIDED = '''
[automaton]
name = "undecided_thermostat"
description = "A thermostat whose property reaches past its horizon."
t_final = 60.0

[constants]
K = 0.1
T_heater = 30.0
T_ambient = 10.0

[[variable]]
name = "T"
kind = "continuous"
range = [0.0, 40.0]
initial = 20.0

[[mode]]
name = "heating"
ode = { T = "K * (T_heater - T)" }
invariant = "T <= 22"

[[mode]]
name = "cooling"
ode = { T = "K * (T_ambient - T)" }
invariant = "T >= 18"

[[initial]]
target = "heating"

[[edge]]
source = "heating"
target = "cooling"
guard = "T >= 22"

[[edge]]
source = "cooling"
target = "heating"
guard = "T <= 18"

[[property]]
name = "gets_hot"
formula = "FORMULA"

[[case]]
name = "start_in_band"
number = 1
initial = { T = 20.0 }
'''


@pytest.fixture
def problem_file(tmp_path):
    def write(formula: str):
        path = tmp_path / "undecided.toml"
        path.write_text(UNDECIDED.replace("FORMULA", formula))
        return path
    return write


def test_an_unknown_verdict_exits_1_and_0_with_allow_unknown(cli, problem_file):
    path = problem_file("eventually[0, 100] T > 25")
    code, stdout, stderr = cli("check", path, "--no-report")
    assert code == 1, stderr
    assert "undecided_thermostat: UNKNOWN" in stdout and "gets_hot=unknown" in stdout
    assert "t_final = 60" in stdout                     # the reason is printed
    assert "HOLDS" not in stdout.upper()
    code, stdout, stderr = cli("check", path, "--no-report", "--allow-unknown")
    assert code == 0, stderr
    assert "undecided_thermostat: UNKNOWN" in stdout and "gets_hot=unknown" in stdout
    assert "HOLDS" not in stdout.upper()
    code, stdout, stderr = cli("check", path, "--no-report", "--allow-unknown", "--json")
    assert code == 0, stderr
    doc = json.loads(stdout)
    assert doc["verdict"] == "unknown"
    [case] = doc["cases"]
    gets_hot = case["properties"]["gets_hot"]
    assert gets_hot["verdict"] == "unknown" and gets_hot["margin"] is None
    assert "holds" not in json.dumps({k: v for k, v in doc.items() if k != "cases"})


def test_allow_unknown_does_not_excuse_a_violation(cli, problem_file):
    # the same question on a window the run covers is decided: violated, exit 1 regardless
    code, stdout, stderr = cli("check", problem_file("eventually[0, 50] T > 25"), "--no-report",
                               "--allow-unknown")
    assert code == 1, stderr
    assert "gets_hot=violated" in stdout and "COUNTEREXAMPLE" in stdout
