"""Docking-problem input errors keep their place: a mode's maneuver parameters and the modes
named in [automaton.metadata] are located at file, table, key and line."""

from __future__ import annotations

from pathlib import Path

import pytest

from hybridverify.check.run import load_problem
from hybridverify.cli.main import main
from hybridverify.errors import InputError

PROBLEM1 = (Path(__file__).resolve().parents[2] / "hybridverify" / "data" / "automata"
            / "problem1.toml").read_text()


def _line(text: str, marker: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if marker in line)


def _error(tmp_path: Path, old: str, new: str) -> tuple[InputError, str, Path]:
    assert old in PROBLEM1
    text = PROBLEM1.replace(old, new, 1)
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_problem(path)
    return err.value, text, path


def test_a_bad_maneuver_parameter_names_mode_key_and_line(tmp_path, capsys):
    e, text, path = _error(tmp_path, "watch_radius = 2.0", "watch_radius = -1")
    assert e.file == str(path) and e.message == "watch_radius must be >= 0, got -1"
    assert e.location == (f"[[mode]] #1 (approach) key `params.watch_radius`, "
                          f"line {_line(text, 'watch_radius = -1')}")
    assert main(["check", str(path), "--no-report"]) == 2       # the CLI: exit 2, one line
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and f"line {_line(text, 'watch_radius = -1')}" in err


def test_an_unknown_case_value_placeholder_is_located(tmp_path):
    e, text, _ = _error(tmp_path, "watch_radius = 2.0", 'watch_radius = "$radius"')
    assert e.message == "unknown case value `$radius` for `watch_radius`"
    assert e.location == (f"[[mode]] #1 (approach) key `params.watch_radius`, "
                          f"line {_line(text, '$radius')}")


def test_an_unknown_mode_in_the_metadata_is_located(tmp_path):
    e, text, _ = _error(tmp_path, 'docked_modes = ["docked"]', 'docked_modes = ["dockd"]')
    assert e.message == "`docked_modes` names unknown mode `dockd`"
    assert e.hint == "did you mean `docked`?"
    assert e.location == (f"[automaton.metadata] key `docked_modes`, "
                          f"line {_line(text, 'docked_modes = ')}")
