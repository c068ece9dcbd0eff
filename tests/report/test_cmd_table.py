"""`hybridverify table`: the real CLI in a subprocess."""

from __future__ import annotations

import json
import subprocess
import sys

from hybridverify.cli import cmd_table
from hybridverify.report import thesis


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "hybridverify", *args], capture_output=True,
                          text=True, timeout=120)


def test_table_json_for_problem1():
    proc = _cli("table", "problem1", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    rows = data["rows"]
    assert [r["case"] for r in rows] == ["1", "2", "3"]
    assert [r["thesis"]["time"] for r in rows] == [49.34, 43.03, 54.14]
    assert [r["thesis"]["distance"] for r in rows] == [0.0648, 0.0202, 0.0144]
    assert all(r["ours"]["docked"] for r in rows)
    assert data["mean"]["cases"] == 3 and data["mean"]["reference"] is not None
    assert abs(data["mean"]["reference"] - 0.068) < 5e-4


def test_table_bad_problem_is_one_line_exit_2():
    proc = _cli("table", "problem9")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert "problem9" in proc.stderr


def test_text_table_format():
    rows = thesis.compare([{"problem": "problem1", "case": 1, "docked": True, "dock_time": 60.0,
                            "final_distance": 0.0105, "offset_y": -0.001, "offset_z": -0.0104,
                            "outcome": "docked", "label": ""},
                           {"problem": "problem5", "case": 3, "docked": False,
                            "outcome": "aborted", "label": ""}])
    text = cmd_table.format_table(rows, thesis.mean_distance(rows))
    lines = text.splitlines()
    assert lines[2].split()[:4] == ["problem1", "1", "6.2", "yes/yes"]
    assert "0.0105/0.0648" in lines[2] and "60.00/49.34" in lines[2]
    assert "aborted/-" in lines[3] and "not in the thesis" in lines[3]
    assert "0.068 m" in text and "covers 1 of 15" in text
    assert cmd_table.default_problems() == [f"problem{i}" for i in range(1, 6)]
