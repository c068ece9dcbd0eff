"""Roundabout: zones (figure 5.10), gradient lines (5.30)-(5.34), and going round a moving ROV."""

import math

import numpy as np
import pytest

from hybridverify.control import make_maneuver
from hybridverify.control.los import LOSManeuver, LOSParams
from hybridverify.control.maneuver import ManeuverChain, ManeuverContext
from hybridverify.control.planning import PlanParams, plan_docking
from hybridverify.control.roundabout import (RoundaboutManeuver, RoundaboutParams, Zone,
                                             avoidance_bounds, circulation_for, classify_zone,
                                             dipole_gradient, geometric_gradient,
                                             segment_clears_circle, tangent_direction,
                                             zone_flags)

from maneuver_sim import first_done, run

GOAL = (-40.0, 0.0)
R = 5.0


@pytest.mark.parametrize("method", ["exact", "thesis"])
def test_zones_of_the_thesis_cases(method):
    assert classify_zone((-2.0, 1.0), GOAL, method=method) is Zone.SAFETY      # P4 case 2
    assert classify_zone((20.0, 0.0), GOAL, method=method) is Zone.AVOIDANCE   # P4 case 3
    assert classify_zone((10.0, 10.0), GOAL, method=method) is Zone.LINE_OF_SIGHT  # P4 case 4
    # between the goal and the ROV the line of sight is clear
    assert classify_zone((-10.0, 0.0), GOAL, method=method) is Zone.LINE_OF_SIGHT
    assert classify_zone((5.0, 0.0), GOAL, method=method) is Zone.AVOIDANCE    # on the circle
    flags = zone_flags((20.0, 0.0), GOAL, method=method)
    assert sum(flags.values()) == 1 and flags["in_avoidance_zone"]


def test_thesis_bounds_are_the_lines_from_the_goal_through_plus_minus_r():
    goal = (-30.0, 2.0)
    y_min, y_max = avoidance_bounds(0.0, goal, R)
    assert math.isclose(y_max, R) and math.isclose(y_min, -R)
    y_min, y_max = avoidance_bounds(goal[0], goal, R)
    assert math.isclose(y_max, goal[1]) and math.isclose(y_min, goal[1])
    with pytest.raises(ValueError):
        avoidance_bounds(0.0, (10.0, 0.0), R)


def test_exact_zone_is_the_segment_test():
    rng = np.random.default_rng(0)
    for _ in range(200):
        p = rng.uniform(-30, 30, 2)
        zone = classify_zone(p, GOAL)
        if np.hypot(*p) < R:
            assert zone is Zone.SAFETY
        else:
            ts = np.linspace(0, 1, 2001)
            seg = p[None, :] + ts[:, None] * (np.array(GOAL) - p)[None, :]
            blocked = np.min(np.hypot(seg[:, 0], seg[:, 1])) < R - 1e-6
            if abs(np.min(np.hypot(seg[:, 0], seg[:, 1])) - R) > 1e-3:
                assert (zone is Zone.AVOIDANCE) == blocked


def test_gradient_inside_the_safety_circle_points_away_5_30():
    g = geometric_gradient((2.0, -1.0), GOAL, 1)
    assert g.zone is Zone.SAFETY and np.allclose(g.direction, np.array([2.0, -1.0]) / math.sqrt(5))
    g = geometric_gradient((0.0, 0.0), GOAL, 1)            # at the centre: a unit direction
    assert math.isclose(np.hypot(*g.direction), 1.0)


def test_avoidance_gradient_is_tangent_to_the_clearance_circle_5_31():
    rc = R + 2.0
    for p, c in [((20.0, 0.0), 1), ((20.0, 0.0), -1), ((12.0, -4.0), -1), ((15.0, 8.0), 1)]:
        g = geometric_gradient(p, GOAL, c, R, 2.0)
        assert g.zone is Zone.AVOIDANCE and g.alpha == 1.0
        p = np.array(p)
        # the ray p + s G touches the circle: its closest approach to the ROV is rc
        s = -float(p @ g.direction)
        assert s > 0 and math.isclose(np.hypot(*(p + s * g.direction)), rc, rel_tol=1e-9)
        # the circulation sense is the requested one
        assert np.sign(p[0] * g.direction[1] - p[1] * g.direction[0]) == c


