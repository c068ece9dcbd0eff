"""The trusted checker: re-checks a certificate with code that shares nothing with the solvers.

It imports only numpy, json, hashlib, the standard library, python-flint (arb: rigorous ball
arithmetic and matrix exponentials, for the reach-tube claims) and the vehicle model
(``hybridverify.vehicles``), never cvxpy, CasADi (directly), scipy or the rest of
``hybridverify``: eigenvalues for LMIs, re-evaluation of sliding margins through the vehicle
model with its own control-law code, recomputed tilings, hashes, margins and verdicts.
``tests/certificates/test_checker_isolation.py`` enforces the import rule.
It keeps its own interval arithmetic on purpose, as trusted core (not ``hybridverify.intervals``).

New claim kinds (reach tubes, simulation traces) plug in with :func:`register_checker`:
``fn(data: dict, ctx: Context) -> Derived(status, margin, problems)``.
"""

from hybridverify.certificates.checker import attainability_claims as _attainability  # noqa: F401
from hybridverify.certificates.checker import lmi_claims as _lmi  # noqa: F401
from hybridverify.certificates.checker import matching_claims as _matching  # noqa: F401
from hybridverify.certificates.checker import sliding_claims as _sliding  # noqa: F401
from hybridverify.certificates.checker import tube_claims as _tube  # noqa: F401
from hybridverify.certificates.checker.core import (check_file, validate_structure,
                                                    verify_bytes, verify_document)
from hybridverify.certificates.checker.claim_kinds import CHECKERS, Context, register_checker
from hybridverify.certificates.checker.report import (ClaimReport, Derived,
                                                      MalformedCertificate, VerifyReport)

__all__ = ["check_file", "verify_bytes", "verify_document", "validate_structure",
           "register_checker", "CHECKERS", "Context", "Derived", "ClaimReport",
           "VerifyReport", "MalformedCertificate"]
