"""Code cites the project's own docs: every ``docs/*.md`` named in the package, the tests or
the benchmarks exists in the repository."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CITED = re.compile(r"docs/([\w.-]+\.md)")


def test_every_cited_doc_exists():
    missing = []
    for folder in ("hybridverify", "tests", "benchmarks"):
        for path in sorted((ROOT / folder).rglob("*.py")):
            for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
                for name in CITED.findall(line):
                    if not (ROOT / "docs" / name).is_file():
                        missing.append(f"{path.relative_to(ROOT)}:{n}: docs/{name}")
    assert missing == []
    assert (ROOT / "docs" / "architecture.md").is_file()
