"""An expression that fails on the values of a run, through the real CLI.

A division by zero, the square root of a negative number or an overflow in an ODE right-hand
side, a guard, an invariant or a reset is a defect of the input model: one line naming the
file, the table and key of the expression and the time, exit 2, no traceback (it used to be
an EvaluationError traceback and exit 1).  Also: a long flat chain checks as the short form.
"""

from pathlib import Path

import pytest
from file_edits import edited

ROOT = Path(__file__).resolve().parents[2]
GOOD = (ROOT / "hybridverify/data/examples/thermostat.toml").read_text()
HEATING_ODE = 'ode = { T = "K * (T_heater - T)" }'
OFF_GUARD = 'guard = "T >= T_high"\nreset = { switches = "switches + 1" }'
HEATING_INVARIANT = 'invariant = "T <= T_high"'


def _with(old: str, new: str) -> str:
    return edited(GOOD, old, new)


BAD = {
    "ODE divides by zero": (_with(HEATING_ODE, 'ode = { T = "T / 0" }'),
                            "key `ode.T`", "division by zero"),
    "ODE takes sqrt of a negative": (_with(HEATING_ODE, 'ode = { T = "sqrt(-1 - T)" }'),
                                     "key `ode.T`", "math domain error"),
    "ODE overflows": (_with(HEATING_ODE, 'ode = { T = "10 ** (T * 100)" }'),
                      "key `ode.T`", "math range error"),
    "guard divides by zero": (_with(OFF_GUARD, OFF_GUARD.replace('"T >= T_high"',
                                                                 '"T / (T - T) >= T_high"')),
                              "key `guard`", "division by zero"),
    "invariant divides by zero": (_with(HEATING_INVARIANT, 'invariant = "T / 0 <= T_high"'),
                                  "key `invariant`", "division by zero"),
    "reset divides by zero": (_with(OFF_GUARD, OFF_GUARD.replace('"switches + 1"',
                                                                 '"switches / 0"')),
                              "key `reset`", "division by zero"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_an_evaluation_error_is_a_one_line_input_error(name, cli, tmp_path):
    text, key, reason = BAD[name]
    path = tmp_path / "bad_model.toml"
    path.write_text(text)
    code, out, err = cli("check", path, "--no-report")
    assert code == 2, err
    assert "Traceback" not in err and "EvaluationError" not in err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("hybridverify: error: ")
    assert "bad_model.toml" in line and key in line and ", line " in line
    assert "cannot evaluate" in line and reason in line and " at t = " in line


def test_a_long_flat_chain_checks_as_the_short_form(cli, tmp_path):
    zeros = " + 0" * 1000 + " - 0" * 1000
    short = tmp_path / "short.toml"
    short.write_text(GOOD)
    long = tmp_path / "long.toml"
    long.write_text(_with(HEATING_ODE, f'ode = {{ T = "K * (T_heater - T){zeros}" }}')
                    .replace('formula = "always[0, 60] (T_low - 0.1 <= T <= T_high + 0.1)"',
                             f'formula = "always[0, 60] (T_low - 0.1 <= T <= T_high + 0.1'
                             f'{zeros})"', 1))
    code_short, out_short, err_short = cli("check", short, "--no-report", "--no-envelope")
    code_long, out_long, err_long = cli("check", long, "--no-report", "--no-envelope")
    assert "Traceback" not in err_long, err_long
    assert code_long == code_short == 0, err_long
    assert out_long.replace("long.toml", "short.toml") == out_short
