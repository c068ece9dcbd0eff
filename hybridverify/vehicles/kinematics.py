"""Kinematics: the Euler-angle transformations (2.1)-(2.5) and the ROV body frame (5.45)-(5.47).

Conventions (SNAME, thesis section 2.1.1): eta = [x, y, z, phi, theta, psi] earth-fixed (NED,
z positive down), nu = [u, v, w, p, q, r] body-fixed.  Angles in radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.scalar import Rows, Scalar


def rotation_rows(phi: Scalar, theta: Scalar, psi: Scalar) -> Rows:
    """Linear-velocity transformation J1(eta2) (2.2), body to earth, as rows of scalars."""
    cphi, sphi = S.cos(phi), S.sin(phi)
    cth, sth = S.cos(theta), S.sin(theta)
    cpsi, spsi = S.cos(psi), S.sin(psi)
    return [
        [cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth],
        [spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi],
        [-sth, cth * sphi, cth * cphi],
    ]


def euler_rate_rows(phi: Scalar, theta: Scalar) -> Rows:
    """Angular-velocity transformation J2(eta2) (2.4); singular at theta = +/-90 degrees."""
    cphi, sphi = S.cos(phi), S.sin(phi)
    cth, tth = S.cos(theta), S.tan(theta)
    return [
        [1.0, sphi * tth, cphi * tth],
        [0.0, cphi, -sphi],
        [0.0, sphi / cth, cphi / cth],
    ]


def eta_rate(eta: Sequence[Scalar], nu: Sequence[Scalar],
             current: Sequence[Scalar]) -> list[Scalar]:
    """eta' = J(eta) [nu_r + nu_c; omega] of (2.5) with the body-frame current nu_c = J1^T V_c
    (2.16): ``nu`` holds the velocities relative to the water, ``current`` the earth-fixed
    current V_c (scalars: floats or CasADi symbols; one definition for every vehicle)."""
    phi, theta, psi = eta[3], eta[4], eta[5]
    R = rotation_rows(phi, theta, psi)
    T = euler_rate_rows(phi, theta)
    nu_c = [S.dot([R[0][i], R[1][i], R[2][i]], current) for i in range(3)]
    vel = [nu[i] + nu_c[i] for i in range(3)]
    return S.matvec(R, vel) + S.matvec(T, list(nu[3:]))


def J1(eta2: Sequence[float]) -> np.ndarray:
    """J1(eta2) (2.2): the rotation matrix from body to earth (orthonormal, det 1)."""
    phi, theta, psi = (float(a) for a in eta2)
    return S.as_numeric(rotation_rows(phi, theta, psi))


def J2(eta2: Sequence[float]) -> np.ndarray:
    """J2(eta2) (2.4): body angular rates to Euler-angle rates."""
    phi, theta, _ = (float(a) for a in eta2)
    return S.as_numeric(euler_rate_rows(phi, theta))


def J(eta: Sequence[float]) -> np.ndarray:
    """The 6x6 block-diagonal J(eta) = diag(J1, J2) of (2.5)."""
    eta = np.asarray(eta, dtype=float)
    out = np.zeros((6, 6))
    out[:3, :3] = J1(eta[3:6])
    out[3:, 3:] = J2(eta[3:6])
    return out


def wrap_angle(angle: float) -> float:
    """Smallest signed angle in [-pi, pi)."""
    return (float(angle) + math.pi) % (2.0 * math.pi) - math.pi


def euler_from_rotation(R: np.ndarray) -> np.ndarray:
    """Euler angles [phi, theta, psi] of a rotation matrix, as printed after (5.47)."""
    theta = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    ct = math.cos(theta)
    psi = math.atan2(R[1, 0] / ct, R[0, 0] / ct)
    phi = math.atan2(R[2, 1] / ct, R[2, 2] / ct)
    return np.array([phi, theta, psi])


def to_rov_frame(eta_auv: Sequence[float], eta_rov: Sequence[float]) -> np.ndarray:
    """The AUV pose in the ROV body frame (5.46)-(5.47).

    Position: J1(eta2_rov)^T (eta1_auv - eta1_rov).  Attitude: the Euler angles of
    J1(eta2_rov)^T J1(eta2_auv).
    """
    eta_auv = np.asarray(eta_auv, dtype=float)
    eta_rov = np.asarray(eta_rov, dtype=float)
    R_rov = J1(eta_rov[3:6])
    pos = R_rov.T @ (eta_auv[:3] - eta_rov[:3])
    att = euler_from_rotation(R_rov.T @ J1(eta_auv[3:6]))
    return np.concatenate([pos, att])


def from_rov_frame(eta_rel: Sequence[float], eta_rov: Sequence[float]) -> np.ndarray:
    """Inverse of :func:`to_rov_frame` (5.45): earth-fixed pose from the ROV-frame pose."""
    eta_rel = np.asarray(eta_rel, dtype=float)
    eta_rov = np.asarray(eta_rov, dtype=float)
    R_rov = J1(eta_rov[3:6])
    pos = R_rov @ eta_rel[:3] + eta_rov[:3]
    att = euler_from_rotation(R_rov @ J1(eta_rel[3:6]))
    return np.concatenate([pos, att])


def validate_vector(name: str, value: Sequence[float], size: int) -> np.ndarray:
    """A finite float vector of the given size, or a clear ValueError."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise ValueError(f"{name} must have shape ({size},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()}")
    return arr
