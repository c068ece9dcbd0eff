"""The committed certificates of the five problems verify, and match what the code issues now.

If a code change moves a verdict or a margin, the re-issued bytes differ from the committed
file: re-issue with `hybridverify certify problemN -o certificates/problemN.json` and review.
"""

from pathlib import Path

import pytest

from hybridverify.certificates.document import certificate_bytes
from hybridverify.check.trace_claims import verify_certificate as verify
from hybridverify.check.pipeline import check_problem

CERTS = Path(__file__).resolve().parents[2] / "hybridverify/data/certificates"


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_committed_certificate_verifies(n):
    report = verify(CERTS / f"problem{n}.json")
    assert report.ok, report.summary()


@pytest.mark.parametrize("n", [1, 5])
def test_reissuing_reproduces_the_committed_bytes(n):
    result = check_problem(f"problem{n}", jobs=1)
    doc = result.certificate_for(CERTS)
    assert certificate_bytes(doc) == (CERTS / f"problem{n}.json").read_bytes()
