"""The ROV model (4.14)-(4.22) and its thruster allocation."""

import numpy as np
import pytest

from hybridverify.vehicles import ROV


def test_allocation_reproduces_a_feasible_wrench():
    rov = ROV()
    rng = np.random.default_rng(0)
    for _ in range(50):
        wrench = rng.uniform([-60, -60, -50, -20], [60, 60, 50, 20])
        f = rov.allocate(wrench)
        if np.max(np.abs(f[:4])) < rov.horizontal_thrust_limit - 1e-9:
            tau = rov.wrench(f)
            assert np.allclose(tau[[0, 1, 2, 5]], wrench, atol=1e-9)


def test_allocation_saturates_and_keeps_direction():
    rov = ROV()
    wrench = np.array([1000.0, 300.0, 0.0, 50.0])
    f = rov.allocate(wrench)
    assert np.max(np.abs(f[:4])) == pytest.approx(rov.horizontal_thrust_limit)
    tau = rov.wrench(f)[[0, 1, 5]]
    cos = tau @ wrench[[0, 1, 3]] / np.linalg.norm(tau) / np.linalg.norm(wrench[[0, 1, 3]])
    assert cos == pytest.approx(1.0, abs=1e-9)


def test_rov_coriolis_does_no_work_and_max_speed():
    rov = ROV()
    nu = np.array([0.5, -0.2, 0.1, 0.3, -0.1, 0.2])
    C = np.array(rov.coriolis_rows(list(nu)), float)
    assert abs(nu @ C @ nu) < 1e-12
    top = 4 * 0.7071 * rov.horizontal_thrust_limit / rov.damping_diag[0]
    assert rov.max_speed <= top < 1.1 * rov.max_speed


def test_rov_bad_input():
    with pytest.raises(ValueError):
        ROV().derivatives(np.zeros(6), np.zeros(6), np.zeros(4))
