"""certificates layer of hybridverify: stability, sliding, matching and attainability claims,
the certificate file and its independent checker (docs/certificates.md).

Modules, one job each: ``sx_interval_eval`` (interval evaluation with derivatives of CasADi
graphs, on :mod:`hybridverify.intervals`),
``cover`` (box tiling with mean-value bounds), ``polytopes`` (vertex matrices), ``lyapunov``
(LMIs with cvxpy + Clarabel), ``sliding`` (sliding and reaching conditions on the 6-DOF
model), ``crosstrack`` (the local cross-track law), ``matching`` (matching condition and
cross-track sliding), ``attainability`` (Theorem 6), ``document`` (the file, issuer registry),
``verify`` (re-checking), and the trusted ``checker`` subpackage.  Verdicts (``Status``,
``Verdict``, ``combine``) are the package-wide vocabulary of :mod:`hybridverify.verdicts`.

The names below are loaded lazily, so that importing the trusted
``hybridverify.certificates.checker`` does not load the solvers (cvxpy, scipy, the control
layer) through this package's ``__init__``.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "max_decay_rate": "lyapunov", "check_lyapunov": "lyapunov",
    "certify_autopilot": "lyapunov", "certify_design": "lyapunov",
    "LyapunovResult": "lyapunov",
    "StateBox": "sliding", "check_sliding_condition": "sliding",
    "check_reaching_time": "sliding", "trim_state": "sliding", "box_around": "sliding",
    "SlidingResult": "sliding",
    "matching_condition": "matching", "check_current_matching": "matching",
    "current_linearization": "matching", "check_crosstrack_sliding": "matching",
    "CrossTrackGains": "crosstrack",
    "attainability_margin": "attainability", "AttainabilityResult": "attainability",
    "CoverSettings": "cover",
    "Claim": "document", "build_certificate": "document",
    "certify_regulation": "document", "canonical_bytes": "document",
    "certificate_bytes": "document", "document_hash": "document",
    "write_certificate": "document", "issue": "document",
    "register_issuer": "document", "ISSUERS": "document",
    "register_checker": "checker", "Context": "checker", "Derived": "checker",
    "VerifyReport": "checker",
}

# light (checker + errors only), imported eagerly so that the function, not the submodule of
# the same name, is the package attribute
from hybridverify.certificates.verify import exit_code, verify  # noqa: E402

__all__ = sorted(list(_EXPORTS) + ["verify", "exit_code"])


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        module = importlib.import_module(f"hybridverify.certificates.{_EXPORTS[name]}")
        return getattr(module, name)
    raise AttributeError(f"module 'hybridverify.certificates' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(list(globals()) + __all__)
