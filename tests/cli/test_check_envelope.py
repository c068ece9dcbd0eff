"""`check` searches the envelope by default (docs/check.md): a planted bad supervisor is found
and exits 1 with a replay command that reproduces it, the JSON `envelope` object, the evidence
wording, `--no-envelope`, the flags' bad values.

One docking search in this file (problem 3's supervisor over problem 4's envelope, 12 runs,
with its report); the others run ODE examples, whose runs are cheap.
"""

import json
import re
import shlex
from pathlib import Path

import pytest
from file_edits import edited

ROOT = Path(__file__).resolve().parents[2]
AUTOMATA = ROOT / "hybridverify/data/automata"
EXAMPLES = ROOT / "hybridverify/data/examples"
PROPERTY_KEYS = {"verdict", "evidence", "expected", "reason", "runs", "guided_runs",
                 "searched_runs", "violations", "unknown_runs", "min_margin", "worst_point",
                 "replay", "counterexample"}


def envelope_table(text: str) -> str:
    """The `[envelope]` table of a file with its sub-tables, up to the next other table."""
    start = text.index("\n[envelope]") + 1
    lines = text[start:].splitlines(keepends=True)
    out = [lines[0]]
    for line in lines[1:]:
        if line.startswith("[") and not line.startswith("[envelope"):
            break
        out.append(line)
    return "".join(out)


@pytest.fixture(scope="module")
def planted(tmp_path_factory, cli):
    """Problem 3's supervisor (line of sight from behind the ROV) over problem 4's envelope
    (starts from inside D out to 30 m, any heading): it must fail somewhere."""
    tmp = tmp_path_factory.mktemp("planted")
    p3 = (AUTOMATA / "problem3.toml").read_text(encoding="utf-8")
    p4 = (AUTOMATA / "problem4.toml").read_text(encoding="utf-8")
    path = tmp / "planted.toml"
    path.write_text(edited(p3, envelope_table(p3), envelope_table(p4)), encoding="utf-8")
    out = tmp / "report"
    code, stdout, stderr = cli("check", path, "--json", "--envelope-runs", "12", "--jobs", "2",
                               "--out", out, "--format", "md")
    return path, out, code, json.loads(stdout), stderr


def test_planted_bad_supervisor_is_violated_and_exits_1(planted):
    path, out, code, doc, stderr = planted
    assert code == 1, stderr
    env = doc["envelope"]
    assert env["verdict"] == "violated" and doc["verdict"] == "violated"
    assert all(c["verdict"] == "holds" for c in doc["cases"])     # the cases alone hold
    bad = {n: p for n, p in env["properties"].items() if p["verdict"] == "violated"}
    assert bad, env["properties"]
    for name, p in bad.items():
        assert p["violations"] >= 1 and p["min_margin"] < 0
        assert p["replay"].startswith(f"hybridverify simulate {path.resolve()} --case 3 ")
        assert p["counterexample"]["replayed_verdict"] == "violated"
        assert p["counterexample"]["time"] is not None and p["counterexample"]["mode"]
    listed = [c for c in doc["counterexamples"] if c.get("case") == "envelope"]
    assert {c["property"] for c in listed} == set(bad)
    assert all(c["evidence"] == "search" and c["replay"] for c in listed)


def test_the_replay_command_reproduces_the_counterexample(planted, cli):
    _, _, _, doc, _ = planted
    name, p = next((n, p) for n, p in doc["envelope"]["properties"].items()
                   if p["verdict"] == "violated")
    tokens = shlex.split(p["replay"])
    code, stdout, stderr = cli(*tokens[1:], "--json")
    assert code == 1, stderr                  # the replayed run deviates from its case
    run = json.loads(stdout)
    assert run["properties"][name] == "violated"
    assert run["property_margins"][name] == pytest.approx(p["min_margin"], abs=1e-9)


def test_envelope_json_shape(planted):
    _, _, _, doc, _ = planted
    env = doc["envelope"]
    assert env["evidence"] == "search" and "not proof" in env["meaning"]
    assert env["base_case"] == 3 and env["seed"] == 0 and env["planned_runs"] == 12
    assert env["runs"] == env["sample_runs"] + env["guided_runs"] <= 12
    assert env["sample_runs"] == 6 and env["guided_runs"] >= 1
    assert env["errors"] == len(env["error_runs"]) == 0
    assert {"r", "bearing_deg", "heading_deg"} <= {d["name"] for d in env["dims"]}
    assert all(set(d) == {"name", "lo", "hi", "unit"} and d["lo"] < d["hi"]
               for d in env["dims"])
    assert set(env["properties"]) == {"docked", "no_collision", "outside_safety_zone"}
    for p in env["properties"].values():
        assert set(p) == PROPERTY_KEYS and p["evidence"] == "search"
        assert p["runs"] == env["completed_runs"] and set(p["worst_point"]) >= {"x", "y"}
    assert doc["evidence"]["search"]["properties"].keys() == env["properties"].keys()
    assert doc["evidence"]["trace"]["cases"] == 4
    assert "regulation.lyapunov_lmi" in doc["evidence"]["proof"]["properties"]
    assert "case1" not in doc["evidence"]["proof"]["properties"]    # a trace, not a proof


