"""The ROV model (4.14)-(4.22) with the ROV-IES parameters of section 6.1.2, and its thrusters.

    M nu_r' + C(nu_r) nu_r + D nu_r + g(eta2) = B u,   eta' = J(eta2)(nu_r + nu_c)   (4.14)-(4.15)

C is built from M (6.7) by the same Kirchhoff form as the LAUV's, so it does no work; D (6.9)
is linear and dissipative; g (6.10) restores roll and pitch.  Inputs are the five thruster
forces [F1h, F2h, F3h, F4h, F5v] (4.22) through the allocation matrix (6.11).

Thrust limits are not given in the thesis.  We choose 40 N per horizontal thruster, which caps
the steady surge at 4 * 0.7071 * 40 / 72 = 1.57 m/s (the ROV's 1.5 m/s, table 4.2), and 100 N
for the vertical thruster (1 m/s heave against Z = 95 N s/m).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import casadi as ca
import numpy as np

from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.kinematics import eta_rate, validate_vector
from hybridverify.vehicles.lauv import kirchhoff_coriolis_rows
from hybridverify.vehicles.scalar import Rows, Scalar

# Horizontal wrench rows of (6.11): [X, Y, N] from [F1h, F2h, F3h, F4h].
_ALLOCATION = np.array([
    [0.7071, 0.7071, -0.7071, -0.7071, 0.0],
    [0.7071, -0.7071, 0.7071, -0.7071, 0.0],
    [0.0, 0.0, 0.0, 0.0, 1.0],
    [0.0, 0.0, 0.0, 0.0, 0.0],
    [0.085, 0.085, -0.085, -0.085, 0.13],
    [0.4709, -0.4709, -0.4709, 0.4709, 0.0],
])


@dataclass(frozen=True)
class ROV:
    """ROV Luso, approximated with the ROV-IES parameters (section 6.1.2)."""

    mass: float = 102.0
    inertia_diag: tuple[float, ...] = (131.0, 132.0, 192.0, 107.2, 109.2, 105.3)
    damping_diag: tuple[float, ...] = (72.0, 77.0, 95.0, 40.0, 30.0, 30.0)
    zB_W: float = 100.164
    horizontal_thrust_limit: float = 40.0
    vertical_thrust_limit: float = 100.0
    max_speed: float = 1.5
    size: tuple[float, float, float] = (2.1, 1.6, 1.7)  # length, width, height (m)

    def __post_init__(self) -> None:
        if len(self.inertia_diag) != 6 or len(self.damping_diag) != 6:
            raise ValueError("ROV inertia and damping need six entries")
        if min(self.inertia_diag) <= 0 or min(self.damping_diag) < 0:
            raise ValueError("ROV inertia must be positive and damping non-negative")

    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M (4.17)/(6.7)."""
        return np.diag(self.inertia_diag)

    @cached_property
    def allocation_matrix(self) -> np.ndarray:
        """B (4.21)/(6.11): body wrench from the five thruster forces."""
        return _ALLOCATION.copy()

    @cached_property
    def _horizontal_pinv(self) -> np.ndarray:
        return np.linalg.pinv(self.allocation_matrix[[0, 1, 5], :4])

    @cached_property
    def thrust_limits(self) -> np.ndarray:
        h, v = self.horizontal_thrust_limit, self.vertical_thrust_limit
        return np.array([h, h, h, h, v])

    def coriolis_rows(self, nu: Sequence[Scalar]) -> Rows:
        """C(nu_r) (4.18)/(6.8), Kirchhoff form from M."""
        return kirchhoff_coriolis_rows(self.mass_matrix, nu)

    def restoring(self, eta2: Sequence[Scalar]) -> list[Scalar]:
        """g(eta2) (4.20)/(6.10)."""
        phi, theta = eta2[0], eta2[1]
        return [0.0, 0.0, 0.0, self.zB_W * S.cos(theta) * S.sin(phi),
                self.zB_W * S.sin(theta), 0.0]

    def rhs(self, eta: Sequence[Scalar], nu: Sequence[Scalar], thrust: Sequence[Scalar],
            current: Sequence[Scalar]) -> tuple[list[Scalar], list[Scalar]]:
        """(eta_dot, nu_dot) of (4.14)-(4.15) on scalars (floats or CasADi symbols)."""
        phi, theta = eta[3], eta[4]
        eta_dot = eta_rate(eta, nu, current)
        tau = S.matvec(self.allocation_matrix, thrust)
        c = S.matvec(self.coriolis_rows(nu), nu)
        g = self.restoring([phi, theta])
        net = [tau[i] - c[i] - self.damping_diag[i] * nu[i] - g[i] for i in range(6)]
        nu_dot = [net[i] / self.inertia_diag[i] for i in range(6)]
        return eta_dot, nu_dot

    @cached_property
    def _derivative_function(self) -> ca.Function:
        x = ca.SX.sym("x", 12)
        f = ca.SX.sym("f", 5)
        vc = ca.SX.sym("vc", 3)
        xs = S.to_list(x)
        ed, nd = self.rhs(xs[:6], xs[6:], S.to_list(f), S.to_list(vc))
        return ca.Function("rov_rhs", [x, f, vc], [ca.vertcat(*ed, *nd)])

    def derivatives(self, eta: Sequence[float], nu: Sequence[float], inputs: Sequence[float],
                    current: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
        """(eta_dot, nu_dot) of (4.14)-(4.15) for numpy inputs; ValueError on bad input."""
        eta = validate_vector("eta", eta, 6)
        nu = validate_vector("nu", nu, 6)
        inputs = validate_vector("inputs", inputs, 5)
        current = validate_vector("current", current, 3)
        out = np.asarray(self._derivative_function(np.concatenate([eta, nu]), inputs, current))
        out = out.ravel()
        return out[:6], out[6:]

    def allocate(self, wrench: Sequence[float]) -> np.ndarray:
        """Thruster forces for a desired [X, Y, Z, N] wrench, with saturation (section 2.1.5.2).

        The horizontal forces are the minimum-norm (pseudo-inverse) solution for [X, Y, N]
        and the vertical thruster takes Z.  Pitch is a by-product, restored by g.  If any
        thruster would exceed its limit, the horizontal forces are scaled down together, which
        keeps the direction of the horizontal wrench.
        """
        X, Y, Z, N = validate_vector("wrench", wrench, 4)
        fh = self._horizontal_pinv @ np.array([X, Y, N])
        peak = np.max(np.abs(fh))
        if peak > self.horizontal_thrust_limit:
            fh = fh * (self.horizontal_thrust_limit / peak)
        fv = min(max(Z, -self.vertical_thrust_limit), self.vertical_thrust_limit)
        return np.concatenate([fh, [fv]])

    def wrench(self, thrust: Sequence[float]) -> np.ndarray:
        """The 6-DOF body wrench B u produced by the five thruster forces."""
        return self.allocation_matrix @ validate_vector("thrust", thrust, 5)

    def steady_surge_force(self, surge: float) -> float:
        """Surge force that holds a steady surge against the linear damping."""
        return self.damping_diag[0] * surge

    def parameters(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
