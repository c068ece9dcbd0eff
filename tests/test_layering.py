"""Every import of the package points down the layer map of docs/architecture.md.

Run alone with ``python -m pytest -q tests/test_layering.py``.  Every ``.py`` file under
``hybridverify/`` is parsed with ``ast`` (never imported), every ``import`` and ``from ...
import`` in it is found, those inside functions and ``if TYPE_CHECKING:`` included, and mapped
to its layer; an import of a higher layer fails with the offending ``file:line``.  The trusted
certificate checker (``certificates.checker``) and the reach layer sit apart: they may import
only the leaves, the vehicle models and themselves (tests/certificates/test_checker_isolation.py
is stricter still for the checker).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "hybridverify"

#: Layers, bottom up; a module may import its own layer and those below.  Every module
#: ``hybridverify/<name>.py`` is a leaf (errors, schema, verdicts, ...), and so is the package
#: data (``hybridverify.data``).  ``hybridverify/__init__.py`` (the Python API) and
#: ``__main__`` sit on top.
LAYERS = ("leaf", "vehicles", "control", "automata", "sim", "reach", "certificates", "search",
          "check", "campaign", "report", "cli", "api")
PACKAGES = {"data": "leaf", "vehicles": "vehicles", "control": "control",
            "automata": "automata", "sim": "sim", "reach": "reach",
            "certificates": "certificates", "search": "search", "check": "check",
            "campaign": "campaign", "report": "report", "cli": "cli", "__main__": "cli"}
#: Parts kept apart: besides themselves they may import only these layers.  The trusted
#: certificate checker shares no code with the solvers; the reach layer needs only the vehicle
#: models (it knows no controller, automaton or simulation).
APART = {"hybridverify.certificates.checker": ("leaf", "vehicles"),
         "hybridverify.reach": ("leaf", "vehicles")}
#: Names the package root defines for every layer (``from hybridverify import __version__``).
ROOT_LEAF_NAMES = {"__version__"}


def module_name(path: Path, root: Path = ROOT) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def layer_of_file(path: Path, root: Path = ROOT) -> str:
    """The layer of a file: the package root (the Python API) is on top."""
    name = module_name(path, root)
    return "api" if name == "hybridverify" else layer_of(name)


def layer_of(module: str) -> str:
    """The layer of a module name of the package (``hybridverify.reach.tube`` -> reach); a
    name the package root defines (``hybridverify.check_problem``) is the API, on top."""
    parts = module.split(".")
    if len(parts) == 1:
        return "api"           # ``import hybridverify`` reaches the API on top (hv.check_problem)
    top = parts[1]
    if top in PACKAGES:
        return PACKAGES[top]
    if (PACKAGE / f"{top}.py").is_file():
        return "leaf"
    if (PACKAGE / top).is_dir():
        raise AssertionError(f"`{module}` is in no layer: add `{top}` to the layer map "
                             "(docs/architecture.md and PACKAGES in tests/test_layering.py)")
    return "api"


def imported(path: Path, root: Path = ROOT) -> list[tuple[int, str]]:
    """(line, module) for every import of the package in a file, nested ones included.
    ``from hybridverify import x`` counts as an import of ``hybridverify.x`` unless ``x`` is a
    name every layer may read (``__version__``)."""
    this = module_name(path, root)
    package = this if path.name == "__init__.py" else this.rpartition(".")[0]
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            if module == "hybridverify":
                out += [(node.lineno, f"hybridverify.{a.name}") for a in node.names
                        if a.name not in ROOT_LEAF_NAMES]
            else:
                out.append((node.lineno, module))
    return [(line, m) for line, m in out if m == "hybridverify" or m.startswith("hybridverify.")]


def violations(path: Path, root: Path = ROOT) -> list[str]:
    """The imports of one file that point up, as ``file:line: what``."""
    this = module_name(path, root)
    mine = layer_of_file(path, root)
    bad = []
    for line, module in imported(path, root):
        theirs = layer_of(module)
        where = f"{path.relative_to(root)}:{line}"
        part = next((p for p in APART if this == p or this.startswith(p + ".")), None)
        if part is not None:
            inside = module == part or module.startswith(part + ".")
            if not inside and theirs not in APART[part]:
                bad.append(f"{where}: {this} imports {module} ({theirs}); {part} may import "
                           f"only {', '.join(APART[part])} and itself")
        elif LAYERS.index(theirs) > LAYERS.index(mine):
            bad.append(f"{where}: {this} ({mine}) imports {module} ({theirs}), a layer above")
    return bad


FILES = sorted(PACKAGE.rglob("*.py"))


def test_every_package_is_in_the_layer_map():
    for path in FILES:
        layer_of_file(path)
    assert len(FILES) > 100


def test_imports_point_down_only():
    bad = [v for path in FILES for v in violations(path)]
    assert bad == [], "imports that point up (docs/architecture.md):\n" + "\n".join(bad)


@pytest.mark.parametrize("source, expected", [
    ("from hybridverify.report.render import x\n", "imports hybridverify.report.render (report)"),
    ("def f():\n    import hybridverify.cli.main\n", "hybridverify/sim/x.py:2"),
    ("from hybridverify import check_problem\n", "imports hybridverify.check_problem (api)"),
    ("from ..check import run\n", "imports hybridverify.check (check)"),
    ("import hybridverify as hv\n", "imports hybridverify (api)"),
])
def test_an_upward_import_is_reported_with_file_and_line(tmp_path, source, expected):
    f = tmp_path / "hybridverify" / "sim" / "x.py"
    f.parent.mkdir(parents=True)
    f.write_text(source)
    found = violations(f, tmp_path)
    assert len(found) == 1 and expected in found[0], found


def test_the_checker_may_not_import_the_solvers(tmp_path):
    f = tmp_path / "hybridverify" / "certificates" / "checker" / "x.py"
    f.parent.mkdir(parents=True)
    f.write_text("from hybridverify.vehicles.lauv import LAUV\nfrom . import core\n"
                 "from hybridverify.certificates.interval import I\n")
    found = violations(f, tmp_path)
    assert len(found) == 1 and found[0].startswith("hybridverify/certificates/checker/x.py:3")


def test_reach_may_not_import_control(tmp_path):
    f = tmp_path / "hybridverify" / "reach" / "x.py"
    f.parent.mkdir(parents=True)
    f.write_text("from hybridverify.vehicles.lauv import LAUV\nfrom .tube import Tube\n"
                 "import hybridverify.control.smc\n")
    found = violations(f, tmp_path)
    assert len(found) == 1 and found[0].startswith("hybridverify/reach/x.py:3"), found


@pytest.mark.parametrize("source", ["from hybridverify.check.run_task import run_task\n",
                                    "import hybridverify.campaign.engine\n",
                                    "from hybridverify.report import render\n",
                                    "def f():\n    from hybridverify.cli import main\n"])
def test_search_knows_no_check_campaign_report_or_cli(tmp_path, source):
    f = tmp_path / "hybridverify" / "search" / "x.py"
    f.parent.mkdir(parents=True)
    f.write_text(source)
    found = violations(f, tmp_path)
    assert len(found) == 1 and "(search) imports" in found[0], found


def test_check_and_campaign_may_use_search(tmp_path):
    for layer in ("check", "campaign"):
        f = tmp_path / "hybridverify" / layer / "x.py"
        f.parent.mkdir(parents=True)
        f.write_text("from hybridverify.search.runner import run_tasks\n"
                     "from hybridverify.certificates.document import D\n")
        assert violations(f, tmp_path) == []


def test_downward_and_same_layer_imports_pass(tmp_path):
    f = tmp_path / "hybridverify" / "check" / "x.py"
    f.parent.mkdir(parents=True)
    f.write_text("from hybridverify import __version__\nfrom hybridverify.errors import E\n"
                 "from hybridverify.reach.tube import Tube\nfrom . import run\n"
                 "import numpy\n")
    assert violations(f, tmp_path) == []
