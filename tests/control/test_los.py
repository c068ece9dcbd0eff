"""Line-of-sight guidance (5.12)-(5.15) and waypoint switching (section 5.6)."""

import math

import numpy as np
import pytest

from hybridverify.control.los import (LOSManeuver, LOSParams, WaypointTracker,
                                      along_track_distance, los_heading, los_heading_error,
                                      should_switch)
from hybridverify.control.maneuver import ManeuverContext
from hybridverify.control.planning import Waypoint

from maneuver_sim import first_done, run


def test_los_heading_points_at_the_waypoint():
    assert math.isclose(los_heading((0, 0), (10, 0)), 0.0)
    assert math.isclose(los_heading((0, 0), (0, 10)), math.pi / 2)      # +y: starboard
    assert math.isclose(los_heading((1, 1), (-9, 1)), math.pi)
    assert math.isclose(los_heading((0, 0), (-5, -5)), -3 * math.pi / 4)


def test_waypoint_on_the_vehicle_keeps_the_fallback_heading():
    assert los_heading((3.0, 4.0), (3.0, 4.0), fallback=1.25) == 1.25


def test_heading_error_wraps_at_plus_minus_180_degrees():
    assert los_heading_error(math.pi, 0.0) == -math.pi
    assert los_heading_error(-math.pi, 0.0) == -math.pi
    assert los_heading_error(0.0, math.pi) == -math.pi
    eps = 1e-9
    assert math.isclose(los_heading_error(math.pi - eps, 0.0), math.pi - eps)
    assert math.isclose(los_heading_error(math.pi + eps, 0.0), -math.pi + eps)
    assert math.isclose(los_heading_error(3.0, -3.0), 6.0 - 2 * math.pi)


def test_along_track_distance_and_switch_rule():
    # track (0,0) -> (10,0); vehicle 4 m abeam, 3 m short of the waypoint
    assert math.isclose(along_track_distance((7, 4), (0, 0), (10, 0)), 3.0)
    assert math.isclose(along_track_distance((12, -4), (0, 0), (10, 0)), -2.0)
    # zero-length track: plain distance
    assert math.isclose(along_track_distance((3, 4), (0, 0), (0, 0)), 5.0)
    assert should_switch((9.5, 0.5), (0, 0), (10, 0), watch_radius=1.0, s_min=-100.0)
    assert not should_switch((7, 4), (0, 0), (10, 0), watch_radius=1.0, s_min=0.0)
    # large cross-track error: switch when the projection reaches S_min
    assert should_switch((10.2, 4), (0, 0), (10, 0), watch_radius=1.0, s_min=0.0)


def test_tracker_skips_waypoints_on_the_vehicle_in_one_sample():
    wps = [Waypoint(0, 0), Waypoint(0, 0), Waypoint(5, 0)]
    tr = WaypointTracker(wps, origin=(0, 0), watch_radius=1.0, s_min=-1e9)
    assert tr.update((0.0, 0.0)) == 2 and tr.index == 2 and not tr.finished
    assert tr.update((4.5, 0.0)) == 1 and tr.finished


def _ctx(x, y, psi=0.0, u=1.5):
    return ManeuverContext.from_vehicles(0.0, [x, y, 0, 0, 0, psi], [u, 0, 0, 0, 0, 0],
                                         np.zeros(6), np.zeros(6))


def test_los_maneuver_waypoint_exactly_on_the_vehicle_is_done_at_once():
    m = LOSManeuver(LOSParams(waypoints=(Waypoint(-20.0, 5.0),)))
    out = m.references(_ctx(-20.0, 5.0, psi=0.4))
    assert out.done
    assert out.signals["waypoint_index"] == 1
    assert math.isfinite(out.references.psi)


def test_los_maneuver_references_at_zero_speed_and_after_the_last_waypoint():
    m = LOSManeuver(LOSParams(waypoints=(Waypoint(-10.0, 0.0), Waypoint(-10.0, 10.0))))
    out = m.references(_ctx(-20.0, 0.0, psi=math.pi, u=0.0))
    assert not out.done and math.isclose(out.references.psi, 0.0, abs_tol=1e-12)
    assert out.references.surge == 1.5
    # reach both: done, and the heading holds the last track's direction (+y)
    m.references(_ctx(-10.0, 0.5))
    out = m.references(_ctx(-10.0, 9.5))
    assert out.done and math.isclose(out.references.psi, math.pi / 2)


def test_los_visits_every_corner_of_a_40_m_square_in_order():
    """In the frame of an ROV moving at 0.3 m/s: corners reached within R_w, in order."""
    corners = [(-40.0, -20.0), (-40.0, 20.0), (-80.0, 20.0), (-80.0, -20.0)]
    params = LOSParams(waypoints=tuple(Waypoint(*c) for c in corners), watch_radius=2.0,
                       s_min=-1e9, surge=1.2)        # S_min off: only a visit switches
    r = run(LOSManeuver(params), auv=(-80.0, -20.0, 0.0, 0.0), rov_surge=0.3, duration=200.0,
            stop=None)
    index = r.signal("waypoint_index")
    switches = np.nonzero(np.diff(index) > 0)[0] + 1
    assert list(index[switches]) == [1, 2, 3, 4]
    for k, i in enumerate(switches):
        assert np.hypot(*(r.rel[i, :2] - corners[k])) <= 2.0 + 0.1   # one sample of travel
    assert first_done(r) == switches[-1]


def test_los_turns_round_to_a_waypoint_dead_astern():
    """Heading error of exactly 180 degrees: one steady turn, no dithering between sides."""
    m = LOSManeuver(LOSParams(waypoints=(Waypoint(-30.0, 0.0),)))
    r = run(m, auv=(0.0, 0.0, 0.0, 0.0), duration=60.0)
    done = first_done(r)
    assert done is not None and r.t[done] < 40.0
    err = np.abs(r.signal("los_error"))
    turning = err > math.radians(20)
    rate = r.trace.nu_auv[turning, 5]
    rate = rate[np.abs(rate) > 1e-3]
    assert np.all(rate > 0) or np.all(rate < 0)


def test_los_from_rest_reaches_a_waypoint_abeam():
    m = LOSManeuver(LOSParams(waypoints=(Waypoint(0.0, 25.0),)))
    r = run(m, auv=(0.0, 0.0, 0.0, 0.0), surge0=0.0, duration=60.0)
    assert first_done(r) is not None
    assert np.all(np.isfinite(r.trace.inputs))


def test_los_params_reject_bad_values():
    with pytest.raises(ValueError):
        LOSParams(watch_radius=-1.0)
    with pytest.raises(ValueError):
        LOSParams(surge_frame="earth")
