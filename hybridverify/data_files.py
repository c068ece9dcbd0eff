"""One answer to "a built-in name or a file path?" for every kind of data file.

Automata (and the examples), reach specs and campaign specs are all named the same way on the
command line and in Python: a path (anything that looks like one: a ``.toml`` name, an existing
path, a path with a separator) is used as given; otherwise the name must be a built-in file of
that kind, shipped in ``hybridverify/data`` (:func:`hybridverify.data.builtin_files`).  The
answer is always a :class:`DataFile`; a name that is neither is an InputError suggesting the
close match.

This is a leaf next to :mod:`hybridverify.data` (which imports nothing of ours, so it can be
read by any layer as plain package data): it adds only the typed answer and the error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from hybridverify.data import builtin_files, looks_like_path
from hybridverify.errors import InputError, did_you_mean

__all__ = ["DATA_KINDS", "DataFile", "builtin_data_files", "resolve_data_file"]

#: Kind of data file -> package-data folders searched for its built-in names, in order.
DATA_KINDS: dict[str, tuple[str, ...]] = {
    "automaton": ("examples", "automata"),
    "reach spec": ("reach",),
    "campaign spec": ("campaigns",),
}


@dataclass(frozen=True)
class DataFile:
    """A resolved data file: its kind, its path and, for a built-in, the name it was given by."""

    kind: str
    path: Path
    builtin: str | None = None

    @property
    def name(self) -> str:
        """The built-in name, or the file's stem."""
        return self.builtin or self.path.stem


def builtin_data_files(kind: str) -> dict[str, Path]:
    """Built-in name -> file of one kind of data file (sorted by name)."""
    if kind not in DATA_KINDS:
        raise ValueError(f"unknown kind of data file {kind!r}; one of {', '.join(DATA_KINDS)}")
    return builtin_files(*DATA_KINDS[kind])


def resolve_data_file(name_or_path: str | Path, kind: str) -> DataFile:
    """The file meant by ``name_or_path``: a path as given (it must be a file), or the
    built-in file of that name (InputError naming the close match when neither)."""
    names = builtin_data_files(kind)
    listing = f"built-in {kind}s: " + ", ".join(names) if names else None
    if looks_like_path(name_or_path):
        path = Path(name_or_path)
        if not path.is_file():
            raise InputError(f"{kind} file not found", file=str(path),
                             hint="give a path to a .toml file or a built-in name"
                                  + (f" ({listing})" if listing else ""))
        return DataFile(kind, path)
    text = str(name_or_path)
    if text in names:
        return DataFile(kind, names[text], text)
    raise InputError(f"no {kind} file or built-in {kind} named `{text}`",
                     hint=did_you_mean(text, names) or listing)
