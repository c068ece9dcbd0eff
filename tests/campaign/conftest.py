"""Fixtures of the campaign tests (the helpers are in campaign_helpers.py)."""

from __future__ import annotations

import pytest

from campaign_helpers import SMALL, SMALL_TOML
from hybridverify.campaign import parse_spec


@pytest.fixture()
def small_spec():
    return parse_spec(SMALL, source="small.toml")


@pytest.fixture()
def small_toml(tmp_path):
    p = tmp_path / "small.toml"
    p.write_text(SMALL_TOML)
    return p
