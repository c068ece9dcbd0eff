"""Shared fixtures: small CheckResults built from real runs (no certificate data)."""

from __future__ import annotations

import pytest
from report_helpers import make_result

from hybridverify.check.problem_result import CheckResult


@pytest.fixture(scope="session")
def problem1_result() -> CheckResult:
    """problem1 case 1: docks, no reach tube (about half a second)."""
    return make_result("problem1")
