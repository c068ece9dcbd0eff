"""The input files a certificate hashes (automaton, reach spec), found and read by the checker.

Syntax:   path = find_input(item, base_dirs)            # item: {"path", "sha256"} of inputs
          toml, problem = hashed_toml(item, base_dirs)  # parsed only when the hash is right
Where (docs/certificates.md, "Verify"): a relative path is looked up in each base directory in
turn (beside the certificate, the directories given with `verify --inputs`, then the working
directory), an absolute one as it is; then, for a certificate handed over with its input files
in one folder, the path's file name in each base directory.  The name alone is safe because
nothing is read unless its bytes have the stated sha256.  A file is
parsed only when its bytes have the sha256 the certificate states, so a check that reads an
input (the reach spec of a tube claim, the automaton's cases and envelope) reads exactly the
hashed file; a missing or changed file is the input item's failure (core.py), and the reader
gets ``None`` with the reason.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from hybridverify.certificates.checker.canonical import sha256


def find_input(item: Any, base_dirs: list[Path] | tuple) -> Path | None:
    """The file an input record names, or None when it is in no base directory."""
    if not (isinstance(item, dict) and isinstance(item.get("path"), str) and item["path"]):
        return None
    named = Path(item["path"])
    if named.is_absolute():
        candidates = [named] + [Path(d) / named.name for d in base_dirs]
    else:
        candidates = [Path(d) / named for d in base_dirs] + [Path(d) / named.name
                                                            for d in base_dirs]
    for p in candidates:
        if p.is_file():
            return p
    return None


def hashed_bytes(item: Any, base_dirs: list[Path] | tuple) -> tuple[bytes | None, str | None]:
    """(the bytes of the input file, None), or (None, why) when it is not found or its sha256
    is not the certificate's."""
    path = find_input(item, base_dirs)
    if path is None:
        shown = item.get("path") if isinstance(item, dict) else None
        return None, f"input file {shown} not found"
    data = path.read_bytes()
    if sha256(data) != item.get("sha256"):
        return None, f"{item['path']} differs from the hashed file"
    return data, None


def hashed_toml(item: Any, base_dirs: list[Path] | tuple) -> tuple[dict | None, str | None]:
    """(the parsed TOML of the hashed input file, None), or (None, why)."""
    data, why = hashed_bytes(item, base_dirs)
    if data is None:
        return None, why
    try:
        return tomllib.loads(data.decode("utf-8")), None
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        return None, f"{item['path']} is not a TOML file: {exc}"
