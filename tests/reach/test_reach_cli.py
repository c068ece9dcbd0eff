"""`hybridverify reach` end to end, through a subprocess (a few runs only)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

PY = sys.executable


def run(args, tmp_path, check=True):
    env = dict(os.environ, HYBRIDVERIFY_CACHE=str(tmp_path / "cache"), MPLBACKEND="Agg")
    p = subprocess.run([PY, "-m", "hybridverify", "reach", *args], capture_output=True,
                       text=True, env=env, timeout=300)
    if check:
        assert p.returncode == 0, p.stderr
    return p


def test_summary_json(tmp_path):
    p = run(["docking", "--json"], tmp_path)
    s = json.loads(p.stdout)
    assert s["name"] == "docking" and s["semantics"] == "by"
    assert set(s["model"]["coefficients"]) == {"a", "b", "c"}
    assert len(s["slices"]) == 6 and s["slices"][0]["x"] is not None
    assert s["cone_heading_deg"] == pytest.approx(0.0, abs=1.0)
    assert (tmp_path / "cache").is_dir()           # cached under the given directory


def test_queries_and_overrides(tmp_path):
    p = run(["docking", "--query", "-1,0.1,0,0", "--time", "-3"], tmp_path)
    assert json.loads(p.stdout) == {"inside": True, "margin": pytest.approx(0.25, abs=0.05)}
    f = tmp_path / "q.csv"
    f.write_text("x,y,psi,r,t\n-1,0.1,0,0,-5\n-2,1.5,0,0,-5\n0,0,0,0,0\n-2,0,0,0,-5\n")
    p = run(["docking", "--query-file", str(f), "--semantics", "at"], tmp_path)
    out = json.loads(p.stdout)
    assert [o["inside"] for o in out] == [False, False, True, False]   # BRS_at(-5) is empty
    p = run(["docking", "--query-file", str(f), "--current-nominal", "0,0.4",
             "--radius", "0.6", "--k", "0.2", "--horizon", "5", "--rov-surge", "0.3",
             "--current-bound", "0.1,0.1"], tmp_path)
    out = json.loads(p.stdout)
    assert len(out) == 4
    # the 0.4 m/s cross current pushes rows 1 and 4 out (inside without the overrides)
    assert [o["inside"] for o in out] == [False, False, True, False]
    assert out[0]["margin"] == pytest.approx(-0.11, abs=0.05)
    assert out[2]["margin"] == pytest.approx(0.6)          # at t = 0: the overridden radius


@pytest.mark.parametrize("args, word", [
    (["docking", "--radius", "nan", "--query", "0,0,0,0"], "finite"),
    (["docking", "--current-bound", "0.1,-0.1", "--query", "0,0,0,0"], "inverted"),
    (["docking", "--query", "0,0,0"], "4 comma-separated"),
    (["dockin", "--json"], "did you mean `docking`"),
])
def test_bad_values_exit_2_with_one_line(tmp_path, args, word):
    p = run(args, tmp_path, check=False)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and word in lines[0]


def test_plot_writes_figures(tmp_path):
    out = tmp_path / "figs"
    p = run(["docking_kinematic", "--plot", str(out)], tmp_path)
    for name in ("fig5_2.png", "fig5_3.png", "tube_docking_kinematic.png"):
        assert (out / name).stat().st_size > 10000
    assert "wrote" in p.stdout
