"""`check --executor dask` searches the envelope on a real dask.distributed LocalCluster and
finds what the local process pool finds: the same points, margins, counterexamples and verdict
(docs/check.md, "The envelope search"; the executors of hybridverify/search/executors.py).

The thermostat with its envelope widened to starts above the band (as in
test_check_envelope.py): `in_band` is violated somewhere, `keeps_heating` holds, so one search
covers a counterexample (replayed in the parent) and search evidence.  Skipped when
dask.distributed is not installed; CI installs it with the `test` extra (pyproject.toml).
"""

import json
from pathlib import Path

import pytest
from file_edits import edited

pytest.importorskip("distributed")

EXAMPLES = Path(__file__).resolve().parents[2] / "hybridverify/data/examples"

#: What may differ between the two executors: who ran the runs, how long they took, the command.
RUN_ONLY = {"executor", "wall_seconds"}


@pytest.fixture(scope="module")
def widened(tmp_path_factory):
    text = (EXAMPLES / "thermostat.toml").read_text(encoding="utf-8")
    path = tmp_path_factory.mktemp("dask") / "thermostat.toml"
    path.write_text(edited(text, "initial = { T = [18.0, 22.0] }",
                           "initial = { T = [18.0, 26.0] }"), encoding="utf-8")
    return path


def check_json(cli, path, executor):
    code, stdout, stderr = cli("check", path, "--no-report", "--json", "--envelope-runs", "8",
                               "--jobs", "2", "--executor", executor)
    assert code == 1, stderr                          # the widened envelope has a counterexample
    assert "Traceback" not in stderr, stderr
    return json.loads(stdout)


def test_dask_envelope_search_equals_the_local_pool(cli, widened):
    local = check_json(cli, widened, "local")
    dask = check_json(cli, widened, "dask")
    assert local["envelope"]["executor"] == "local process pool, 2 workers"
    assert dask["envelope"]["executor"] == "dask (LocalCluster), 2 workers"
    a = {k: v for k, v in local["envelope"].items() if k not in RUN_ONLY}
    b = {k: v for k, v in dask["envelope"].items() if k not in RUN_ONLY}
    assert a == b                                     # points, margins, replays, verdicts
    assert a["runs"] == a["completed_runs"] == 8 and a["errors"] == 0
    assert a["verdict"] == "violated"
    verdicts = {n: p["verdict"] for n, p in a["properties"].items()}
    assert verdicts == {"in_band": "violated", "keeps_heating": "holds"}
    assert a["properties"]["in_band"]["min_margin"] < 0
    for key in ("verdict", "cases", "counterexamples", "evidence"):
        assert local[key] == dask[key], key
