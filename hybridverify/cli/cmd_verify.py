"""`hybridverify verify FILE`: re-check every claim of a certificate with the trusted checker."""

from __future__ import annotations

import argparse
import json

from hybridverify.check.trace_claims import verify_certificate as verify


def register(sub) -> None:
    p = sub.add_parser("verify", help="re-check a certificate independently",
                       description="Re-check every claim, hash and verdict of a certificate "
                                   "with the small trusted checker (eigenvalues for LMIs, "
                                   "re-evaluation for sliding boxes, recomputed margins and "
                                   "hashes) and print what its verdicts cover (its scope: the "
                                   "cases and formal claims, not the operating envelope).  "
                                   "Exit 0: every claim checks; 1: one fails; 2: "
                                   "malformed file.")
    p.add_argument("certificate", help="certificate file (JSON)")
    p.add_argument("--inputs", action="append", default=[], metavar="DIR",
                   help="a folder holding the certificate's input files (repeatable); they are "
                        "looked up beside the certificate, here, then in the working directory, "
                        "by their path and then by file name, and used only when their sha256 "
                        "is the certificate's")
    p.add_argument("--json", action="store_true", help="print a JSON report")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    report = verify(args.certificate, tuple(args.inputs))
    if args.json:
        print(json.dumps({"ok": report.ok, "items": len(report.items),
                          "failures": [{"id": f.id, "problems": list(f.problems)}
                                       for f in report.failures],
                          "scope": report.scope}, indent=2))
    else:
        print(report.summary())
        print(f"scope: {report.scope}")     # what the verdicts cover (docs/certificates.md)
    return report.exit_code
