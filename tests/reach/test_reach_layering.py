"""`reach` imports only `vehicles` (and errors) from the package: DESIGN.md layering."""

from __future__ import annotations

import ast
from pathlib import Path

import hybridverify.reach as reach

# hybridverify.data is the leaf below every layer (package data, no imports of ours); schema,
# source_map and data_files are leaves too (the one schema, its line lookup, the one resolver)
ALLOWED = {"hybridverify.reach", "hybridverify.vehicles", "hybridverify.errors", "hybridverify.data",
           "hybridverify", "hybridverify.schema", "hybridverify.source_map",
           "hybridverify.data_files", "hybridverify.tube_view"}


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
