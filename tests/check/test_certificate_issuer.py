"""The certificate issuer is a declared field of the check result, nothing is attached later."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from hybridverify.check.pipeline import ProblemCertificateIssuer, check_problem
from hybridverify.check.problem_result import CheckResult

EXAMPLES = Path(__file__).resolve().parents[2] / "hybridverify/data/examples"
FIELDS = {f.name for f in dataclasses.fields(CheckResult)}


def test_issuer_and_document_are_declared_fields():
    assert {"certificate_issuer", "certificate_document"} <= FIELDS


@pytest.fixture(scope="module")
def problem1():
    return check_problem("problem1", case=1)


def test_a_vehicle_problem_reissues_its_certificate_for_a_directory(problem1, tmp_path):
    assert set(vars(problem1)) == FIELDS           # no attribute attached at run time
    assert isinstance(problem1.certificate_issuer, ProblemCertificateIssuer)
    home = problem1.certificate_for(Path(problem1.file).parent)
    assert home == problem1.certificate_document
    other = problem1.certificate_for(tmp_path)
    assert other["sha256"] != home["sha256"]                 # input paths are relative to it
    assert [c["id"] for c in other["claims"]] == [c["id"] for c in home["claims"]]


def test_a_problem_without_vehicle_claims_issues_nothing(tmp_path):
    result = check_problem(EXAMPLES / "thermostat.toml")
    assert set(vars(result)) == FIELDS
    assert result.certificate_issuer is None and result.certificate_document is None
    assert result.certificate_for(tmp_path) is None
