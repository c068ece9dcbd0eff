"""`hybridverify certify PROBLEM|FILE -o FILE`: issue a problem's certificate."""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from hybridverify.check.pipeline import check_problem, default_jobs
from hybridverify.cli.args import count
from hybridverify.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("certify", help="issue the certificate of a problem",
                       description="Run the check pipeline and write the certificate: input "
                                   "hashes, claims (LMIs, sliding boxes, attainability on "
                                   "traces) and a verdict per property.  Deterministic: the "
                                   "same inputs give the same bytes.")
    p.add_argument("problem", help="built-in problem name or automaton file")
    p.add_argument("-o", "--output", required=True, metavar="FILE",
                   help="certificate file to write (JSON)")
    p.add_argument("--jobs", metavar="N",
                   help=f"parallel processes (default {default_jobs()})")
    p.set_defaults(func=run)


def write_atomic(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename (never half-written)."""
    parent = path.resolve().parent
    if not parent.is_dir():
        raise InputError("the output directory does not exist", file=str(parent),
                         hint="create it or choose another -o path")
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=parent)
    except OSError as exc:
        raise InputError(f"cannot write the certificate: {exc.strerror}", file=str(path),
                         hint="choose a writable -o path") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except OSError as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise InputError(f"cannot write the certificate: {exc.strerror}", file=str(path)) from None
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def run(args: argparse.Namespace) -> int:
    from hybridverify.certificates.document import certificate_bytes
    jobs = default_jobs() if args.jobs is None else count(args.jobs, "--jobs")
    out = Path(args.output)
    if out.exists() and out.is_dir():
        raise InputError("the output path is a directory", file=str(out),
                         hint="give a file name, e.g. -o problem5.json")
    write_atomic(out.with_name(f".{out.name}.probe"), b"")   # fail before the long run
    out.with_name(f".{out.name}.probe").unlink()
    result = check_problem(args.problem, jobs=jobs)
    doc = result.certificate_for(out.resolve().parent)
    if doc is None:
        raise InputError("this automaton has no vehicle claims to certify",
                         file=result.file, hint="certify a docking problem")
    write_atomic(out, certificate_bytes(doc))
    print(f"{out}: certificate of {result.problem}, {len(doc['claims'])} claims, "
          f"verdict {result.status}", file=sys.stdout)
    print(f"scope: {doc['scope']['statement']}", file=sys.stdout)
    return result.exit_code()
