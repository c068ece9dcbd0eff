"""Guard: the tests test this tree.

A virtual environment with a non-editable install (``pip install .``) makes ``.venv/bin/pytest``
import the installed copy of ``hybridverify``, so a change in the tree (a sign error in the
LAUV's rudder derivative, say) goes untested and the suite still passes.  The session stops
at once, with how to fix it, when the imported package is not the one under the repository
root.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TREE = ROOT / "hybridverify"


def imported_package() -> Path:
    import hybridverify
    return Path(hybridverify.__file__).resolve().parent


def tree_mismatch() -> str | None:
    """None when ``import hybridverify`` is this tree's package, else the message to stop on."""
    found = imported_package()
    if found == TREE.resolve():
        return None
    return (f"the tests import hybridverify from {found}, not from this tree ({TREE}); run "
            f"`python -m pytest` from {ROOT}, or install the tree editable "
            f"(`pip install -e {ROOT}`), or set PYTHONPATH={ROOT}")


def pytest_sessionstart(session: pytest.Session) -> None:
    message = tree_mismatch()
    if message is not None:
        pytest.exit(message, returncode=pytest.ExitCode.USAGE_ERROR)
