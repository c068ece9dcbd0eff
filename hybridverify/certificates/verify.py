"""``verify(path)``: re-check a certificate with the independent checker.

Exit semantics for the CLI: ``report.exit_code`` is 0 when every claim checks and 1 when one
fails (``report.failures`` names them); a malformed file raises :class:`InputError` (exit 2).
"""

from __future__ import annotations

from pathlib import Path

from hybridverify.certificates.checker import MalformedCertificate, VerifyReport, check_file
from hybridverify.errors import InputError


def verify(path: str | Path, input_dirs: tuple[str | Path, ...] = ()) -> VerifyReport:
    """Re-check every claim, hash and verdict of the certificate at ``path``; its input files
    are looked up beside it, in ``input_dirs``, then in the working directory."""
    for d in input_dirs:
        if not Path(d).is_dir():
            raise InputError(f"--inputs {d} is not a directory", file=str(path),
                             hint="give the folder that holds the certificate's input files")
    try:
        return check_file(path, tuple(input_dirs))
    except MalformedCertificate as exc:
        raise InputError(str(exc), file=str(path),
                         hint="not a hybridverify certificate of version 2 (re-issue an older one "
                         "with `hybridverify certify`)") from exc


def exit_code(path: str | Path) -> int:
    """0 every claim checks, 1 a claim fails, 2 malformed (the future `verify` CLI)."""
    try:
        return verify(path).exit_code
    except InputError:
        return 2
