"""Waypoints and cross-track gains are declared with the schema: one message per bad value."""

from __future__ import annotations

import pytest

from hybridverify.control.cross_track import CrossTrackGains
from hybridverify.control.planning import Waypoint, as_waypoints
from hybridverify.schema import FieldError


@pytest.mark.parametrize("args, message", [
    ((float("nan"), 0.0), "waypoint x must be finite, got nan"),
    ((0.0, "a"), 'waypoint y must be a number, got "a"'),
    ((0.0, 0.0, True), "waypoint z must be a number, got true"),
    ((0.0, 0.0, 0.0, -1.0), "waypoint surge must be >= 0, got -1"),
])
def test_bad_waypoints_name_the_coordinate(args, message):
    with pytest.raises(FieldError) as err:
        Waypoint(*args)
    assert err.value.message == message


def test_waypoints_are_canonical_floats():
    w = Waypoint(1, 2, 3, 0)
    assert (w.x, w.y, w.z, w.surge) == (1.0, 2.0, 3.0, 0.0)
    assert all(isinstance(v, float) for v in (w.x, w.y, w.z, w.surge))
    assert as_waypoints([[1, 2]]) == (Waypoint(1.0, 2.0, 0.0, None),)


@pytest.mark.parametrize("name", ["lambda1", "lambda2", "eta", "phi"])
def test_gains_must_be_positive(name):
    with pytest.raises(FieldError) as err:
        CrossTrackGains(**{name: 0.0})
    assert err.value.message == f"{name} must be positive, got 0" and err.value.key == name
    with pytest.raises(FieldError, match=f"{name} must be finite"):
        CrossTrackGains(**{name: float("inf")})


def test_default_gains_are_unchanged():
    assert CrossTrackGains().to_dict() == {"lambda1": 1.0, "lambda2": 0.25, "eta": 0.3,
                                           "phi": 0.05}
