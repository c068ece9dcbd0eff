"""Decoupled linear subsystems of the LAUV (section 5.9), derived from the 6-DOF parameters.

Each subsystem is the linearization of (4.1)-(4.2) about straight, level flight at surge U0
(all other velocities and angles zero), restricted to its states.  They are built from the
same :class:`LAUV` object as the 6-DOF model, never from a second set of constants, so they
are consistent with it by construction; ``tests/vehicles/test_linear.py`` checks them against
a numerical Jacobian of the 6-DOF model.

Differences from the printed (5.38) and (5.41), and why (derivation from the 6-DOF model):

* the Coriolis terms use (m - X_udot) U0 = 19 U0, not m U0 = 18 U0, and carry the Munk
  moment (Y_vdot - X_udot) U0 v in yaw and its mirror in pitch, which (5.38)/(5.41) omit;
* the lift terms Y_uv U0, Y_ur U0, N_uv U0, N_ur U0 (and the vertical mirror) are included;
* heave has +(m - X_udot) U0 q on the right-hand side (2.6), where (5.41) prints -m U0 q;
* the pitch restoring moment is -z_G W theta (restoring, as (6.5) sits on the left-hand side),
  where (5.41) prints +z_G W theta (destabilizing).

Like section 5.9 (assumption 4), the subsystems neglect roll.  In the 6-DOF model roll couples
into sway through M[1,3] = -m z_G: at 1.5 m/s the full Jacobian's sway row differs from the
steering model by up to 17 % (tests/vehicles/test_linear.py measures it).  That is model
error the sliding mode must absorb; the sliding-condition certificate checks the law on the
6-DOF model, where the coupling is present.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hybridverify.vehicles.lauv import LAUV


@dataclass(frozen=True)
class LinearSubsystem:
    """x' = A x + B u + c for one decoupled subsystem, with its state and input names.

    ``c`` is the constant part of the linearization (the net buoyancy (W - B) in heave,
    kept from (5.39)); zero for the other subsystems.
    """

    name: str
    A: np.ndarray
    B: np.ndarray
    states: tuple[str, ...]
    input: str
    U0: float
    c: np.ndarray | None = None

    @property
    def affine(self) -> np.ndarray:
        return np.zeros(self.A.shape[0]) if self.c is None else self.c

    def pair(self) -> tuple[np.ndarray, np.ndarray]:
        return self.A, self.B


def speed_subsystem(lauv: LAUV, U0: float) -> LinearSubsystem:
    """Speed (5.36): (m - X_udot) u' = (X_u + X_|u|u |u|) u + X_prop, linearized at U0."""
    a = (lauv.X_u + 2.0 * lauv.X_uu * abs(U0)) / lauv.m11
    return LinearSubsystem("speed", np.array([[a]]), np.array([[1.0 / lauv.m11]]),
                           ("u",), "X_prop", float(U0))


def steering_subsystem(lauv: LAUV, U0: float) -> LinearSubsystem:
    """Steering (5.37)-(5.38): x = [v, r, psi], input delta_R, derived from the 6-DOF model."""
    Mv = np.array([[lauv.m22, 0.0], [0.0, lauv.m66]])
    # right-hand side: hydrodynamic damping + lift - linearized Coriolis/centripetal terms
    N = np.array([
        [lauv.Y_v + lauv.Y_uv * U0, lauv.Y_r + lauv.Y_ur * U0 - lauv.m11 * U0],
        [lauv.N_v + lauv.N_uv * U0 - (lauv.m22 - lauv.m11) * U0, lauv.N_r + lauv.N_ur * U0],
    ])
    b = np.array([lauv.Y_uudr * U0 * abs(U0), lauv.N_uudr * U0 * abs(U0)])
    Minv = np.linalg.inv(Mv)
    A = np.zeros((3, 3))
    A[:2, :2] = Minv @ N
    A[2, 1] = 1.0
    B = np.zeros((3, 1))
    B[:2, 0] = Minv @ b
    return LinearSubsystem("steering", A, B, ("v", "r", "psi"), "delta_R", float(U0))


def diving_subsystem(lauv: LAUV, U0: float) -> LinearSubsystem:
    """Diving (5.39)-(5.41): x = [w, q, theta, z], input delta_S, derived from the 6-DOF model.

    The net buoyancy of (5.39) is kept as the constant term c (the linearized (5.40) drops it);
    the sliding-mode law cancels it, so the 1 N of positive buoyancy leaves no depth offset.
    """
    Mw = np.array([[lauv.m33, 0.0], [0.0, lauv.m55]])
    N = np.array([
        [lauv.Z_w + lauv.Z_uw * U0, lauv.Z_q + lauv.Z_uq * U0 + lauv.m11 * U0],
        [lauv.M_w + lauv.M_uw * U0 + (lauv.m33 - lauv.m11) * U0, lauv.M_q + lauv.M_uq * U0],
    ])
    restoring = np.array([0.0, -lauv.zG_W])  # on theta
    b = np.array([lauv.Z_uuds * U0 * abs(U0), lauv.M_uuds * U0 * abs(U0)])
    Minv = np.linalg.inv(Mw)
    A = np.zeros((4, 4))
    A[:2, :2] = Minv @ N
    A[:2, 2] = Minv @ restoring
    A[2, 1] = 1.0                # theta' = q
    A[3, 0] = 1.0                # z' = w - U0 theta
    A[3, 2] = -U0
    B = np.zeros((4, 1))
    B[:2, 0] = Minv @ b
    c = np.zeros(4)
    c[:2] = Minv @ np.array([lauv.W_minus_B, 0.0])   # (W - B) cos(theta) of (5.39) at trim
    return LinearSubsystem("diving", A, B, ("w", "q", "theta", "z"), "delta_S", float(U0), c)


def steering_rate_model(lauv: LAUV, U: float) -> tuple[float, float, float]:
    """Coefficients (a, c, b) of the yaw-rate model r' = a r + c |r| r + b delta (5.8).

    a = (N_r + N_ur U)/(I_z - N_rdot), c = N_|r|r/(I_z - N_rdot), b = N_delta U|U|/(I_z - N_rdot):
    the yaw row of the 6-DOF model with sway neglected (section 5.4.2).
    """
    a = (lauv.N_r + lauv.N_ur * U) / lauv.m66
    c = lauv.N_rr / lauv.m66
    b = lauv.N_uudr * U * abs(U) / lauv.m66
    return float(a), float(c), float(b)
