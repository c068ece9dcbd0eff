"""The hull rule of the docking envelope (``turn_clear_of_hull``, docs/envelope.md): the
heading coordinate maps onto the headings from which an escape clears the ROV hull."""

import math

import numpy as np
import pytest

from hybridverify.check.run import load_problem
from hybridverify.control.hull_clearance import box_distance, escape_clearances
from hybridverify.errors import InputError

#: inevitable collisions near the hull (docs/envelope.md): start, current, heading (deg)
COUNTEREXAMPLES = [((4.62, -1.54), (0.0, 0.0), 144.0),
                   ((3.0, 0.0), (0.0, 0.0), 180.0),     # at the bow
                   ((1.0, -3.5), (0.0, 0.3), 90.0)]     # at the side, current towards it


def _u(env, r, bearing, speed, direction, h):
    """The unit-cube point of problem 4's envelope at these (r, bearing, heading u, current)."""
    lo = {d.name: (d.lo, d.hi) for d in env.dims}

    def f(name, v):
        a, b = lo[name]
        return (v - a) / (b - a)
    return [f("r", r), f("bearing_deg", bearing), h, f("speed", speed),
            f("direction_deg", direction)]


def _polar(env, xy, current):
    cx, cy = env.centre
    r = math.hypot(xy[0] - cx, xy[1] - cy)
    b = math.degrees(math.atan2(xy[1] - cy, xy[0] - cx))
    speed = math.hypot(*current)
    d = math.degrees(math.atan2(current[1], current[0])) if speed else 0.0
    return r, b, speed, d


def test_box_distance():
    x = np.array([-1.0, 1.0, 3.1, 3.1])
    y = np.array([0.0, 0.0, 0.8, 1.8])
    assert box_distance(x, y, 2.1, 1.6).tolist() == pytest.approx([1.0, 0.0, 1.0,
                                                                   math.hypot(1.0, 1.0)])


@pytest.mark.parametrize("xy, current, heading", COUNTEREXAMPLES)
def test_counterexample_headings_are_never_produced(xy, current, heading):
    env = load_problem("problem4").envelope
    assert env.hull_rule is not None
    r, b, speed, d = _polar(env, xy, current)
    # every escape from the counterexample hits the hull
    drift = (current[0] - 0.3, current[1])
    assert escape_clearances(xy, np.radians([heading]), 1.5, drift, 2.1, 1.6, 0.575)[0] < 0
    got = []
    for h in np.linspace(0.0, 1.0, 241):
        p = env.point(_u(env, r, b, speed, d, h))
        assert math.hypot(p["x"] - xy[0], p["y"] - xy[1]) < 2e-4
        got.append(p["heading_deg"])
    got = np.array(got)
    gap = np.abs((got - heading + 180.0) % 360.0 - 180.0)
    assert gap.min() > 2.0        # the excluded arc around the counterexample's heading
    assert np.all(np.diff(got) >= 0)        # monotone in u: a map onto the admissible arcs
    # every produced heading has an escape
    drift = (env.point(_u(env, r, b, speed, d, 0.5))["ucx"] - 0.3,
             env.point(_u(env, r, b, speed, d, 0.5))["vcy"])
    assert np.all(escape_clearances(xy, np.radians(got[::4]), 1.5, drift, 2.1, 1.6,
                                    0.575) > -0.01)


def test_far_start_keeps_every_heading(tmp_path):
    env = load_problem("problem4").envelope
    text = open(env_source()).read().replace("turn_clear_of_hull = true\n", "")
    path = tmp_path / "p4.toml"
    path.write_text(text)
    plain = load_problem(path).envelope
    for h in np.linspace(0.0, 1.0, 37):
        u = _u(env, 25.0, 30.0, 0.3, -120.0, float(h))
        assert env.point(u) == plain.point(u)      # the identity far from the ROV


def env_source():
    return load_problem("problem4").source


def test_point_is_deterministic_and_replays_exactly():
    env = load_problem("problem4").envelope
    u = _u(env, 4.0, -20.0, 0.3, 170.0, 0.37)
    p = env.point(u)
    assert env.point(list(u)) == p == load_problem("problem4").envelope.point(u)
    cmd = env.replay("problem4", p)
    assert f"--auv-attitude=0.0,0.0,{math.radians(p['heading_deg'])!r}" in cmd
    assert env.inputs(p).data["auv_attitude"][2] == math.radians(p["heading_deg"])
    d = env.to_dict()
    assert d["turn_clear_of_hull"] is True and "hull" in d["excluded"]
    assert "physically too strong" in env.claim


def _edited(tmp_path, old, new):
    text = open(env_source()).read()
    assert old in text
    path = tmp_path / "p4.toml"
    path.write_text(text.replace(old, new))
    return path


def test_fixed_heading_with_the_rule_is_an_input_error(tmp_path):
    path = _edited(tmp_path, "deg = [-180.0, 180.0]\nturn_clear_of_hull", "deg = 10.0\n"
                   "turn_clear_of_hull")
    with pytest.raises(InputError, match="heading is fixed"):
        load_problem(path)


def test_drift_faster_than_the_lauv_is_an_input_error(tmp_path):
    # the water past the ROV as fast as the LAUV: a start may have no escaping heading
    path = _edited(tmp_path, "surge = 1.5, final_surge = 1.0, rov_surge = 0.3, current = "
                   "[0.0, 0.0, 0.0] }", "surge = 1.5, final_surge = 1.0, rov_surge = 0.3, "
                   "current = [0.0, 0.0, 0.0], initial_surge = 0.55 }")
    with pytest.raises(InputError, match="no heading that clears the ROV hull"):
        load_problem(path)
