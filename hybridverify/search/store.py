"""The results file: one CSV row per run, appended and flushed as each run finishes.

Each row is formatted in full and handed to the operating system in one ``os.write`` on a file
opened with ``O_APPEND``, so a killed or interrupted campaign leaves complete rows and, at
worst, one torn last line without its newline.  :func:`recover` drops such a tail (and any
row whose field count is wrong) before a resumed campaign appends to the file.  Values are
single-line: floats in their shortest round-trip form, empty for None.

The store knows rows, not what they mean: the layer above names the columns (a campaign's
inputs, metrics and ``v_<property>`` / ``m_<property>`` pairs) and writes a manifest beside
the file (``campaign.json``) recording what the rows belong to, so that ``--resume`` refuses to
mix two different searches.  :func:`write_json_atomic` and :func:`write_bytes_atomic` write
such side files whole or not at all.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from hybridverify.errors import InputError

STRING_COLUMNS = {"run", "phase", "outcome", "verdict", "end_reason", "modes", "error"}


def _format(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    if isinstance(value, int):
        return str(value)
    return " ".join(str(value).split("\n"))


def format_row(columns: Sequence[str], row: Mapping[str, Any]) -> bytes:
    """One CSV line (with its newline) for ``row``; missing columns are empty."""
    buf = io.StringIO()
    csv.writer(buf, lineterminator="\n").writerow([_format(row.get(c)) for c in columns])
    return buf.getvalue().encode("utf-8")


def parse_value(column: str, text: str) -> Any:
    """A field of the results file back to a Python value (a ``v_<property>`` verdict and the
    columns of :data:`STRING_COLUMNS` stay text)."""
    if column in STRING_COLUMNS or column.startswith("v_"):
        return text
    if text == "":
        return None
    if column == "index":
        return int(text)
    try:
        return float(text)
    except ValueError:
        return text


class ResultsFile:
    """An append-only CSV of run rows with a fixed header."""

    def __init__(self, path: Path, columns: Sequence[str]) -> None:
        self.path = Path(path)
        self.columns = list(columns)
        self._fd: int | None = None

    def open(self) -> "ResultsFile":
        """Open for appending, writing the header to a new or empty file."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        self._fd = fd
        if os.fstat(fd).st_size == 0:
            self._write(format_row(self.columns, {c: c for c in self.columns}))
        return self

    def _write(self, data: bytes) -> None:
        assert self._fd is not None
        view = memoryview(data)
        while view:
            n = os.write(self._fd, view)
            view = view[n:]

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one row (one write of one complete line)."""
        self._write(format_row(self.columns, row))

    def close(self) -> None:
        if self._fd is not None:
            try:
                os.fsync(self._fd)
            except OSError:   # pragma: no cover
                pass
            os.close(self._fd)
            self._fd = None

    def __enter__(self) -> "ResultsFile":
        return self.open() if self._fd is None else self

    def __exit__(self, *exc) -> None:
        self.close()


def recover(path: Path, columns: Sequence[str] | None = None) -> tuple[list[dict], dict]:
    """Read a results file, repairing it for appending.

    A last line without its newline (a torn write) is cut off the file; rows with the wrong
    number of fields are skipped.  Returns the rows (typed) and a report
    ``{"torn": 0|1, "bad": n, "rows": n}``.  InputError when the header is not ``columns``.
    """
    path = Path(path)
    report = {"torn": 0, "bad": 0, "rows": 0}
    if not path.exists():
        return [], report
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        report["torn"] = 1
        with open(path, "r+b") as fh:
            fh.truncate(end)
        data = data[:end]
    text = data.decode("utf-8", errors="replace")
    lines = text.splitlines()
    if not lines:
        return [], report
    header = next(csv.reader([lines[0]]))
    if columns is not None and header != list(columns):
        raise InputError("the results file has other columns than this campaign",
                         file=str(path),
                         hint="resume with the same problem and spec, or choose a new --out")
    rows = []
    for line in lines[1:]:
        try:
            fields = next(csv.reader([line]))
        except (csv.Error, StopIteration):
            report["bad"] += 1
            continue
        if len(fields) != len(header):
            report["bad"] += 1
            continue
        rows.append({c: parse_value(c, v) for c, v in zip(header, fields)})
    report["rows"] = len(rows)
    return rows, report


def write_json_atomic(path: Path, data: Any) -> None:
    """Write JSON to ``path`` through a temporary file and a rename (never half-written)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """Write bytes to ``path`` through a temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_bytes(data)
    os.replace(tmp, path)
