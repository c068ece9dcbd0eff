"""Data shipped in the wheel: the problems, examples, reach specs, campaigns, certificates.

One place answers "is this a file path or the name of a built-in data file?" for every layer
that reads named data (automata, reach specs, campaign specs).
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def builtin_files(*folders: str) -> dict[str, Path]:
    """Name -> file of the ``*.toml`` files in the given folders of this package (sorted by
    name; a name found in an earlier folder wins)."""
    root = resources.files(__name__)
    out: dict[str, Path] = {}
    for folder in folders:
        d = root / folder
        if not d.is_dir():
            continue
        for entry in sorted(d.iterdir(), key=lambda e: e.name):
            if entry.name.endswith(".toml"):
                out.setdefault(entry.name[:-5], Path(str(entry)))
    return out


def looks_like_path(value: str | Path) -> bool:
    """True when ``value`` is meant as a file (a .toml name, an existing file, or a path with
    a separator) rather than a built-in name.  A directory of a built-in's name (a report
    folder ``problem5/``, say) does not shadow the built-in."""
    text = str(value)
    return Path(text).suffix == ".toml" or Path(text).is_file() or any(s in text for s in "/\\")
