"""Motion planning (section 5.5): glide path, final surge, offset (5.11)/(6.12), cone heading."""

import math

import numpy as np
import pytest

from hybridverify.control.planning import (ConeProvider, MotionPlan, PlanParams, Waypoint,
                                           as_waypoints, offset_compensation, plan_docking)


class Cone:
    def __init__(self, heading):
        self._h = heading

    @property
    def cone_heading(self):
        return self._h


def test_default_glide_path_runs_along_minus_x_into_the_dock():
    plan = plan_docking(PlanParams(surge=1.5, final_surge=0.6))
    xs = [w.x for w in plan.waypoints]
    assert plan.first == Waypoint(-40.0, 0.0, 0.0, 1.5)          # P1 case 3: (-40, 0)
    assert all(b > a for a, b in zip(xs, xs[1:]))                  # in order towards the dock
    assert all(w.y == 0.0 and w.z == 0.0 for w in plan.waypoints)
    assert all(x < 0 for x in xs[:-1]) and xs[-1] > 0              # last one beyond the dock
    assert max(np.diff(xs[:plan.final_start + 1])) <= 10.0
    # speeds: approach surge, then the final surge on the last leg into the dock
    assert [w.surge for w in plan.waypoints[:-1]] == [1.5] * (len(xs) - 1)
    assert plan.waypoints[-1].surge == 0.6 and plan.dock.surge == 0.6
    assert plan.final[0].x == -10.0 and plan.approach[-1] == plan.final[0]
    assert plan.select("plan") == plan.waypoints


@pytest.mark.parametrize("vcy", [0.3, -0.3, 0.7])
def test_offset_compensation_moves_the_final_leg_to_minus_k_vcy(vcy):
    assert offset_compensation(vcy) == -2.0 * vcy
    assert offset_compensation(0.0) == 0.0 and math.copysign(1, offset_compensation(0.0)) > 0
    plan = plan_docking(PlanParams(), (0.0, vcy, 0.0))
    assert math.isclose(plan.dock.y, -2.0 * vcy)
    assert all(math.isclose(w.y, -2.0 * vcy) for w in plan.final)
    assert all(w.y == 0.0 for w in plan.approach[:-1])             # glide path on the axis
    plan = plan_docking(PlanParams(offset_gain=3.0), (0.0, vcy, 0.0))
    assert math.isclose(plan.dock.y, -3.0 * vcy)


def test_final_leg_follows_the_cone_heading():
    cone = Cone(0.2)
    assert isinstance(cone, ConeProvider)
    plan = plan_docking(PlanParams(), (0.0, 0.3, 0.0), cone)
    a, b = plan.final[0], plan.final[-1]
    assert math.isclose(math.atan2(b.y - a.y, b.x - a.x), 0.2)
    # the leg passes through the (offset) dock point, final_leg before it
    assert math.isclose(math.hypot(a.x - plan.dock.x, a.y - plan.dock.y), 10.0)
    heading_to_dock = math.atan2(plan.dock.y - a.y, plan.dock.x - a.x)
    assert math.isclose(heading_to_dock, 0.2)
    assert plan.cone_heading == 0.2
    # a tube without an axis leaves the leg on +x
    assert plan_docking(PlanParams(), cone=Cone(None)).final[0].y == 0.0
    with pytest.raises(ValueError):
        plan_docking(PlanParams(), cone=Cone(math.pi / 2))


@pytest.mark.parametrize("bad", [dict(spacing=0.0), dict(final_surge=0.0),
                                 dict(slow_down=20.0), dict(approach_length=5.0),
                                 dict(offset_gain=-1.0), dict(surge=float("nan")),
                                 dict(depth=True)])
def test_plan_params_reject_bad_values(bad):
    with pytest.raises(ValueError):
        PlanParams(**bad)


def test_waypoints_from_lists_and_plan_checks():
    wps = as_waypoints([[1, 2], [1, 2, 3], [1, 2, 3, 0.5]])
    assert wps[2] == Waypoint(1.0, 2.0, 3.0, 0.5)
    for bad in ([1], [1, 2, 3, 4, 5], "ab", [1, float("inf")], [1, 2, 3, -1.0]):
        with pytest.raises(ValueError):
            Waypoint.from_any(bad)
    with pytest.raises(ValueError):
        MotionPlan(waypoints=(Waypoint(0, 0),), final_start=0, dock=Waypoint(0, 0))
    with pytest.raises(ValueError):
        plan_docking(PlanParams(), (0.0, 0.3))
    with pytest.raises(ValueError):
        plan_docking().select("glide")
