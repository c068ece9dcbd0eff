"""The trusted checker shares no code with the solvers beyond the vehicle model."""

import ast
import subprocess
import sys
from pathlib import Path

import hybridverify.certificates.checker as checker

ALLOWED_ROOTS = {"numpy", "json", "hashlib", "math", "pathlib", "dataclasses", "typing",
                 "collections", "__future__", "tomllib", "flint"}
#: The reach-tube checker must re-derive the tube on its own: none of hybridverify.reach, and
#: its rigorous arithmetic is python-flint's arb, not the solvers' hybridverify.intervals.
TUBE_CHECKER_FILES = ("tube_claims.py", "tube_consistency.py", "tube_cells.py", "chain_envelope.py",
                      "arb_interval.py")
ALLOWED_PACKAGES = ("hybridverify.vehicles", "hybridverify.certificates.checker")


def _imports(path: Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name
        elif isinstance(node, ast.ImportFrom):
            yield node.module or ""


def test_checker_imports_only_numpy_json_hashlib_stdlib_and_vehicles():
    files = sorted(Path(checker.__file__).parent.glob("*.py"))
    assert len(files) >= 8
    for f in files:
        for mod in _imports(f):
            ok = mod.split(".")[0] in ALLOWED_ROOTS or mod.startswith(ALLOWED_PACKAGES)
            assert ok, f"{f.name} imports {mod}"


def test_tube_checker_shares_no_code_with_reach():
    root = Path(checker.__file__).parent
    for name in TUBE_CHECKER_FILES:
        mods = list(_imports(root / name))
        assert not [m for m in mods if m.startswith(("hybridverify.reach", "hybridverify.intervals",
                                                     "scipy", "casadi"))], name
        assert all(m.split(".")[0] in ALLOWED_ROOTS or m.startswith(ALLOWED_PACKAGES)
                   for m in mods), name
    assert "reach_tube" in checker.CHECKERS


def test_importing_the_checker_loads_no_solver():
    code = ("import sys, hybridverify.certificates.checker\n"
            "bad = [m for m in sys.modules if m.split('.')[0] in ('cvxpy', 'clarabel', 'scipy')"
            " or m.startswith(('hybridverify.control', 'hybridverify.reach', 'hybridverify.sim',"
            " 'hybridverify.intervals'))"
            " or (m.startswith('hybridverify.certificates.') and"
            " not m.startswith(('hybridverify.certificates.checker',"
            " 'hybridverify.certificates.verify')))]\n"
            "print(','.join(bad))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == ""


def test_the_tube_issuer_takes_nothing_from_the_checker():
    """The issuer's cell margins come from reach (membership.py's cell evaluation), so the
    checker re-derives them independently: certificates/tube_claims.py imports no checker code."""
    issuer = Path(checker.__file__).parent.parent / "tube_claims.py"
    mods = list(_imports(issuer))
    assert "hybridverify.reach.tube" in mods                   # the right file
    assert not [m for m in mods if m.startswith("hybridverify.certificates.checker")], mods
    # and no name in its namespace is a checker object (the document layer may load the
    # checker for verify; the issuer must not use it)
    import hybridverify.certificates.tube_claims as tube_issuer
    borrowed = [name for name, obj in vars(tube_issuer).items()
                if str(getattr(obj, "__module__", "")).startswith(
                    "hybridverify.certificates.checker")]
    assert borrowed == []
