"""A bad `[envelope]` table through the real CLI: a one-line error at file, table, key and
line, exit 2 (each from an exact edit of a shipped file, tests/cli/file_edits.py)."""

from pathlib import Path

import pytest

from hybridverify.cli.main import main
from tests.cli.file_edits import edited
from tests.cli.test_bad_input import assert_one_line_error

DATA = Path(__file__).resolve().parents[2] / "hybridverify/data"
P3 = (DATA / "automata/problem3.toml").read_text()
P4 = (DATA / "automata/problem4.toml").read_text()
P5 = (DATA / "automata/problem5.toml").read_text()
BALL = (DATA / "examples/bouncing_ball.toml").read_text()

BAD = {
    "inverted range": (P3, "x = [-70.0, -10.0]\ny = [-20.0, 20.0]\nz = 0.0\n\n[envelope.heading]",
                       "x = [-10.0, -70.0]\ny = [-20.0, 20.0]\nz = 0.0\n\n[envelope.heading]",
                       ("inverted", "[envelope.start]", "line")),
    "unknown key": (P3, "[envelope.heading]\ndeg", "[envelope.heading]\ndegs = 1.0\ndeg",
                    ("degs", "did you mean `deg`", "[envelope.heading]")),
    "unknown envelope key": (P3, "runs = 300\nbase_case = 1", "rnus = 300\nbase_case = 1",
                             ("rnus", "did you mean `runs`", "[envelope]")),
    "current beyond the LAUV": (P5, "speed = [0.0, 0.81]", "speed = [0.0, 1.6]",
                                ("current up to 1.6 m/s", "make good through the water",
                                 "[envelope.current] key `speed`")),
    "event window past t_final": (P5, "abort_cmd = [0.0, 300.0]", "abort_cmd = [0.0, 400.0]",
                                  ("past t_final = 300 s", "abort_cmd")),
    "unknown event": (P5, "abort_cmd = [0.0, 300.0]", "abort_cdm = [0.0, 300.0]",
                      ("unknown input event `abort_cdm`", "did you mean `abort_cmd`")),
    "start overlapping the ROV body": (P4, "r = [1.95, 28.95]", "r = [1.0, 28.95]",
                                       ("overlaps the ROV body", "[envelope.start]")),
    "box start overlapping the ROV body": (P3, "x = [-70.0, -10.0]", "x = [-70.0, 1.0]",
                                           ("overlaps the ROV body",)),
    "unknown derivative": (P3, "rov_surge = 0.3\n\n[envelope.start]",
                           "rov_surge = 0.3\nfactors = { Yv = [0.8, 1.2] }\n\n[envelope.start]",
                           ("unknown hydrodynamic derivative `Yv`", "did you mean `Y_v`")),
    "unknown property": (P5, 'properties = ["safe_outcome",', 'properties = ["safe_outcom",',
                         ("unknown property `safe_outcom`",)),
    "base case with a current change": (P5, "runs = 300\nbase_case = 2", "runs = 300\nbase_case = 4",
                                        ("changes the current", "current_change")),
    "unknown base case": (P3, "runs = 300\nbase_case = 1", "runs = 300\nbase_case = 9",
                          ("`base_case` 9",)),
    "missing claim": (P3, 'claim = "docks without', '# claim = "docks without',
                      ("[envelope] has no `claim`",)),
    "ROV as fast as the final approach": (P3, "rov_surge = 0.3\n\n[envelope.start]",
                                          "rov_surge = [0.3, 1.0]\n\n[envelope.start]",
                                          ("final_surge",)),
    "annulus without bearing": (P4, "bearing_deg = [-180.0, 180.0]\n", "",
                                ("needs `bearing_deg`",)),
    "ode: unknown variable": (BALL, "initial = { h = [0.5, 10.0]", "initial = { hh = [0.5, 10.0]",
                              ("`hh` is not a variable", "did you mean `h`")),
    "ode: initial range outside the variable's": (BALL, "h = [0.5, 10.0]", "h = [0.5, 200.0]",
                                                  ("leaves its range",)),
    "ode: unknown constant": (BALL, "uncertain = { c =", "uncertain = { cc =",
                              ("`cc` is not a constant", "did you mean `c`")),
    "ode: inverted range": (BALL, "c = [0.7, 0.85]", "c = [0.85, 0.7]", ("inverted",)),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_envelope(name, tmp_path, capsys):
    text, old, new, needles = BAD[name]
    path = tmp_path / "bad.toml"
    path.write_text(edited(text, old, new))
    code = main(["simulate", str(path), "--case", "1"])
    assert_one_line_error(code, capsys.readouterr().err, "bad.toml", *needles)


def test_the_shipped_files_load_with_their_envelopes():
    from hybridverify.check.run import load_problem
    for name in ("problem1", "problem2", "problem3", "problem4", "problem5", "bouncing_ball",
                 "thermostat"):
        env = load_problem(name).envelope
        assert env is not None and env.dims and env.claim and env.runs >= 100, name


@pytest.mark.parametrize("problem,flag,needles", [
    ("bouncing_ball", "--set=hh=3.0", ("`hh`", "did you mean `h`")),
    ("bouncing_ball", "--set=h=500", ("outside the range",)),
    ("bouncing_ball", "--set=h", ("--set needs NAME=VALUE",)),
    ("bouncing_ball", "--set=c=nan", ("--set c",)),
    ("bouncing_ball", "--event=kick=1.0", ("not an input event",)),
    ("bouncing_ball", "--factor=Y_v=1.1", ("runs no vehicle",)),
    ("problem1", "--factor=Yv=1.1", ("`Yv`", "did you mean `Y_v`")),
    ("problem1", "--factor=Y_v=0", ("must be positive",)),
])
def test_bad_replay_flags(problem, flag, needles, capsys):
    code = main(["simulate", problem, "--case", "1", flag])
    assert_one_line_error(code, capsys.readouterr().err, *needles)
