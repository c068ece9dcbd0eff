"""Code and docs cite the project's own files: every repository path named in the package, the
tests, the benchmarks, the docs, the README or the shipped data files exists, and nothing
points outside the repository (a design note of the workplace, an absolute path)."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: a path inside the repository, as the code and the docs write it
CITED = re.compile(r"(?<![\w/.])((?:hybridverify|tests|benchmarks|docs)/[\w/.-]*\w\.(?:py|md|toml))")
#: what lies outside the repository
OUTSIDE = re.compile(r"DESIGN\.md|shared/(?:notes|reference|seed)|/work/|\.\./shared")
#: files that name made-up modules on purpose (the layering test plants bad imports in them)
SYNTHETIC = {"tests/test_layering.py"}


def sources() -> list[Path]:
    files = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    for folder, pattern in (("hybridverify", "*.py"), ("tests", "*.py"), ("benchmarks", "*.py"),
                            ("hybridverify/data", "*.toml")):
        files += sorted((ROOT / folder).rglob(pattern))
    return [f for f in files if f.resolve() != Path(__file__).resolve()]


def test_every_cited_file_exists_and_nothing_points_outside():
    bad = []
    for path in sources():
        for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            where = f"{path.relative_to(ROOT)}:{n}"
            if str(path.relative_to(ROOT)) not in SYNTHETIC:
                bad += [f"{where}: {name} does not exist" for name in CITED.findall(line)
                        if not (ROOT / name).exists()]
            bad += [f"{where}: cites {m.group(0)} outside the repository"
                    for m in OUTSIDE.finditer(line)]
    assert bad == [], "\n".join(bad)


def test_the_check_sees_a_missing_file_and_an_outside_path():
    assert CITED.findall("see hybridverify/reach/spec.py.") == ["hybridverify/reach/spec.py"]
    assert not (ROOT / "hybridverify/reach/spec.py").exists()
    assert OUTSIDE.search("Read `shared/notes/reach-soundness.md`")
    assert (ROOT / "docs" / "architecture.md").is_file()
