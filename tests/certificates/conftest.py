"""Shared fixtures: one regulation-layer certificate issued per test session (about 4 s)."""

from __future__ import annotations

import json

import pytest

from hybridverify.certificates.document import certificate_bytes, certify_regulation
from hybridverify.control.autopilot import LAUVAutopilot


@pytest.fixture(scope="session")
def autopilot() -> LAUVAutopilot:
    return LAUVAutopilot()


@pytest.fixture(scope="session")
def certificate_doc(autopilot) -> dict:
    return certify_regulation(autopilot)


@pytest.fixture(scope="session")
def certificate_bytes_(certificate_doc) -> bytes:
    return certificate_bytes(certificate_doc)


@pytest.fixture()
def certificate_file(tmp_path, certificate_bytes_):
    path = tmp_path / "regulation.json"
    path.write_bytes(certificate_bytes_)
    return path


@pytest.fixture()
def fresh_doc(certificate_bytes_) -> dict:
    """A private, mutable copy of the issued certificate."""
    return json.loads(certificate_bytes_)
