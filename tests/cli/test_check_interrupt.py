"""Ctrl-C during `check`'s envelope search (with the cases and the certificate overlapping it:
docs/check.md, "Phases and what overlaps") ends the command with exit 130, promptly."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

PY = sys.executable

# The real CLI, with a marker file touched when the envelope search makes its first runs, so
# that Ctrl-C always lands inside the search, however fast the machine.
DRIVER = """
import pathlib, sys
import hybridverify.check.envelope_search as es
first = es._Search.run
def run(self, *args, **kwargs):
    pathlib.Path(sys.argv[1]).touch()
    return first(self, *args, **kwargs)
es._Search.run = run
from hybridverify.cli.main import main
sys.exit(main(sys.argv[2:]))
"""


def test_ctrl_c_in_the_envelope_search_exits_130(tmp_path):
    marker = tmp_path / "searching"
    proc = subprocess.Popen([PY, "-c", DRIVER, str(marker), "check", "problem1",
                             "--envelope-runs", "2000", "--no-report", "--jobs", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    deadline = time.time() + 180
    while time.time() < deadline and proc.poll() is None and not marker.exists():
        time.sleep(0.05)
    if proc.poll() is not None:
        _, err = proc.communicate()
        raise AssertionError(f"check ended before Ctrl-C (exit {proc.returncode}): "
                             f"{err[-2000:]}")
    if not marker.exists():
        proc.kill()
        proc.communicate()
        raise AssertionError("the envelope search did not start within 180 s")
    time.sleep(0.5)                       # runs in flight, the certificate's thread busy
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=90)
    assert proc.returncode == 130, err[-2000:]
    assert "interrupted" in err
    assert "Traceback" not in err