def test_gradient_is_continuous_across_the_sector_boundaries_5_32():
    # safety circle -> blend band: radial at |x| = R on both sides
    for ang in (0.3, 1.5, 2.8):
        u = np.array([math.cos(ang), math.sin(ang)])
        goal = -40.0 * u
        inside = geometric_gradient((R - 1e-7) * u, goal, 1)
        outside = geometric_gradient((R + 1e-7) * u, goal, 1)
        assert np.allclose(inside.direction, outside.direction, atol=1e-6)
    # blend band -> tangent sector at |x| = R + clearance
    p = np.array([0.0, 7.0])
    a = geometric_gradient(p * (1 - 1e-9), (40.0, 0.0), 1)
    b = geometric_gradient(p * (1 + 1e-9), (40.0, 0.0), 1)
    assert np.allclose(a.direction, b.direction, atol=1e-4)
    # tangent sector -> line-of-sight sector: the tangent passes through the goal there
    rc = 7.0
    d = math.hypot(*GOAL)
    phi_t = math.pi - math.acos(rc / d)            # tangent point from the goal, +y side
    t_pt = rc * np.array([math.cos(phi_t), math.sin(phi_t)])
    line = t_pt - np.array(GOAL)
    for s in (1 - 1e-6, 1 + 1e-6):
        q = np.array(GOAL) + (1.0 + 0.3) * line * s
        g = geometric_gradient(q, GOAL, 1)        # +y side: clockwise round to the goal
        assert np.allclose(g.direction, -line / np.hypot(*line), atol=1e-3)


def test_blend_weight_runs_from_radial_to_circling():
    for d, alpha in [(5.0, 0.0), (6.0, 0.5), (6.999, 0.9995)]:
        g = geometric_gradient((d, 0.0), GOAL, 1)
        assert math.isclose(g.alpha, alpha, abs_tol=1e-9)
    assert np.allclose(geometric_gradient((5.0, 0.0), GOAL, 1).direction, [1.0, 0.0])
    assert np.allclose(tangent_direction((7.0, 0.0), 7.0, 1), [0.0, 1.0])


def test_line_of_sight_gradient_points_at_the_goal_and_is_zero_on_it():
    g = geometric_gradient((-10.0, 3.0), GOAL, 1)
    assert g.zone is Zone.LINE_OF_SIGHT
    assert np.allclose(g.direction, np.array([-30.0, -3.0]) / math.hypot(30, 3))
    assert np.allclose(geometric_gradient(GOAL, GOAL, 1).direction, 0.0)


def test_circulation_takes_the_short_way_and_the_heading_on_the_axis():
    assert circulation_for((20.0, 1.0), GOAL) == 1          # +y side: clockwise from above
    assert circulation_for((20.0, -1.0), GOAL) == -1
    assert circulation_for((20.0, 0.0), GOAL, heading=0.5) == 1
    assert circulation_for((20.0, 0.0), GOAL, heading=-0.5) == -1
    assert circulation_for((20.0, 0.0), GOAL) == 1


