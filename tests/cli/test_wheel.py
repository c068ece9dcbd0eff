"""The data files ship in the wheel: build it, install it into a fresh venv outside the source
tree, and run `hybridverify check problem5` there.

The fresh venv borrows the test interpreter's installed dependencies through a .pth file, so
the test needs no network; the project itself comes only from the wheel (`--no-deps`).
"""

import os
import site
import subprocess
import sys
import sysconfig
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_wheel_installs_and_runs_check_problem5(tmp_path):
    wheels = tmp_path / "wheels"
    # the fresh venv must see only what the wheel installs: no PYTHONPATH into a source tree
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(wheels), str(ROOT)], check=True, cwd=tmp_path)
    (wheel,) = wheels.glob("hybridverify-*.whl")
    env_dir = tmp_path / "fresh"
    venv.EnvBuilder(with_pip=True).create(env_dir)
    py = env_dir / "bin" / "python"
    purelib = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True).stdout.strip()
    subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q", str(wheel)],
                   check=True, env=env)
    # only now borrow the dependencies (earlier, pip would see the test interpreter's own
    # hybridverify through them and skip the wheel)
    deps = {sysconfig.get_paths()["purelib"], *site.getsitepackages()}
    (Path(purelib) / "borrowed-deps.pth").write_text("\n".join(sorted(deps)) + "\n")
    work = tmp_path / "elsewhere"
    work.mkdir()
    env["MPLBACKEND"] = "Agg"
    proc = subprocess.run([str(env_dir / "bin" / "hybridverify"), "check", "problem5",
                           "--quiet", "--jobs", "2", "--no-envelope"], capture_output=True,
                          text=True, cwd=work, env=env, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "problem5: HOLDS" in proc.stdout
    # it ran the installed copy, not the source tree
    loc = subprocess.run([str(py), "-c", "import hybridverify; print(hybridverify.__file__)"],
                         capture_output=True, text=True, cwd=work, env=env).stdout
    assert str(ROOT) not in loc and purelib in loc
    assert (work / "reports" / "problem5" / "report.html").is_file()
