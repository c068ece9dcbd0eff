"""Kinematics (2.1)-(2.5) and the ROV-frame transform (5.45)-(5.47)."""

import numpy as np
import pytest

from hybridverify.vehicles import J, J1, J2, from_rov_frame, to_rov_frame, wrap_angle


def test_J1_is_orthonormal_with_unit_determinant():
    rng = np.random.default_rng(0)
    for _ in range(100):
        att = rng.uniform([-np.pi, -1.4, -np.pi], [np.pi, 1.4, np.pi])
        R = J1(att)
        assert np.allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)


def test_J2_maps_yaw_rate_to_psi_dot_when_level():
    assert np.allclose(J2([0.0, 0.0, 1.0]) @ [0, 0, 0.3], [0, 0, 0.3])
    assert J(np.zeros(6)).shape == (6, 6)


def test_rov_frame_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(100):
        auv = np.concatenate([rng.normal(size=3) * 20, rng.uniform([-3, -1.3, -3], [3, 1.3, 3])])
        rov = np.concatenate([rng.normal(size=3) * 20, rng.uniform([-0.3, -0.3, -3], [0.3, 0.3, 3])])
        back = from_rov_frame(to_rov_frame(auv, rov), rov)
        assert np.allclose(back[:3], auv[:3])
        assert np.allclose(J1(back[3:]), J1(auv[3:]), atol=1e-9)


def test_rov_frame_of_auv_behind_rov():
    rov = np.array([10.0, 5.0, 0.0, 0.0, 0.0, np.pi / 2])
    auv = np.array([10.0, 2.0, 0.0, 0.0, 0.0, np.pi / 2])
    rel = to_rov_frame(auv, rov)
    assert np.allclose(rel[:3], [-3.0, 0.0, 0.0])
    assert rel[5] == pytest.approx(0.0)


def test_wrap_angle():
    assert wrap_angle(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    assert -np.pi <= wrap_angle(np.pi) < np.pi
