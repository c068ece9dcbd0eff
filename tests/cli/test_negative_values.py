"""Values that begin with a minus after a space (``--auv-position -60,25,-8``), as users type
them, for every command with a vector option: the CLI reads them as values, not options."""

import json

import pytest

from hybridverify.cli.args import attach_negative_values

FLAGS = {"--auv-position", "--current", "--case"}


@pytest.mark.parametrize("tokens, joined", [
    (["--auv-position", "-60,25,-8"], ["--auv-position=-60,25,-8"]),
    (["--auv-pos", "-60,25,-8"], ["--auv-pos=-60,25,-8"]),            # unambiguous prefix
    (["--current", "-.5,0,0", "--case", "1"], ["--current=-.5,0,0", "--case", "1"]),
    (["--current", "-1e3,0,0"], ["--current=-1e3,0,0"]),
    (["--json", "-60,25,-8"], ["--json", "-60,25,-8"]),               # --json takes no value
    (["--auv-position", "--json"], ["--auv-position", "--json"]),     # an option, not a value
    (["--", "--case", "-1"], ["--", "--case", "-1"]),                 # after --: left alone
    (["-1,2", "--case", "-2"], ["-1,2", "--case=-2"]),                # positionals untouched
])
def test_attach_negative_values(tokens, joined):
    assert attach_negative_values(tokens, FLAGS) == joined


def _simulate(cli, *args):
    code, stdout, stderr = cli("simulate", "problem1", "--case", "1", "--json", *args)
    assert code in (0, 1), stderr
    doc = json.loads(stdout)
    doc.pop("wall_seconds")         # the run's wall time differs from run to run
    return doc


def test_simulate_vectors_after_a_space_equal_the_joined_form(cli):
    spaced = _simulate(cli, "--auv-position", "-60,25,-8", "--auv-attitude", "0,0,-0.2",
                       "--current", "-0.1,0.2,0")
    joined = _simulate(cli, "--auv-position=-60,25,-8", "--auv-attitude=0,0,-0.2",
                       "--current=-0.1,0.2,0")
    default = _simulate(cli)
    assert spaced == joined
    assert spaced["dock_time"] != default["dock_time"]    # the overrides were applied


def test_reach_query_and_current_after_a_space(cli):
    code, stdout, stderr = cli("reach", "docking", "--query", "-1,0.1,0,0", "--time", "-3",
                               "--current-nominal", "-0.1,0.3")
    assert code == 0, stderr
    spaced = json.loads(stdout)
    code, stdout, stderr = cli("reach", "docking", "--query=-1,0.1,0,0", "--time=-3",
                               "--current-nominal=-0.1,0.3")
    assert code == 0, stderr
    assert spaced == json.loads(stdout)
    assert spaced["inside"] is False and spaced["margin"] < 0


def test_reach_negative_bound_reaches_the_validator(cli):
    code, stdout, stderr = cli("reach", "docking", "--query", "0,0,0,0",
                               "--current-bound", "-0.1,0.1")
    assert code == 2
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "inverted" in lines[0] and "expected one argument" not in stderr


def test_campaign_negative_value_reaches_the_validator(cli):
    code, stdout, stderr = cli("campaign", "problem1", "--over", "quick", "--samples", "-1e3")
    assert code == 2
    assert stderr.strip() == "hybridverify: error: --samples must be at least 1, got -1000"


def test_negative_case_number_still_reads_as_a_value(cli):
    code, stdout, stderr = cli("simulate", "problem1", "--case", "-1")
    assert code == 2
    assert "no case -1 in problem1" in stderr
