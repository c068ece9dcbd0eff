"""tests/conftest.py stops the session when ``hybridverify`` is not imported from this tree."""

import subprocess
import sys
from pathlib import Path

import hybridverify

ROOT = Path(__file__).resolve().parents[1]


def test_the_imported_package_is_this_tree():
    assert Path(hybridverify.__file__).resolve().parent == (ROOT / "hybridverify").resolve()


def test_another_copy_stops_the_session_with_the_fix(tmp_path):
    fake = tmp_path / "hybridverify"
    fake.mkdir()
    (fake / "__init__.py").write_text('__version__ = "0.0.0"\n')
    proc = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           str(ROOT / "tests" / "test_tree_guard.py")],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120,
                          env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tmp_path)})
    out = proc.stdout + proc.stderr
    assert proc.returncode == 4, out
    assert f"the tests import hybridverify from {fake.resolve()}, not from this tree" in out
    assert "python -m pytest" in out and "pip install -e" in out
