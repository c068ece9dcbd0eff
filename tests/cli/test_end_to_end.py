"""End-to-end runs of the real CLI: the main job, one simulation, the certificates."""

import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def problem5(tmp_path_factory, cli):
    out = tmp_path_factory.mktemp("reports") / "p5"
    code, stdout, stderr = cli("check", "problem5", "--json", "--out", out, "--jobs", "2",
                               "--no-envelope")
    return code, stdout, stderr, out


def test_check_problem5_holds_with_expected_outcomes(problem5):
    code, stdout, stderr, out = problem5
    assert code == 0, stderr
    doc = json.loads(stdout)
    assert doc["problem"] == "problem5" and doc["verdict"] == "holds"
    outcomes = {c["case"]: c["outcome"] for c in doc["cases"]}
    assert outcomes == {1: "docked", 2: "docked", 3: "aborted", 4: "aborted"}
    for c in doc["cases"]:
        for name, p in c["properties"].items():
            assert p["verdict"] == p["expected"] == (   # the aborted cases 3, 4 do not dock
                "violated" if name == "docked" and c["case"] in (3, 4) else "holds"), name
        if c["docked"]:
            assert c["final_distance"] < 0.5
    cert = doc["certificate"]["properties"]
    assert cert["regulation.lyapunov_lmi"]["verdict"] == "holds"
    assert cert["attainability.case1"]["verdict"] == "holds"
    assert doc["counterexamples"] == []


def test_check_writes_report_and_certificate(problem5, cli):
    code, stdout, stderr, out = problem5
    assert (out / "report.html").is_file() and (out / "report.md").is_file()
    assert (out / "certificate.json").is_file()
    # the report names the certificate written beside it (Certificate and Reproducibility)
    md = (out / "report.md").read_text(encoding="utf-8")
    assert f"Certificate file: {out / 'certificate.json'}" in md
    assert f"| Certificate | `{out / 'certificate.json'}` |" in md
    code, stdout, stderr = cli("verify", out / "certificate.json")
    assert code == 0, stdout + stderr


def test_simulate_json_fields(cli):
    code, stdout, stderr = cli("simulate", "problem1", "--case", "1", "--json")
    assert code == 0, stderr
    doc = json.loads(stdout)
    for key in ("problem", "case", "docked", "aborted", "dock_time", "final_distance", "offset_y",
                "offset_z", "min_dist_rov_before_final_approach", "modes", "properties"):
        assert key in doc
    assert doc["docked"] and doc["modes"][0] == "approach" and doc["modes"][-1] == "docked"
    assert doc["properties"]["docked"] == "holds"
    # the run's own wall time: positive, and less than the whole process took
    assert 0.0 < doc["wall_seconds"] < 60.0


def test_abort_override_changes_the_outcome(cli):
    code, stdout, stderr = cli("simulate", "problem5", "--case", "2", "--abort-at", "20", "--json")
    doc = json.loads(stdout)
    assert doc["aborted"] and not doc["docked"]
    assert code == 1          # case 2 expects docked: the what-if run is reported as a deviation
    assert doc["properties"]["abort_leaves_zone"] == "holds"


def test_violated_property_exits_1_with_counterexample(cli, tmp_path):
    """A latch that needs 1 m/s of closing speed, where the plan closes at 0.6: the latch
    fails, the LAUV misses, `docked` is violated."""
    text = (ROOT / "hybridverify/data/automata/problem1.toml").read_text()
    bad = tmp_path / "tight.toml"
    bad.write_text(text.replace("k_minspeed = 0.15", "k_minspeed = 1.0"))
    code, stdout, stderr = cli("check", bad, "--case", "1", "--no-report")
    assert code == 1, stderr
    assert "COUNTEREXAMPLE" in stdout and "docked" in stdout


def test_list_shows_the_five_problems(cli):
    code, stdout, stderr = cli("list")
    assert code == 0
    for i in range(1, 6):
        assert f"problem{i}" in stdout
