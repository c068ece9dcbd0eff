"""Campaigns on the local process pool: streaming and resume, failing runs recorded, not fatal;
falsification's counterexample reruns exactly through `hybridverify simulate`."""

import json
import os
import shlex
import signal
import subprocess
import time
from pathlib import Path

import pytest

import campaign_faults
from campaign_helpers import PY, SMALL, cli, comparable
from hybridverify.campaign import parse_spec, recover, run_campaign
from hybridverify.check.run_task import RunTask, run_task
from hybridverify.data import __file__ as DATA_INIT


def file_rows(out: Path):
    rows, report = recover(out / "results.csv")
    assert report["torn"] == 0 and report["bad"] == 0
    return rows


def test_resume_after_a_kill_mid_write_skips_the_done_runs(tmp_path, small_spec):
    full = run_campaign("problem3", small_spec, out=tmp_path / "a", jobs=2, maps=False)
    assert full.exit_code == 0 and full.summary["outcomes"] == {"docked": 4}
    lines = (tmp_path / "a" / "results.csv").read_bytes().split(b"\n")
    assert len(lines) == 6 and lines[-1] == b""          # header, 4 rows, final newline
    # a campaign killed while writing its second row: one whole row and a torn one
    b = tmp_path / "b"
    b.mkdir()
    (b / "campaign.json").write_bytes((tmp_path / "a" / "campaign.json").read_bytes())
    (b / "results.csv").write_bytes(b"\n".join(lines[:2]) + b"\n" + lines[2][:40])
    resumed = run_campaign("problem3", small_spec, out=b, jobs=2, maps=False, resume=True)
    assert resumed.summary["timing"]["resumed_runs"] == 1
    assert resumed.summary["timing"]["new_sample_runs"] == 3
    assert resumed.summary["recovered"]["torn"] == 1
    assert comparable(file_rows(b)) == comparable(file_rows(tmp_path / "a"))
    again = run_campaign("problem3", small_spec, out=b, jobs=2, maps=False, resume=True)
    assert again.summary["timing"]["new_runs"] == 0 and len(file_rows(b)) == 4


def test_resume_refuses_another_space(tmp_path, small_spec):
    from hybridverify.errors import InputError
    out = tmp_path / "c"
    out.mkdir()
    run_campaign("problem3", small_spec, out=out, samples=1, jobs=1, maps=False)
    other = parse_spec({**SMALL, "start": {"x": [-49.0, -42.0], "y": [-4.0, 4.0]}})
    with pytest.raises(InputError, match="input space"):
        run_campaign("problem3", other, out=out, resume=True, maps=False)


def test_a_failing_run_is_recorded_and_the_campaign_goes_on(tmp_path):
    # a problem whose final approach takes lambda1 from the ROV surge: invalid (> 0 required)
    # when the ROV holds still, so those runs raise inside the closed loop
    text = (Path(DATA_INIT).parent / "automata" / "problem3.toml").read_text()
    text = text.replace('params = { waypoints = "final" }',
                        'params = { waypoints = "final", lambda1 = "$rov_surge" }')
    problem = tmp_path / "fragile.toml"
    problem.write_text(text)
    spec = parse_spec({"start": {"x": -45.0, "y": [-2.0, 2.0]}, "rov": {"surge": [0.0, 0.3]},
                       "sampler": {"method": "grid", "grid": {"y": 2, "rov_surge": 2}}})
    result = run_campaign(str(problem), spec, out=tmp_path / "f", jobs=2)
    by_surge = {}
    for r in file_rows(tmp_path / "f"):
        by_surge.setdefault(r["rov_surge"], set()).add(r["outcome"])
    assert by_surge == {0.0: {"error"}, 0.3: {"docked"}}
    errors = [r["error"] for r in result.rows if r["outcome"] == "error"]
    assert len(errors) == 2 and all("lambda1" in e for e in errors)
    assert result.summary["runs"]["failed"] == 2 and result.exit_code == 1
    assert (tmp_path / "f" / "map_start.png").read_bytes()[:4] == b"\x89PNG"


