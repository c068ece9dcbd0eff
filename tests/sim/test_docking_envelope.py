"""The docking envelope (hybridverify.sim.docking_envelope): shapes, derived columns,
RunInputs, the LAUV's top speed and the ROV-body clearance of a start region."""

import math

import pytest

from hybridverify.check.run import load_problem
from hybridverify.sim.docking_envelope import (DockingEnvelope, start_clearance,
                                               top_speed_through_water)
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.rov import ROV


def test_top_speed_through_water_is_the_capped_full_thrust_surge():
    lauv = LAUV()
    u = (-2.4 + math.sqrt(2.4 ** 2 + 4 * 2.4 * 20.0)) / (2 * 2.4)     # 2.43 m/s at 20 N
    assert lauv.steady_thrust(u) == pytest.approx(lauv.thrust_limit)
    assert top_speed_through_water(lauv) == lauv.max_speed == 2.0
    uncapped = LAUV(max_speed=5.0)
    assert top_speed_through_water(uncapped) == pytest.approx(u)
    assert top_speed_through_water(uncapped.scaled({"X_uu": 2.0})) < u     # more drag


def _without_hull_rule(tmp_path):
    """Problem 4's envelope with ``turn_clear_of_hull`` off (the plain annulus map)."""
    text = open(load_problem("problem4").source).read()
    assert "turn_clear_of_hull = true\n" in text
    path = tmp_path / "p4.toml"
    path.write_text(text.replace("turn_clear_of_hull = true\n", ""))
    return load_problem(path).envelope


def test_problem4_annulus_point_and_inputs(tmp_path):
    env = _without_hull_rule(tmp_path)
    assert isinstance(env, DockingEnvelope) and env.base_case == 3
    assert [d.name for d in env.dims] == ["r", "bearing_deg", "heading_deg", "speed",
                                          "direction_deg"]
    p = env.point([0.0, 0.5, 0.25, 1.0, 0.75])     # r = 1.95 at bearing 0, from (1.05, 0)
    assert p["r"] == 1.95 and p["bearing_deg"] == 0.0
    assert p["x"] == 3.0 and p["y"] == 0.0 and p["heading_deg"] == -90.0
    assert p["speed"] == 0.3 and p["direction_deg"] == 90.0
    assert p["ucx"] == 0.0 and p["vcy"] == 0.3
    run = env.inputs(p)
    assert run.data == {"auv_position": [3.0, 0.0, 0.0],
                        "auv_attitude": [0.0, 0.0, math.radians(-90.0)],
                        "current": [0.0, 0.3, 0.0], "rov_surge": 0.3, "rov_mode": "surge"}
    assert run.events == () and run.factors == {}
    import pickle
    assert pickle.loads(pickle.dumps(env)).point([0.1] * 5) == env.point([0.1] * 5)
    assert pickle.loads(pickle.dumps(run)) == run


def test_every_problem4_start_is_within_30_m_and_clear_of_the_body():
    env = load_problem("problem4").envelope
    for u in [[0, 0.5, 0, 0, 0], [1, 0.0, 0, 0, 0], [1, 0.5, 0, 0, 0], [0, 0.0, 0, 0, 0]]:
        p = env.point(u)
        assert math.hypot(p["x"], p["y"]) <= 30.0 + 1e-9
    inner = env.point([0, 0.0, 0, 0, 0])           # bearing -180: behind the dock entry
    assert inner["x"] == pytest.approx(1.05 - 1.95) and math.hypot(inner["x"], inner["y"]) < 5


def test_relative_heading_points_at_the_rov(tmp_path):
    text = open(load_problem("problem3").source).read()
    old = "[envelope.heading]\ndeg = [-30.0, 30.0]"
    assert old in text
    path = tmp_path / "p3.toml"
    path.write_text(text.replace(old, "[envelope.heading]\ndeg = [-30.0, 30.0]\nrelative = true"))
    env = load_problem(path).envelope
    assert "heading_rel_deg" in [d.name for d in env.dims]
    p = env.point([0.0, 0.5, 0.5, 0.0, 0.0])       # x = -70, y = 0, relative 0
    assert (p["x"], p["y"], p["heading_rel_deg"], p["heading_deg"]) == (-70.0, 0.0, 0.0, 0.0)
    p = env.point([1.0, 1.0, 0.5, 0.0, 0.0])       # x = -10, y = 20: the ROV is at -63.4 deg
    assert p["heading_deg"] == pytest.approx(math.degrees(math.atan2(-20, 10)), abs=1e-4)


def test_problem5_point_carries_the_abort_time():
    env = load_problem("problem5").envelope
    assert env.dims[-1].name == "abort_at" and (env.dims[-1].lo, env.dims[-1].hi) == (0, 300)
    p = env.point([0.5] * len(env.dims))
    assert env.inputs(p).events == (("abort_cmd", 150.0),)
    assert "docked" not in env.properties and "abort_leaves_zone" in env.properties


def test_fixed_inputs_keep_the_base_case_values():
    env = load_problem("problem1").envelope
    p = env.point([0.5] * len(env.dims))
    assert (p["ucx"], p["vcy"], p["wcz"], p["rov_surge"]) == (0.0, 0.0, 0.0, 0.0)
    assert env.inputs(p).data["rov_mode"] == "hold"


def test_start_clearance():
    rov = ROV()
    behind = {"x": (-70.0, -10.0), "y": (-20.0, 20.0), "z": (0.0, 0.0)}
    assert start_clearance(behind, "box", (0, 0), rov) == pytest.approx(10.0)
    deep = {"x": (-1.0, 1.0), "y": (-1.0, 1.0), "z": (3.0, 5.0)}
    assert start_clearance(deep, "box", (0, 0), rov) == pytest.approx(3.0 - 0.85)
    ring = {"r": (1.95, 28.95), "bearing_deg": (-180.0, 180.0), "z": (0.0, 0.0)}
    far_corner = math.hypot(1.05, 0.8)
    assert start_clearance(ring, "annulus", (1.05, 0.0), rov) == pytest.approx(1.95 - far_corner)
    behind_dock = {"r": (0.5, 10.0), "bearing_deg": (170.0, 190.0), "z": (0.0, 0.0)}
    c = start_clearance(behind_dock, "annulus", (0.0, 0.0), rov)
    true = 0.5 * math.cos(math.radians(10.0))      # the sector's corner at bearing 170 deg
    assert true - 0.01 <= c <= true                # the grid bound errs on the safe side
    into = {"r": (0.5, 10.0), "bearing_deg": (-10.0, 10.0), "z": (0.0, 0.0)}
    assert start_clearance(into, "annulus", (0.0, 0.0), rov) == 0.0