def test_dipole_gradient_lines_never_enter_the_safety_circle():
    """With charge 1 the field lines are circles through the ROV and the goal (docstring)."""
    assert np.allclose(dipole_gradient((2.0, 0.0), GOAL).direction, [1.0, 0.0])
    g = dipole_gradient((-38.0, 0.5), GOAL).direction
    assert float(g @ (np.array(GOAL) - np.array([-38.0, 0.5]))) > 0
    for start in [(0.0, 8.0), (-10.0, 6.0), (10.0, 10.0), (6.0, -4.0)]:
        p = np.array(start, dtype=float)
        closest = np.hypot(*p)
        for _ in range(40000):
            k1 = dipole_gradient(p, GOAL).direction
            k2 = dipole_gradient(p + 0.05 * k1, GOAL).direction
            p = p + 0.05 * k2
            closest = min(closest, np.hypot(*p))
            if np.hypot(*(p - GOAL)) < 0.2:
                break
        assert np.hypot(*(p - GOAL)) < 0.2, start
        assert closest >= R, start


def test_goal_on_the_vehicle_keeps_heading():
    m = RoundaboutManeuver(RoundaboutParams(goal=(-20.0, 0.0)))
    ctx = ManeuverContext.from_vehicles(0.0, [-20, 0, 0, 0, 0, 0.7], np.zeros(6), np.zeros(6),
                                        np.zeros(6))
    out = m.references(ctx)
    assert out.done and math.isclose(out.references.psi, 0.7)


def _roundabout_then_los(auv, rov_surge=0.3, current=(0.0, 0.0, 0.0), surge0=1.5, **params):
    plan = plan_docking(PlanParams(surge=1.2, final_surge=0.7))
    chain = ManeuverChain([RoundaboutManeuver(RoundaboutParams(**params)),
                           LOSManeuver(LOSParams(waypoints=(plan.first,), surge=1.2))])
    r = run(chain, auv=auv, surge0=surge0, rov_surge=rov_surge, current=current,
            duration=120.0, plan=plan)
    stage = r.signal("stage")
    handover = int(np.argmax(stage > 0))
    assert stage[handover] == 1, "the roundabout never finished"
    assert first_done(r) is not None, "the goal was never reached"
    return r, handover, plan


def test_roundabout_from_in_front_of_a_moving_rov_goes_round_outside_5_m():
    """P4 case 3: from (20, 0) in front of an ROV at 0.3 m/s; ends behind in the LOS zone."""
    r, k, plan = _roundabout_then_los((20.0, 0.0, 0.0, 0.0))
    done = first_done(r)
    assert r.dist[:done + 1].min() > 5.0
    assert r.rel[k, 0] < 0.0                                   # behind the ROV
    for method in ("exact", "thesis"):
        assert classify_zone(r.rel[k, :2], plan.first.xy, method=method) is Zone.LINE_OF_SIGHT
    # it went round: the bearing from the ROV sweeps from ahead (0) to astern (180 deg)
    bearing = np.unwrap(np.arctan2(r.rel[:done + 1, 1], r.rel[:done + 1, 0]))
    assert abs(bearing[k] - bearing[0]) > math.radians(90)
    assert abs(bearing[-1] - bearing[0]) > math.radians(170)


@pytest.mark.parametrize("auv,current,surge0", [
    ((20.0, 0.0, 0.0, math.pi), (0.0, 0.0, 0.0), 1.5),         # facing the ROV: +/-180 deg
    ((10.0, 10.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.5),            # P4 case 4 with psi = 0
    ((20.0, 0.0, 0.0, 0.0), (0.0, -0.7, 0.0), 1.5),            # strong cross current
    ((20.0, 2.0, 0.0, 0.0), (0.0, 0.0, 0.0), 0.0),             # from rest
])
def test_roundabout_keeps_out_of_the_safety_zone(auv, current, surge0):
    r, k, plan = _roundabout_then_los(auv, current=current, surge0=surge0)
    assert r.dist[:first_done(r) + 1].min() > 5.0
    assert r.rel[k, 0] < 0.0


def test_roundabout_params_from_a_data_table():
    m = make_maneuver("roundabout", {"goal": [-30.0, 0.0], "method": "dipole",
                                     "circulation": "counterclockwise"})
    assert m.params.goal == (-30.0, 0.0) and m.params.method == "dipole"
    assert segment_clears_circle((10, 10), (-40, 0), 5.0)
