"""The conformance test's trimmed start and its 5-state residual mode (check/conformance.py).

* The trimmed flight is a steady state of the held loop the test flies (no roll transient at
  t = 0), where a level start (phi = 0) is not.
* On the same traces, the residuals against the 5-state model [x, y, psi, v, r] (the (5.37)-(5.38)
  rows with quadratic damping) are far below those against (5.5)-(5.8) on y and yaw.
* The trim removes the roll transient from the 5-state sway channel and leaves the 4-state
  residuals about as they were.
"""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.check import conformance as cf
from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.reach import load_spec
from hybridverify.vehicles import LAUV


def test_trimmed_flight_is_a_steady_state_and_a_level_start_is_not():
    U = 1.0
    step, _ = cf._functions(U, cf.CONTROL_PERIOD, cf.SUBSTEPS)
    trim = cf.trimmed_state(U)
    assert np.degrees(trim[3]) == pytest.approx(-6.69, abs=0.05)     # roll trim
    assert abs(trim[9]) < 1e-4                                        # roll rate ~ 0
    after = np.asarray(step(trim, 0.0, np.zeros(3))[0]).ravel()
    idx = list(cf.TRIMMED_STATES)
    assert np.abs(after - trim)[idx].max() < 1e-6
    level = np.zeros(12)
    level[6] = U
    after = np.asarray(step(level, 0.0, np.zeros(3))[0]).ravel()
    assert abs(after[9]) > 0.05                   # the level start's roll transient (rad/s)
    # the roll acceleration at t = 0 of the 6-DOF model under the regulation layer
    lauv = LAUV()
    ap = LAUVAutopilot(lauv)
    speed = ap.scheduled_speed(U)
    pdot = {}
    for name, x in (("trim", trim), ("level", level)):
        inputs, _ = ap.inputs(list(x[:6]), list(x[6:]),
                              References(psi=0.0, depth=0.0, surge=U, rudder=0.0), speed=speed)
        xd = np.asarray(lauv._derivative_function(x, np.array([float(q) for q in inputs]),
                                                  np.zeros(3))).ravel()
        pdot[name] = xd[9]
    assert abs(pdot["trim"]) < 1e-6 and abs(pdot["level"]) > 5.0, pdot


@pytest.fixture(scope="module")
def runs():
    spec = load_spec("docking_6dof")
    nominal, surge = cf.SETTINGS[1]
    tube = cf.operating_tube(spec, nominal, surge)
    starts = np.repeat(cf.inside_starts(tube, 3, 5), 2, axis=0)
    devs = np.concatenate([cf.corner_histories(tube.model.bound, 10, 2, 9 + j) for j in range(3)])
    return {k: cf.fly_6dof(tube, starts, devs, initial=k) for k in ("level", "trim")}


def test_five_state_residuals_are_far_below_the_four_state_ones(runs):
    r4, r5 = runs["trim"].residual_max("yaw"), runs["trim"].residual_max("sway")
    assert runs["trim"].active.sum() > 100
    x4, y4, yaw4 = r4
    x5, y5, sway5, yaw5 = r5
    assert yaw5 * 5 < yaw4, (yaw5, yaw4)
    assert y5 * 5 < y4, (y5, y4)
    assert x5 < x4
    assert 0 < sway5 < 0.02


def test_trim_removes_the_roll_transient_from_the_sway_channel(runs):
    level, trim = runs["level"].residual_max("sway"), runs["trim"].residual_max("sway")
    assert trim[2] * 5 < level[2], (trim[2], level[2])
    # the 4-state channels are the sway itself: within 15 % either way
    r4l, r4t = runs["level"].residual_max(), runs["trim"].residual_max()
    assert np.all(np.abs(r4t - r4l) <= 0.15 * r4l), (r4l, r4t)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError):
        cf.fly_6dof(None, np.zeros((1, 4)), np.zeros((1, 1, 2)), initial="upright")
    with pytest.raises(ValueError):
        cf.fly_6dof(None, np.zeros((1, 4)), np.zeros((1, 1, 2)), initial="trim", roll0=0.1)
    for argv in (["docking_6dof", "0"], ["docking_6dof", "--model", "heave"],
                 ["docking_6dof", "--start", "upside"]):
        with pytest.raises(SystemExit) as e:
            cf.main(argv)
        assert e.value.code == 2
    assert cf.main(["no_such_spec", "2"]) == 2
