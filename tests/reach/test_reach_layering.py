"""`reach` imports only `vehicles` (and errors) from the package: DESIGN.md layering."""

from __future__ import annotations

import ast
from pathlib import Path

import hybridverify.reach as reach

# hybridverify.data is the leaf below every layer (package data, no imports of ours);
# hybridverify.tube_view is the leaf that types a tube for the layers that cannot import reach
ALLOWED = {"hybridverify.reach", "hybridverify.vehicles", "hybridverify.errors", "hybridverify.data",
           "hybridverify.tube_view", "hybridverify"}


def test_reach_imports_point_down_only():
    root = Path(reach.__file__).parent
    for path in root.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            for name in names:
                if name.startswith("hybridverify"):
                    top = ".".join(name.split(".")[:2])
                    assert top in ALLOWED, f"{path.name} imports {name}"
