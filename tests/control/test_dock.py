"""Docking: direct dock (5.13.1), docked hold, and maneuvers sequenced by hand (Table 6.1)."""

import math
import tomllib
from pathlib import Path

import numpy as np

from hybridverify.control import make_maneuver
from hybridverify.control.dock import (DirectDockManeuver, DirectDockParams, DockedManeuver,
                                          dock_axis_direction)
from hybridverify.control.maneuver import ManeuverChain, ManeuverContext
from hybridverify.control.planning import PlanParams, plan_docking

from maneuver_sim import crossed_dock_plane, run

TABLES = Path(__file__).resolve().parents[2] / "hybridverify" / "data" / "reference" / \
    "thesis-tables.toml"


def table_case(problem, case):
    cases = tomllib.loads(TABLES.read_text())["case"]
    return next(c for c in cases if c["problem"] == problem and c["case"] == case)


def test_dock_axis_line_of_sight():
    assert np.allclose(dock_axis_direction((-5.0, 0.0), 0.0, 3.0), [1.0, 0.0])
    d = dock_axis_direction((-5.0, 3.0), 0.0, 3.0)
    assert np.allclose(d, np.array([1.0, -1.0]) / math.sqrt(2))
    # a tilted axis: on the axis the line of sight runs along it
    h = 0.3
    on_axis = (-4.0 * math.cos(h), 1.0 - 4.0 * math.sin(h))
    assert np.allclose(dock_axis_direction(on_axis, 1.0, 3.0, h), [math.cos(h), math.sin(h)])


def _run_case(problem, case, maneuvers, *, offset_gain=2.0, duration=150.0, cone=None):
    c = table_case(problem, case)
    rs = c["rov_surge"]
    plan = plan_docking(PlanParams(surge=c["surge"] - rs, final_surge=c["final_surge"] - rs,
                                   offset_gain=offset_gain), tuple(c["current"]), cone)
    x, y, z = c["auv_position"]
    r = run(ManeuverChain(maneuvers), auv=(x, y, z, c["auv_attitude"][2]), surge0=c["surge"],
            rov_surge=rs, current=tuple(c["current"]), duration=duration, plan=plan,
            cone=cone, stop=lambda t, xx: t > 0 and crossed_dock_plane(t, xx))
    return r


def _docked(r, t_max):
    end = r.rel[-1]
    assert end[0] >= 0.0 and r.t[-1] < t_max, "x = 0 was never reached"
    return math.hypot(end[1], end[2])


def test_problem_1_case_1_docks_with_maneuvers_sequenced_by_hand():
    """Table 6.1, P1 case 1: LOS along the glide path, then follow track into the dock."""
    r = _run_case(1, 1, [make_maneuver("los", {"waypoints": "approach"}),
                         make_maneuver("follow_track", {"waypoints": "final"})])
    assert _docked(r, 120.0) < 0.5
    # it flew the whole glide path (back to its first waypoint at x = -40) and stayed level
    assert r.rel[:, 0].min() < -38.0
    assert np.all(np.isfinite(r.trace.inputs))


def test_problem_3_case_1_docks_in_a_cross_current_behind_a_moving_rov():
    """P3 case 1 (vcy = 0.3 m/s, ROV at 0.3 m/s).  Our cross-track law leaves no steady
    offset, so the plan is built without the (6.12) compensation (offset_gain = 0)."""
    r = _run_case(3, 1, [make_maneuver("los", {"waypoints": "approach"}),
                         make_maneuver("follow_track")], offset_gain=0.0)
    assert _docked(r, 120.0) < 0.5


def test_final_leg_along_a_cone_heading_docks():
    class Cone:
        cone_heading = 0.15

    r = _run_case(3, 1, [make_maneuver("los", {"waypoints": "approach"}),
                         make_maneuver("follow_track")], offset_gain=0.0, cone=Cone())
    assert _docked(r, 120.0) < 0.5
    # the last metres were flown along the cone's line (course over the ROV frame)
    tail = r.rel[-40:, :2]
    course = math.atan2(*(tail[-1] - tail[0])[::-1])
    assert abs(course - 0.15) < math.radians(4)


def test_problem_4_case_1_direct_dock_from_inside_the_reach_set():
    """P4 case 1: (-2, 0), ROV at 0.3 m/s, vcy = 0.3 m/s: docks directly (thesis: 2.05 s)."""
    r = _run_case(4, 1, [DirectDockManeuver(DirectDockParams(surge=0.7))], duration=10.0)
    assert _docked(r, 5.0) < 0.5
    assert r.signal("docked")[-1] == 1.0 and r.signal("done")[-1] == 1.0


def test_direct_dock_at_zero_speed_and_with_the_vehicle_on_the_dock():
    m = DirectDockManeuver()
    ctx = ManeuverContext.from_vehicles(0.0, [0, 0, 0, 0, 0, 0], np.zeros(6), np.zeros(6),
                                        np.zeros(6))
    out = m.references(ctx)
    assert out.done and out.signals["docked"] == 1.0 and out.signals["dock_distance"] == 0.0
    assert math.isclose(out.references.psi, 0.0, abs_tol=1e-12)


def test_docked_hold_moves_with_the_rov():
    # ROV moving at 0.4 m/s through the water, heading 1 rad: hold its heading and speed
    ctx = ManeuverContext.from_vehicles(0.0, [0, 0, 3, 0, 0, 1.0], [0.4, 0, 0, 0, 0, 0],
                                        [0, 0, 3, 0, 0, 1.0], [0.4, 0, 0, 0, 0, 0],
                                        (0.0, 0.2, 0.0))
    out = DockedManeuver().references(ctx)
    assert out.done
    assert math.isclose(out.references.psi, 1.0) and math.isclose(out.references.surge, 0.4)
    assert math.isclose(out.references.depth, 3.0)
