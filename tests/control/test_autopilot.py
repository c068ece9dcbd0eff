"""Closed loop on the full 6-DOF model: heading, depth and surge steps (sections 5.9-5.10)."""

import numpy as np
import pytest

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.sim.compiled import run_autopilot

AP = LAUVAutopilot()


def run(refs, duration=60.0, depth0=5.0, surge0=1.5):
    x0 = np.zeros(12)
    x0[2] = depth0
    x0[6] = surge0
    return run_autopilot(AP, x0, refs, duration)


def settled(t, y, target, band, after_fraction=0.0):
    """First time after which |y - target| <= band for the rest of the run (or None)."""
    outside = np.nonzero(np.abs(y - target) > band)[0]
    if len(outside) == 0:
        return t[0]
    if outside[-1] == len(t) - 1:
        return None
    return t[outside[-1] + 1]


def test_heading_step_90_degrees_settles_within_fin_limits():
    r = run(References(psi=np.pi / 2, depth=5.0, surge=1.5))
    t_settle = settled(r.t, r.x[:, 5], np.pi / 2, np.deg2rad(1.0))
    assert t_settle is not None and t_settle < 15.0
    assert np.max(np.abs(r.inputs[:, 1])) <= AP.vehicle.fin_limit + 1e-12
    assert np.max(r.x[:, 5]) - np.pi / 2 < np.deg2rad(5.0)   # little overshoot
    assert abs(r.x[-1, 2] - 5.0) < 0.2                        # depth held while turning


def test_depth_step_5_metres_settles_within_fin_limits():
    r = run(References(psi=0.0, depth=10.0, surge=1.5), depth0=5.0)
    t_settle = settled(r.t, r.x[:, 2], 10.0, 0.1)
    assert t_settle is not None and t_settle < 30.0
    assert np.max(np.abs(r.inputs[:, 2])) <= AP.vehicle.fin_limit + 1e-12
    assert np.max(r.x[:, 2]) < 10.3


def test_surge_step_from_cruise_to_latching_speed_settles():
    r = run(References(psi=0.0, depth=5.0, surge=0.6))
    t_settle = settled(r.t, r.x[:, 6], 0.6, 0.01)
    assert t_settle is not None and t_settle < 20.0
    assert np.max(np.abs(r.inputs[:, 0])) <= AP.vehicle.thrust_limit + 1e-12
    assert abs(r.x[-1, 2] - 5.0) < 0.3       # depth still held at the lower fin authority
    assert abs(r.x[-1, 5]) < np.deg2rad(1.0)


def test_heading_error_wraps_at_180_degrees():
    """Asked for psi = -179 deg from psi = +179 deg, it turns 2 degrees, not 358."""
    x0 = np.zeros(12)
    x0[5] = np.deg2rad(179.0)
    x0[6] = 1.5
    r = run_autopilot(AP, x0, References(psi=np.deg2rad(-179.0), depth=0.0, surge=1.5), 10.0)
    unwrapped = np.unwrap(r.x[:, 5])
    assert np.max(np.abs(unwrapped - unwrapped[0])) < np.deg2rad(10.0)
