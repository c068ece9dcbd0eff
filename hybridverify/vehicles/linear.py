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


@dataclass(frozen=True)
class SwayYawRows:
    """The sway and yaw rows of the steering subsystem (5.37)-(5.38) at surge U0, with the
    quadratic damping of the same 6-DOF rows kept:

        v' = A[0,0] v + A[0,1] r + B[0] delta + Q[0,0] |v| v + Q[0,1] |r| r
        r' = A[1,0] v + A[1,1] r + B[1] delta + Q[1,0] |v| v + Q[1,1] |r| r

    A, B are :func:`steering_subsystem`'s (so they share its derivation and its differences
    from the printed (5.38)); Q = [[Y_|v|v, Y_|r|r]/m22, [N_|v|v, N_|r|r]/m66].  With v = 0
    the yaw row is (5.8) (A[1,1] = a, Q[1,1] = c, B[1] = b of :func:`steering_rate_model`).
    These rows are the sway and yaw of the 5-state reach model [x, y, psi, v, r]
    (docs/reach.md, "Model mismatch"); the quadratic terms are kept because without them the
    6-DOF residual of the yaw row is ten times larger.
    """

    A: np.ndarray      # (2, 2) on (v, r)
    B: np.ndarray      # (2,) on delta_R
    Q: np.ndarray      # (2, 2) on (|v| v, |r| r)
    U0: float

    def rates(self, v, r, delta) -> tuple[np.ndarray, np.ndarray]:
        """(v', r') of the rows, elementwise over numpy arrays."""
        v, r, delta = (np.asarray(q, dtype=float) for q in (v, r, delta))
        qv, qr = np.abs(v) * v, np.abs(r) * r
        vd = self.A[0, 0] * v + self.A[0, 1] * r + self.B[0] * delta + self.Q[0, 0] * qv \
            + self.Q[0, 1] * qr
        rd = self.A[1, 0] * v + self.A[1, 1] * r + self.B[1] * delta + self.Q[1, 0] * qv \
            + self.Q[1, 1] * qr
        return vd, rd


def sway_yaw_rows(lauv: LAUV, U0: float) -> SwayYawRows:
    """The sway and yaw rows (5.37)-(5.38) with their quadratic damping (:class:`SwayYawRows`)."""
    s = steering_subsystem(lauv, U0)
    Q = np.array([[lauv.Y_vv / lauv.m22, lauv.Y_rr / lauv.m22],
                  [lauv.N_vv / lauv.m66, lauv.N_rr / lauv.m66]])
    return SwayYawRows(s.A[:2, :2].copy(), s.B[:2, 0].copy(), Q, float(U0))


def pivot_length(lauv: LAUV) -> float:
    """The pivot-point length l = -b_v/b_r of (5.38): the ratio of the rudder's sway and yaw
    accelerations, (Y_delta/m22)/(-N_delta/m66), the same at every speed (both fin forces scale
    with u|u|).  The lateral velocity v + l r of the point l ahead of the origin is free of the
    rudder, so y_p = y + l sin psi has relative degree 3 in delta (docs/reach.md, "Left to do")."""
    return float(-(lauv.Y_uudr / lauv.m22) / (lauv.N_uudr / lauv.m66))


def lateral_zeros(lauv: LAUV, U0: float) -> dict[str, np.ndarray]:
    """The zeros of the transfer functions delta_R -> y and delta_R -> y_p = y + l psi of the
    steering subsystem (5.37)-(5.38) extended by y' = U0 psi + v (linearised about straight
    flight): y has one right-half-plane zero (the stern rudder first pushes the stern out),
    y_p one stable zero (its internal state v + l r is stable)."""
    import scipy.linalg   # here, not at the top: the certificate checker imports this module
    #                       and loads no solver (tests/certificates/test_checker_isolation.py)
    s = steering_subsystem(lauv, U0)
    A = np.zeros((4, 4))
    A[:3, :3] = s.A
    A[3, 0], A[3, 2] = 1.0, float(U0)            # y' = v + U0 psi
    B = np.concatenate([s.B[:, 0], [0.0]])
    l = pivot_length(lauv)
    out = {}
    for name, C in (("y", np.array([0.0, 0.0, 0.0, 1.0])), ("y_p", np.array([0.0, 0.0, l, 1.0]))):
        # the invariant zeros: finite generalised eigenvalues of the Rosenbrock pencil
        # [[A, B], [C, 0]] - s [[I, 0], [0, 0]] (the roots of the numerator C adj(sI - A) B)
        M = np.block([[A, B[:, None]], [C[None], np.zeros((1, 1))]])
        N = np.zeros((5, 5))
        N[:4, :4] = np.eye(4)
        w = scipy.linalg.eigvals(M, N)
        out[name] = np.sort_complex(w[np.isfinite(w)])
    return out
