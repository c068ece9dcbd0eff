"""The input space of a campaign: mapping, rounding, inversion, keys, events."""

import math

import numpy as np
import pytest

from hybridverify.campaign.space import build_space, run_key
from hybridverify.campaign.campaign_spec import parse_spec
from hybridverify.check.run import load_problem
from hybridverify.errors import InputError


def test_space_maps_rounds_inverts_and_keys():
    automaton = load_problem("problem3")
    spec = parse_spec({"start": {"x": [-60.0, -20.0], "heading_deg": [-30.0, 30.0]},
                       "current": {"speed": [0.0, 0.4], "direction_deg": [-180.0, 180.0]},
                       "hydrodynamics": {"derivatives": ["N_r"], "range": 0.2}})
    space = build_space(spec, automaton, automaton.cases[0])
    assert space.names == ["x", "heading_deg", "speed", "direction_deg", "k_N_r"]
    u = np.array([0.123456789, 0.5, 1.0, 0.25, 0.0])
    p = space.point(u)
    assert p["x"] == round(-60.0 + 0.123456789 * 40.0, 4)
    assert p["y"] == 0.0 and p["rov_surge"] == 0.3            # from base case 1
    assert p["speed"] == 0.4 and p["direction_deg"] == -90.0
    assert math.isclose(p["vcy"], -0.4) and p["ucx"] == 0.0     # polar -> components
    assert p["k_N_r"] == 0.8 and space.factors(p) == {"N_r": 0.8}
    assert np.allclose(space.unit(p), u, atol=1e-5)
    data = space.case_data(p)
    assert data["auv_attitude"][2] == math.radians(p["heading_deg"])
    assert data["rov_mode"] == "surge"
    key = run_key("problem3", 1, p)
    assert key == run_key("problem3", 1, dict(p)) and len(key) == 16
    assert key != run_key("problem3", 2, p)
    assert key != run_key("problem3", 1, {**p, "x": p["x"] + 1e-4})


def test_abort_time_is_an_input_of_automata_with_the_abort_event():
    from hybridverify.campaign import Campaign, CampaignOptions
    spec = parse_spec({"start": {"x": [-60.0, -30.0]}, "events": {"abort_at": [5.0, 60.0]}})
    campaign = Campaign("problem5", spec, CampaignOptions(samples=2))
    key, _, point = campaign.plan[0]
    assert "abort_at" in campaign.space.names and 5.0 <= point["abort_at"] <= 60.0
    assert campaign.space.case_events(point) == [("abort_cmd", point["abort_at"])]
    assert campaign.command(point).endswith(f"--abort-at={point['abort_at']!r}")
    with pytest.raises(InputError, match="abort_cmd"):
        Campaign("problem3", spec, CampaignOptions(samples=2))
