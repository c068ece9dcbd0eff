"""Flag values through the real CLI: every command parses them with ``cli/args.py``, so a bad
value gives the same one-line message form everywhere (exit 2, no traceback)."""

import json

import pytest

from hybridverify.cli.args import count, floats, number
from hybridverify.errors import InputError


def one_error_line(code, err):
    assert code == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


@pytest.mark.parametrize("argv, message", [
    # one vector form, with the count the flag needs
    (["simulate", "problem5", "--case", "1", "--auv-position", "1,2"],
     "--auv-position needs 3 comma-separated finite numbers, got `1,2`"),
    (["simulate", "problem5", "--case", "1", "--current", "0,nan,0"],
     "--current needs 3 comma-separated finite numbers, got `0,nan,0`"),
    (["reach", "docking", "--query", "0,0,0"],
     "--query needs 4 comma-separated finite numbers, got `0,0,0`"),
    (["reach", "docking", "--query", "0,0,0,0", "--current-nominal", "0,x"],
     "--current-nominal needs 2 comma-separated finite numbers, got `0,x`"),
    # one number: singular, never "1 comma-separated numbers"
    (["simulate", "problem5", "--case", "1", "--abort-at", "soon"],
     "--abort-at needs a finite number, got `soon`"),
    (["reach", "docking", "--query", "0,0,0,0", "--time", "inf"],
     "--time needs a finite number, got `inf`"),
    (["simulate", "problem5", "--case", "1", "--rov-surge", "-1"],
     "--rov-surge must be at least 0, got -1"),
    # whole numbers: 1.5 and x are refused as such, bounds shown as integers
    (["check", "problem1", "--jobs", "1.5", "--no-report"],
     "--jobs needs a whole number, got `1.5`"),
    (["table", "--jobs", "x"], "--jobs needs a whole number, got `x`"),
    (["certify", "problem1", "-o", "{tmp}/c.json", "--jobs", "2.5"],
     "--jobs needs a whole number, got `2.5`"),
    (["campaign", "problem3", "--over", "quick", "--grid", "0", "--out", "{tmp}/o"],
     "--grid must be at least 1, got 0"),
    (["campaign", "problem3", "--over", "quick", "--grid", "x=1.5,y=2", "--out", "{tmp}/o"],
     "--grid x needs a whole number, got `1.5`"),
    (["campaign", "problem3", "--over", "quick", "--samples", "1.5", "--out", "{tmp}/o"],
     "--samples needs a whole number, got `1.5`"),
    # the executor choice, checked by CampaignOptions, with the close match
    (["campaign", "problem3", "--over", "quick", "--executor", "dsk", "--out", "{tmp}/o"],
     "unknown executor `dsk` (did you mean `dask`?)"),
])
def test_bad_flag_value_is_one_line_naming_the_flag(cli, tmp_path, argv, message):
    code, out, err = cli(*[a.replace("{tmp}", str(tmp_path)) for a in argv])
    line = one_error_line(code, err)
    assert line == f"hybridverify: error: {message}" or line.startswith(
        f"hybridverify: error: {message} ("), line
    assert not (tmp_path / "o").exists()        # refused before anything was written


def test_parsers_accept_what_they_promise():
    assert floats(" -60, 25,-8 ", 3, "--auv-position") == [-60.0, 25.0, -8.0]
    assert number("-.5", "--time") == -0.5
    assert count("3", "--jobs") == 3 and count("1e3", "--samples") == 1000
    assert isinstance(count("2.0", "--jobs"), int)


@pytest.mark.parametrize("call, message", [
    (lambda: floats("1,2", 1, "--x"), "--x needs a finite number, got `1,2`"),
    (lambda: floats("1", 2, "--x"), "--x needs 2 comma-separated finite numbers, got `1`"),
    (lambda: number("0.25", "--x", minimum=0.5), "--x must be at least 0.5, got 0.25"),
    (lambda: count("nan", "--n"), "--n needs a whole number, got `nan`"),
    (lambda: count("inf", "--n"), "--n needs a whole number, got `inf`"),
    (lambda: count("0", "--n"), "--n must be at least 1, got 0"),
])
def test_parser_messages(call, message):
    with pytest.raises(InputError) as exc:
        call()
    assert exc.value.message == message


def bad_campaign(tmp_path, **fields):
    d = tmp_path / "camp"
    d.mkdir()
    summary = {"problem": "problem3", "campaign": "quick", "fraction_docked": 0.5,
               "runs": {"planned": 2, "done": 2, "completed": 2, "failed": 0},
               "outcomes": {"docked": 1, "missed": 1}, **fields}
    (d / "summary.json").write_text(json.dumps(summary))
    (d / "summary.md").write_text("# Campaign quick\n")
    return d


def test_malformed_campaign_summary_is_refused_before_the_check(cli, tmp_path):
    camp = bad_campaign(tmp_path, runs="x")
    out = tmp_path / "report"
    code, stdout, err = cli("check", "problem3", "--case", "1", "--campaign", camp,
                            "--out", out)
    line = one_error_line(code, err)
    assert str(camp / "summary.json") in line
    assert "`runs` must be a whole number" in line and 'got "x"' in line
    assert "rerun `hybridverify campaign`" in line
    assert not out.exists() and stdout == ""
