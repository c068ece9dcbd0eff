"""Simulation core: determinism, step independence, the two vehicles together, bad input."""

import numpy as np
import pytest

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.control.rov_control import ROVController, ROVMotion
from hybridverify.sim.closed_loop import autopilot_controller, simulate
from hybridverify.sim.compiled import run_autopilot
from hybridverify.sim.plant import Current, Plant, initial_state

AP = LAUVAutopilot()
REFS = References(psi=1.0, depth=8.0, surge=1.2)


def run(plant=Plant(), rov=ROVController(), current=None, duration=20.0, sample_time=0.05):
    x0 = initial_state([0, 0, 5, 0, 0, 0], [1.5, 0, 0, 0, 0, 0])
    return simulate(plant, autopilot_controller(AP, lambda t, x: REFS), rov, x0, duration,
                    current=current, sample_time=sample_time)


def test_runs_are_deterministic():
    a, b = run(), run()
    assert np.array_equal(a.x, b.x) and np.array_equal(a.inputs, b.inputs)


def test_trace_does_not_depend_on_integration_step():
    coarse = run(Plant(substeps=2))
    fine = run(Plant(substeps=20))
    assert np.max(np.abs(coarse.x[:, :3] - fine.x[:, :3])) < 1e-4


def test_python_loop_and_compiled_run_agree():
    loop = run(duration=10.0)
    x0 = np.zeros(12)
    x0[2] = 5.0
    x0[6] = 1.5
    comp = run_autopilot(AP, x0, REFS, 10.0)
    assert np.max(np.abs(loop.x[:, :12] - comp.x)) < 1e-9


def test_rov_moves_at_constant_surge_and_holds_track_in_cross_current():
    motion = ROVMotion(mode="surge", surge=0.3)
    tr = run(rov=ROVController(motion=motion), current=Current((0.0, 0.3, 0.0)), duration=60.0)
    speed = np.gradient(tr.eta_rov[:, 0], tr.t)
    assert abs(np.mean(speed[-200:]) - 0.3) < 0.01
    assert np.max(np.abs(tr.eta_rov[-200:, 1])) < 0.1


def test_rov_dynamic_positioning_holds_pose():
    tr = run(current=Current((0.2, 0.1, 0.0)), duration=60.0)
    assert np.linalg.norm(tr.eta_rov[-1, :2]) < 0.1
    assert abs(tr.eta_rov[-1, 5]) < 0.01


def test_time_varying_current_drifts_the_vehicles():
    tr = run(current=Current(lambda t: (0.0, 0.01 * t, 0.0)), duration=20.0)
    assert np.all(np.isfinite(tr.x))
    const = run(duration=20.0)
    assert np.linalg.norm(tr.x[-1, :2] - const.x[-1, :2]) > 0.1


def test_signals_are_recorded():
    tr = run(duration=2.0)
    assert set(tr.signals) >= {"s_steer", "s_dive", "s_speed", "psi_ref"}
    assert len(tr.signals["s_steer"]) == len(tr.t)


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_non_finite_initial_state_is_rejected(bad):
    x0 = initial_state([0, 0, 5, 0, 0, 0], [1.5, 0, 0, 0, 0, 0])
    x0[3] = bad
    with pytest.raises(ValueError):
        simulate(Plant(), autopilot_controller(AP, lambda t, x: REFS), ROVController(), x0, 1.0)
    with pytest.raises(ValueError):
        initial_state([0, 0, bad, 0, 0, 0], np.zeros(6))


def test_wrong_shapes_and_bad_currents_are_rejected():
    with pytest.raises(ValueError):
        simulate(Plant(), autopilot_controller(AP, lambda t, x: REFS), ROVController(),
                 np.zeros(12), 1.0)
    with pytest.raises(ValueError):
        Current((0.1, np.nan, 0.0))
    with pytest.raises(ValueError):
        run(current=Current(lambda t: (np.nan, 0.0, 0.0)), duration=1.0)
