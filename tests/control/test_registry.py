"""The maneuver registry: names, validated parameters, InputError on bad input."""

import dataclasses

import numpy as np
import pytest

from hybridverify.control import MANEUVERS, PARAMS, make_maneuver
from hybridverify.control.maneuver import Maneuver, ManeuverContext
from hybridverify.errors import InputError

NAMES = ("los", "follow_track", "roundabout", "move_away", "abort_escape", "direct_dock",
         "docked", "tube_policy")


def test_registry_names():
    assert set(MANEUVERS) == set(NAMES) == set(PARAMS)


@pytest.mark.parametrize("name", NAMES)
def test_each_factory_builds_a_fresh_maneuver_with_defaults(name):
    a, b = MANEUVERS[name]({}), MANEUVERS[name](None)
    assert isinstance(a, Maneuver) and a.name == name and a is not b
    assert a.params == b.params
    # every parameter is declared (kind and bounds), none is a bare field
    assert all("kind" in f.metadata for f in dataclasses.fields(PARAMS[name]))


@pytest.mark.parametrize("name", NAMES)
def test_unknown_parameters_are_rejected_with_a_hint(name):
    field = dataclasses.fields(PARAMS[name])[0].name
    with pytest.raises(InputError) as exc:
        MANEUVERS[name]({field + "x": 1.0})
    assert f"did you mean `{field}`" in str(exc.value)
    assert exc.value.location == f"maneuver `{name}`"


@pytest.mark.parametrize("name,params", [
    ("los", {"watch_radius": -1.0}),
    ("los", {"surge": "fast"}),
    ("los", {"surge": True}),
    ("los", {"waypoints": []}),
    ("los", {"waypoints": [[0.0, float("nan")]]}),
    ("follow_track", {"lambda1": 0.0}),
    ("follow_track", {"sideslip": "ground"}),
    ("follow_track", {"capture_angle": 4.0}),
    ("roundabout", {"goal": [1.0]}),
    ("roundabout", {"goal": "first"}),
    ("roundabout", {"safety_radius": 0.0}),
    ("roundabout", {"compensate_drift": "yes"}),
    ("move_away", {"margin": -1.0}),
    ("abort_escape", {"escape_radius": float("inf")}),
    ("direct_dock", {"surge": 0.0}),
    ("direct_dock", {"axis": "tube"}),
    ("docked", {"surge": -0.1}),
])
def test_bad_values_are_input_errors(name, params):
    with pytest.raises(InputError) as exc:
        MANEUVERS[name](params)
    assert next(iter(params)) in str(exc.value)


def test_parameters_must_be_a_table_and_names_must_exist():
    with pytest.raises(InputError):
        make_maneuver("los", [("surge", 1.0)])
    with pytest.raises(InputError) as exc:
        make_maneuver("round_about")
    assert "did you mean `roundabout`" in str(exc.value)


def test_plan_selection_without_a_plan_is_an_input_error_at_run_time():
    m = make_maneuver("los", {"waypoints": "approach"})
    ctx = ManeuverContext.from_vehicles(0.0, np.zeros(6), np.zeros(6), [5, 0, 0, 0, 0, 0],
                                        np.zeros(6))
    with pytest.raises(InputError):
        m.references(ctx)
    with pytest.raises(InputError):
        make_maneuver("roundabout").references(ctx)


def test_values_are_canonicalized():
    m = make_maneuver("los", {"waypoints": [[-10, 0], [-5, 1, 2, 0.7]], "watch_radius": 3})
    assert m.params.watch_radius == 3.0 and isinstance(m.params.watch_radius, float)
    assert m.params.waypoints[1].surge == 0.7
    m = make_maneuver("abort_escape", {"depth": None, "surge_frame": "rov"})
    assert m.params.depth is None and m.params.surge_frame == "rov"
