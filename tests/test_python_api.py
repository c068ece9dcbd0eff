"""The top-level API (hybridverify/__init__.py): each of the six functions used for real."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

import hybridverify as hv
from hybridverify.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
CERTS = ROOT / "hybridverify/data/certificates"


def test_import_loads_no_layer():
    code = ("import sys, hybridverify\n"
            "print(','.join(sorted(m for m in sys.modules if m.startswith('hybridverify.')"
            " or m.split('.')[0] in ('numpy', 'scipy', 'casadi', 'cvxpy'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    assert out.stdout.strip() == ""
    assert set(hv.__all__) == {"__version__", "load_automaton", "compute_tube",
                               "check_problem", "certify", "verify", "run_campaign"}


def test_load_automaton_by_name_and_bad_name():
    a = hv.load_automaton("thermostat")
    assert a.name == "thermostat"
    assert [m.name for m in a.modes] == ["heating", "cooling"]
    assert [c.name for c in a.cases] == ["start_in_band", "start_warm"]
    with pytest.raises(InputError, match="thermostat"):     # did you mean
        hv.load_automaton("thermostt")


def test_check_problem_thermostat():
    result = hv.check_problem("thermostat")
    assert result.problem == "thermostat" and result.status == "holds"
    assert result.exit_code() == 0
    by_case = {c.case: {n: p.status for n, p in c.properties.items()} for c in result.cases}
    assert by_case == {1: {"in_band": "holds", "keeps_heating": "holds"},
                       2: {"in_band": "violated", "keeps_heating": "holds"}}
    assert result.certificate_properties == []              # no vehicle: nothing to certify
    assert result.command == "hybridverify.check_problem"


def test_compute_tube_by_name_with_overrides():
    tube = hv.compute_tube("docking")
    assert tube.summary()["name"] == "docking" and tube.semantics == "by"
    inside, margin = tube.inside([-1.0, 0.1, 0.0, 0.0], -3.0)
    assert inside and margin == pytest.approx(0.25, abs=0.05)
    pushed = hv.compute_tube("docking", current_nominal=(-0.1, 0.3))
    inside, margin = pushed.inside([-1.0, 0.1, 0.0, 0.0], -3.0)
    assert not inside and margin < 0
    with pytest.raises(InputError, match="inverted"):
        hv.compute_tube("docking", current_bound=(-0.1, 0.1))


def test_verify_a_committed_certificate():
    report = hv.verify(CERTS / "problem1.json")
    assert report.ok and report.exit_code == 0 and list(report.failures) == []
    traces = [i for i in report.items if i.kind == "trace"]      # re-simulated
    assert [i.id for i in traces] == ["trace.case1", "trace.case2", "trace.case3"]
    assert all(i.ok and i.derived_status == "holds" for i in traces)


def test_verify_a_malformed_file_is_an_input_error(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    with pytest.raises(InputError):
        hv.verify(bad)


def test_certify_writes_what_verify_accepts(tmp_path):
    out = tmp_path / "problem1.json"
    doc = hv.certify("problem1", out)
    written = json.loads(out.read_text())
    committed = json.loads((CERTS / "problem1.json").read_text())
    assert written["sha256"] == doc["sha256"]
    assert [c["id"] for c in doc["claims"]] == [c["id"] for c in committed["claims"]]
    assert doc["properties"] == committed["properties"]
    assert hv.verify(out).ok
    with pytest.raises(InputError, match="no vehicle claims"):
        hv.certify("thermostat")


def test_run_campaign_two_runs(tmp_path):
    result = hv.run_campaign("problem3", "quick", out=tmp_path / "c", samples=2, jobs=1,
                             maps=False)
    assert result.summary["runs"] == {"planned": 2, "done": 2, "completed": 2, "failed": 0}
    assert result.summary["verdicts"] == {"holds": 2}
    assert [r["outcome"] for r in result.rows] == ["docked", "docked"]
    assert result.exit_code == 0
    assert (tmp_path / "c" / "results.csv").is_file()
    with pytest.raises(TypeError, match="unknown campaign options"):
        hv.run_campaign("problem3", "quick", out=tmp_path / "d", sample=2)
