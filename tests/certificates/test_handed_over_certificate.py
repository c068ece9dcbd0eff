"""A certificate handed over with its input files in one folder, or in a folder named with
`verify --inputs`, re-checks; a same-named file with other bytes is never read as the input."""

import shutil
from pathlib import Path

from hybridverify.check.trace_claims import verify_certificate as verify
from hybridverify.cli.main import main

DATA = Path(__file__).resolve().parents[2] / "hybridverify/data"


def _inputs(folder: Path) -> None:
    folder.mkdir()
    shutil.copy(DATA / "automata/problem1.toml", folder)
    shutil.copy(DATA / "reach/docking.toml", folder)


def test_inputs_beside_the_certificate_by_file_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    flat = tmp_path / "flat"
    _inputs(flat)
    shutil.copy(DATA / "certificates/problem1.json", flat)
    report = verify(flat / "problem1.json")
    assert report.ok, report.summary()
    assert any(i.id == "trace.case1" and i.ok for i in report.items)


def test_inputs_folder_flag_and_a_changed_file(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    alone = tmp_path / "cert"
    alone.mkdir()
    shutil.copy(DATA / "certificates/problem1.json", alone)
    assert not verify(alone / "problem1.json").ok           # inputs nowhere to be found
    _inputs(tmp_path / "inputs")
    assert main(["verify", str(alone / "problem1.json"), "--inputs", "inputs"]) == 0
    # the same name with other bytes: the input item fails and the trace is not re-run on it
    p = tmp_path / "inputs/problem1.toml"
    p.write_text(p.read_text() + "\n# edited\n")
    report = verify(alone / "problem1.json", ("inputs",))
    failed = {i.id for i in report.failures}
    assert "inputs.automaton" in failed and "trace.case1" in failed
    capsys.readouterr()
    assert main(["verify", str(alone / "problem1.json"), "--inputs", "nowhere"]) == 2
    assert "--inputs nowhere is not a directory" in capsys.readouterr().err
