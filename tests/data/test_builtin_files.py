"""The package-data lookup shared by automata, reach specs and campaign specs."""

import ast
from pathlib import Path

import hybridverify.data as data
from hybridverify.data import builtin_files, looks_like_path


def test_data_layer_imports_nothing_of_ours():
    tree = ast.parse(Path(data.__file__).read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            assert not (node.module or "").startswith("hybridverify")
        if isinstance(node, ast.Import):
            assert not any(a.name.startswith("hybridverify") for a in node.names)


def test_builtin_files_and_path_detection(tmp_path):
    problems = builtin_files("automata")
    assert [f"problem{i}" for i in range(1, 6)] == sorted(problems)
    assert all(p.is_file() and p.suffix == ".toml" for p in problems.values())
    both = builtin_files("examples", "automata")
    assert "thermostat" in both and "problem5" in both
    assert builtin_files("no-such-folder") == {}
    assert looks_like_path("x.toml") and looks_like_path("dir/x") and looks_like_path(tmp_path)
    assert not looks_like_path("problem5")


def test_a_folder_named_like_a_builtin_does_not_shadow_it(tmp_path, monkeypatch):
    """`check all --out .` leaves folders problem1 ... problem5 in the working directory; the
    next `check all` there must still find the built-in problems."""
    from hybridverify.data_files import resolve_data_file
    monkeypatch.chdir(tmp_path)
    (tmp_path / "problem5").mkdir()
    assert resolve_data_file("problem5", "automaton").path == builtin_files("automata")["problem5"]
    (tmp_path / "mine").write_text("")
    assert looks_like_path("mine")          # an existing file is still a path
