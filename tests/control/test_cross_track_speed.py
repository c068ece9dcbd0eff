"""The per-sample shortcuts of the maneuver layer give the numbers of the general code."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hybridverify.control.cross_track import yaw_model
from hybridverify.control.los import along_track_distance
from hybridverify.control.maneuver import velocity_command
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.linear import steering_subsystem


@pytest.mark.parametrize("surge", [0.0, 0.3, 0.61, 1.0, 1.5, 2.2, -0.4])
def test_yaw_model_is_the_yaw_row_of_the_steering_subsystem(surge):
    lauv = LAUV()
    sub = steering_subsystem(lauv, surge)
    m = yaw_model(lauv, surge)
    assert (m.a1, m.a2, m.b) == (float(sub.A[1, 1]), float(sub.A[1, 0]), float(sub.B[1, 0]))


def test_along_track_distance_is_the_projection():
    rng = np.random.default_rng(0)
    for _ in range(100):
        p, a, b = rng.uniform(-30, 30, (3, 2))
        track = b - a
        expected = float((b - p) @ track / np.hypot(*track))
        assert along_track_distance(p, a, b) == pytest.approx(expected, abs=1e-12)
    assert along_track_distance([0, 0], [1, 1], [1, 1]) == pytest.approx(math.sqrt(2))


def test_velocity_command_flies_along_the_direction_relative_to_the_rov():
    rng = np.random.default_rng(1)
    for _ in range(100):
        g = rng.uniform(-1, 1, 2)
        w = rng.uniform(-0.5, 0.5, 2)
        psi, surge = velocity_command(g, 1.0, w, compensate_drift=True, max_surge=5.0)
        v = surge * np.array([math.cos(psi), math.sin(psi)]) + w    # relative to the ROV
        assert np.hypot(*v) == pytest.approx(1.0, abs=1e-12)
        assert v @ g / np.hypot(*g) == pytest.approx(1.0, abs=1e-12)
        psi, surge = velocity_command(g, 1.0, w, compensate_drift=False, max_surge=5.0)
        d = np.array([math.cos(psi), math.sin(psi)])
        assert psi == pytest.approx(math.atan2(g[1], g[0]))
        assert surge == pytest.approx(max(0.0, 1.0 - float(w @ d)), abs=1e-12)
