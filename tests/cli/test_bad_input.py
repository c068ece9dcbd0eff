"""Bad input through the real CLI: a one-line error naming the place, exit 2, no traceback."""

import os
import stat

import pytest

from hybridverify.cli.main import main

GOOD = (__import__("pathlib").Path(__file__).resolve().parents[2]
        / "hybridverify/data/automata/problem1.toml").read_text()


def assert_one_line_error(code, err, *needles):
    assert code == 2, err
    assert "Traceback" not in err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1, err
    for n in needles:
        assert n in lines[0], lines[0]


def test_missing_file(cli, tmp_path):
    code, out, err = cli("simulate", tmp_path / "nope.toml", "--case", "1")
    assert_one_line_error(code, err, "nope.toml")


def test_unknown_problem_name_suggests(cli):
    code, out, err = cli("check", "problem9", "--no-report")
    assert_one_line_error(code, err, "problem9", "did you mean")


def test_case_out_of_range(cli):
    code, out, err = cli("simulate", "problem1", "--case", "7")
    assert_one_line_error(code, err, "no case 7", "cases: 1, 2, 3")


@pytest.mark.parametrize("flag,value", [("--current", "0,nan,0"), ("--auv-position", "1,2"),
                                        ("--rov-surge", "-1"), ("--abort-at", "soon")])
def test_bad_flag_values(cli, flag, value):
    code, out, err = cli("simulate", "problem5", "--case", "1", flag, value)
    assert_one_line_error(code, err, flag)


def test_unwritable_output_directory(cli, tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(stat.S_IRUSR | stat.S_IXUSR)
    if os.access(locked, os.W_OK):   # running as root: permissions do not bind
        target = tmp_path / "file-not-dir"
        target.write_text("x")
        code, out, err = cli("check", "problem1", "--case", "1", "--out", target / "sub")
    else:
        code, out, err = cli("check", "problem1", "--case", "1", "--out", locked / "r")
    assert_one_line_error(code, err, "output")


def test_bad_format_and_usage(cli):
    code, out, err = cli("check", "problem1", "--format", "docx")
    assert_one_line_error(code, err, "docx")
    code, out, err = cli("simulate", "problem1")
    assert code == 2 and "Traceback" not in err
    code, out, err = cli("check", "problem1", "--jobs", "1.5", "--no-report")
    assert_one_line_error(code, err, "--jobs")


# -- malformed problem files: each its own message, exit 2, through main() -------------------
MALFORMED = {
    "toml syntax": ("[automaton\nname = 'x'", "line"),
    "unknown top-level key": (GOOD.replace("[automaton]", "[automaton]\nnmae = 'x'", 1), "nmae"),
    "unknown mode key": (GOOD.replace('maneuver = "los"', 'manuever = "los"', 1), "manuever"),
    "unknown maneuver": (GOOD.replace('maneuver = "los"', 'maneuver = "loss"', 1), "loss"),
    "bad maneuver param": (GOOD.replace("watch_radius = 2.0", "watch_radius = -2.0", 1),
                           "watch_radius"),
    "unknown maneuver param": (GOOD.replace("watch_radius = 2.0", "watch_radius = 2.0, foo = 1", 1),
                               "foo"),
    "unknown edge target": (GOOD.replace('target = "final_approach"', 'target = "finale"', 1),
                            "finale"),
    "unknown initial mode": (GOOD.replace('initial_mode = "approach"', 'initial_mode = "aproach"', 1),
                             "aproach"),
    "guard over undefined name": (GOOD.replace('guard = "maneuver_done"', 'guard = "manoeuvre_done"', 1),
                                  "manoeuvre_done"),
    "guard with code": (GOOD.replace('guard = "maneuver_done"',
                                     "guard = \"__import__('os').system('true')\"", 1), "guard"),
    "guard syntax": (GOOD.replace('guard = "maneuver_done"', 'guard = "maneuver_done and"', 1),
                     "guard"),
    "guard not boolean": (GOOD.replace('guard = "maneuver_done"', 'guard = "x_rel + 1"', 1),
                          "guard"),
    "property syntax": (GOOD.replace('formula = "eventually latched"', 'formula = "eventualy latched"', 1),
                        "formula"),
    "duplicate mode": (GOOD.replace('name = "missed"', 'name = "docked"', 1), "docked"),
    "unreachable mode": (GOOD + '\n[[mode]]\nname = "orphan"\nmaneuver = "docked"\nterminal = true\n',
                         "orphan"),
    "dead end mode": (GOOD.replace('[[mode]]\nname = "collided"\nmaneuver = "docked"\nterminal = true',
                                   '[[mode]]\nname = "collided"\nmaneuver = "docked"'), "collided"),
    "unknown case data key": (GOOD.replace("rov_surge = 0.0, current", "rov_speed = 0.0, current", 1),
                              "rov_speed"),
    "nan in case data": (GOOD.replace("auv_position = [-20.0, 10.0, -5.0]",
                                      "auv_position = [-20.0, nan, -5.0]", 1), "auv_position"),
    "short vector": (GOOD.replace("auv_position = [-20.0, 10.0, -5.0]", "auv_position = [-20.0, 10.0]", 1),
                     "auv_position"),
    "inverted speeds": (GOOD.replace("final_surge = 0.6, rov_surge = 0.0", "final_surge = 0.6, rov_surge = 0.9", 1),
                        "final_surge"),
    "unknown metadata key": (GOOD.replace("dock_radius = 0.5", "dock_radus = 0.5", 1), "dock_radus"),
    "bad plan value": (GOOD.replace("approach_length = 40.0", "approach_length = -40.0", 1),
                       "approach_length"),
    "no cases": (GOOD.split("[[case]]")[0], "case"),
    "negative t_final": (GOOD.replace("t_final = 200.0", "t_final = -1.0", 1), "t_final"),
    "acceptance angle out of range": (GOOD.replace("accept_angle_deg = 50.0",
                                                   "accept_angle_deg = 500.0", 1),
                                      "accept_angle_deg"),
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_malformed_problem_files(name, tmp_path, capsys):
    text, needle = MALFORMED[name]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code = main(["simulate", str(path), "--case", "1"])
    err = capsys.readouterr().err
    assert_one_line_error(code, err, needle, "bad.toml")


def test_malformed_messages_are_distinct(tmp_path, capsys):
    messages = set()
    for name, (text, _) in MALFORMED.items():
        path = tmp_path / "bad.toml"
        path.write_text(text)
        assert main(["simulate", str(path), "--case", "1"]) == 2
        messages.add(capsys.readouterr().err.strip())
    assert len(messages) == len(MALFORMED) >= 20
