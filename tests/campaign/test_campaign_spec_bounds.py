"""Campaign ranges that must not go below zero are declared so (range_pair ge=0): located."""

import pytest

from campaign_helpers import SMALL_TOML
from hybridverify.campaign import load_spec
from hybridverify.errors import InputError


def _line(text, marker):
    return next(i for i, line in enumerate(text.splitlines(), 1) if marker in line)


@pytest.mark.parametrize("table, body, message", [
    ("current", "speed = [-0.1, 0.4]\ndirection_deg = 0.0",
     "current `speed` must be >= 0, got [-0.1, 0.4]"),
    ("rov", "surge = -0.2", "ROV `surge` must be >= 0, got -0.2"),
    ("events", "abort_at = [-5.0, 10.0]", "`abort_at` (s) must be >= 0, got [-5, 10]"),
])
def test_negative_ranges_are_located_errors(tmp_path, table, body, message):
    text = (SMALL_TOML.replace("vcy = [-0.2, 0.2]", body) if table == "current"
            else SMALL_TOML + f"\n[{table}]\n{body}\n")
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InputError) as err:
        load_spec(p)
    e = err.value
    key = body.split(" =")[0]
    assert e.file == str(p) and e.message == message
    assert e.location == f"[{table}] key `{key}`, line {_line(text, body.splitlines()[0])}"


def test_zero_is_allowed(tmp_path):
    p = tmp_path / "ok.toml"
    p.write_text(SMALL_TOML + "\n[rov]\nsurge = [0.0, 0.2]\n")
    assert load_spec(p).rov_surge.low == 0.0