def test_a_worker_crash_and_a_timeout_are_recorded(tmp_path, small_spec):
    crashed = run_campaign("problem3", small_spec, out=tmp_path / "k", jobs=2, maps=False,
                           task_fn=campaign_faults.die_on_index_1)
    outcomes = {r["index"]: r["outcome"] for r in file_rows(tmp_path / "k")}
    assert outcomes == {0: "docked", 1: "crashed", 2: "docked", 3: "docked"}
    slow = run_campaign("problem3", small_spec, out=tmp_path / "t", jobs=2, maps=False,
                        samples=2, timeout=0.05)
    assert [r["outcome"] for r in slow.rows] == ["timeout", "timeout"]
    assert "time limit" in slow.rows[0]["error"]


def test_hydrodynamic_factors_reach_the_vehicle():
    data = {"auv_position": [-45.0, 3.0, 0.0], "current": [0.0, 0.2, 0.0]}
    nominal = run_task(RunTask("problem3", 1, "n", 0, "sample", data))
    weak = run_task(RunTask("problem3", 1, "w", 1, "sample", data,
                                factors={"N_r": 0.8, "Y_v": 0.8}))
    assert nominal["outcome"] == weak["outcome"] == "docked"
    assert nominal["final_distance"] != weak["final_distance"]


def test_falsification_reports_a_command_that_reruns_the_worst_case(tmp_path, small_spec):
    result = run_campaign("problem3", small_spec, out=tmp_path / "z", jobs=2, maps=False,
                          falsify="docked", falsify_budget=5)
    f = result.falsification
    assert f["new_runs"] <= 5 and f["population"] == 5 and f["command"]
    rows = {r["run"]: r for r in file_rows(tmp_path / "z")}
    worst = rows[f["worst_run"]]
    assert worst["m_docked"] == min(r["m_docked"] for r in rows.values())
    argv = shlex.split(f["command"])
    assert argv[:2] == ["hybridverify", "simulate"]
    p = subprocess.run([PY, "-m", "hybridverify", *argv[1:], "--json"], capture_output=True,
                       text=True, timeout=120)
    out = json.loads(p.stdout)
    assert out["outcome"] == worst["outcome"]
    assert out["property_margins"]["docked"] == worst["m_docked"]     # bit for bit


def test_ctrl_c_leaves_a_valid_file_that_resume_completes(tmp_path, small_toml):
    out = tmp_path / "i"
    args = ["campaign", "problem3", "--over", str(small_toml), "--samples", "6", "--out",
            str(out), "--jobs", "2"]
    # The real CLI, with every run but the first held until the interrupted campaign has
    # written its summary: Ctrl-C always lands with one row recorded and five runs to do,
    # however fast the runs are.
    env = dict(os.environ)
    env[campaign_faults.GATE_ENV] = str(out / "summary.json")
    env["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(Path(campaign_faults.__file__).parent), env.get("PYTHONPATH")) if p)
    driver = "import sys, campaign_faults; sys.exit(campaign_faults.gated_cli(sys.argv[1:]))"
    proc = subprocess.Popen([PY, "-c", driver, *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)
    results = out / "results.csv"
    deadline = time.time() + 120
    while time.time() < deadline and proc.poll() is None:
        if results.exists() and results.read_bytes().count(b"\n") >= 2:   # header + a row
            break
        time.sleep(0.05)
    if proc.poll() is not None:
        _, err = proc.communicate()
        pytest.fail(f"the campaign ended before Ctrl-C (exit {proc.returncode}): {err[-2000:]}")
    if not (results.exists() and results.read_bytes().count(b"\n") >= 2):
        proc.kill()
        proc.communicate()
        pytest.fail("the campaign wrote no row within 120 s")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60 + campaign_faults.GATE_WAIT_S)
    assert proc.returncode == 130 and "--resume" in err
    done = file_rows(out)
    assert 1 <= len(done) < 6
    assert [r["index"] for r in done] == [0]          # the held runs were not recorded
    p = cli("campaign", "problem3", "--over", str(small_toml), "--samples", "6", "--out",
            str(out), "--jobs", "2", "--resume")
    assert p.returncode == 0, p.stderr
    assert f"{6 - len(done)} new, {len(done)} from the results file" in p.stdout
    rows = file_rows(out)
    assert len(rows) == 6 and len({r["run"] for r in rows}) == 6
    for name in ("map_start.png", "map_current.png"):
        assert (out / name).read_bytes()[:4] == b"\x89PNG"
    assert "fraction docked" in (out / "summary.md").read_text()