def test_the_report_shows_the_envelope_with_docking_columns(planted):
    _, out, _, doc, _ = planted
    md = (out / "report.md").read_text(encoding="utf-8")
    section = md[md.index("\n## Envelope search"):md.index("\n## Cases")]
    assert "figures/envelope-map.png" in section and (out / "figures/envelope-map.png").is_file()
    assert "| Dock time (s) | Distance (m) |" in section
    for name, p in doc["envelope"]["properties"].items():
        assert f"#### {name}: " in section
        assert p["replay"] in section
    assert re.search(r"figures/envelope-\w+-trajectory\.png", section)
    assert "Formal claims (proofs about their stated models)" in section
    assert "proved" not in section.lower()


def thermostat(tmp_path, initial: str = "[18.0, 22.0]") -> Path:
    text = (EXAMPLES / "thermostat.toml").read_text(encoding="utf-8")
    path = tmp_path / "thermostat.toml"
    path.write_text(edited(text, "initial = { T = [18.0, 22.0] }", f"initial = {{ T = {initial} }}"),
                    encoding="utf-8")
    return path


def test_ode_planted_violation_is_found_and_replays(cli, tmp_path):
    """The thermostat's envelope widened to starts above the band: in_band fails there."""
    path = thermostat(tmp_path, "[18.0, 26.0]")
    code, stdout, stderr = cli("check", path, "--no-report", "--envelope-runs", "12")
    assert code == 1, stderr
    assert "envelope: VIOLATED, counterexample found" in stdout
    assert "COUNTEREXAMPLE envelope in_band" in stdout
    replay = re.search(r"replay: (hybridverify simulate .*)", stdout).group(1)
    assert str(path) in replay and "--set=T=" in replay
    code, out, err = cli(*shlex.split(replay)[1:], "--json")
    assert json.loads(out)["properties"]["in_band"] == "violated", err


def test_evidence_wording_never_says_proved(cli, tmp_path):
    code, stdout, stderr = cli("check", thermostat(tmp_path), "--no-report", "--json",
                               "--envelope-runs", "10")
    assert code == 0, stderr
    doc = json.loads(stdout)
    for p in doc["envelope"]["properties"].values():
        assert p["verdict"] == "holds" and p["evidence"] == "search"
        assert p["reason"].startswith("no counterexample found in 10 runs (")
        assert "not a proof" in p["reason"]
    assert "proved" not in json.dumps(doc["envelope"]).lower()
    code, text, stderr = cli("check", thermostat(tmp_path), "--no-report",
                             "--envelope-runs", "10")
    assert "envelope: HOLDS, no counterexample found (search evidence, not a proof): 10 runs" \
        in text
    assert "proved" not in text.lower()


def test_no_envelope_gives_the_cases_alone(cli, tmp_path):
    path = thermostat(tmp_path)
    code, stdout, stderr = cli("check", path, "--no-report", "--json", "--no-envelope")
    assert code == 0, stderr
    alone = json.loads(stdout)
    assert alone["envelope"] is None and "--no-envelope" in alone["envelope_note"]
    assert alone["evidence"]["search"] is None
    code, stdout, stderr = cli("check", path, "--no-report", "--json", "--envelope-runs", "6")
    searched = json.loads(stdout)
    assert searched["envelope"]["runs"] == 6
    for key in ("verdict", "cases", "certificate", "counterexamples"):
        assert alone[key] == searched[key], key
    code, stdout, stderr = cli("check", path, "--no-report", "--case", "1")
    assert "envelope: not searched: --case checks one case" in stdout


@pytest.mark.parametrize("flags, message", [
    (["--envelope-runs", "0"], "--envelope-runs must be at least 1, got 0"),
    (["--envelope-runs", "2.5"], "--envelope-runs needs a whole number, got `2.5`"),
    (["--seed", "-1"], "--seed must be at least 0, got -1"),
    (["--seed", "x"], "--seed needs a whole number, got `x`"),
    (["--no-envelope", "--envelope-runs", "5"],
     "--envelope-runs and --no-envelope contradict each other"),
    (["--executor", "dsk"], "unknown executor `dsk`"),
])
def test_bad_envelope_flags_are_one_line_errors(cli, flags, message):
    code, out, err = cli("check", "thermostat", "--no-report", *flags)
    assert code == 2, err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"hybridverify: error: {message}"), err
    assert out == ""
