"""The LAUV 6-DOF nonlinear model (4.1)-(4.13) with the parameters of section 6.1.1.

    M nu_r' + C(nu_r) nu_r + D(nu_r) nu_r + L(nu_r) nu_r + g(eta2) = B(u) tau_in      (4.1)
    eta' = J(eta2) (nu_r + nu_c)                                                      (4.2)

The state ``nu`` is the velocity relative to the water, nu_r (as in the thesis, section 6.1.1).
The ocean current is earth-fixed, V_c = [ucx, vcy, wcz]; in the body frame it is
nu_c = [J1(eta2)^T V_c, 0, 0, 0] (2.14)-(2.18).

Sign choices settled by physics (the printed matrices are garbled; see the model sheet):

* Hydrodynamic derivatives are stored with the SNAME right-hand-side sign (force = Y_v v).
  The linear and quadratic damping of (6.3) are printed as ``D = -[...] - [...]`` with these
  derivatives, so D's diagonal is positive (dissipative); the off-diagonal cross terms keep the
  printed pattern (Y_r = +11.5, N_v = -3.1, Z_q = -11.5, M_w = +3.1), which is the one that
  reproduces the printed sliding-mode gains and is mirror-symmetric between the horizontal and
  vertical planes (Z_w = Y_v, Z_q = -Y_r, M_w = -N_v, M_q = N_r).
* The lift matrix (6.4) is printed without the leading minus sign of (6.3).  Read literally
  (+L nu on the left-hand side) it would make Y_uv = +20.6: lift that *feeds* sideslip, which
  makes the straight-line motion unstable.  We read its entries as derivatives, like (6.3):
  Y_uv = -20.6 (lift opposes sideslip), N_uv = +8.96 (fin weathercock moment), N_ur = -1.536
  (lift damps yaw), and their mirror images in the vertical plane.  ``tests/vehicles`` checks
  that this choice is straight-line stable and that the literal reading is not.
* C(nu) is built from M by the Kirchhoff form, C = [[0, -S(M11 v1 + M12 v2)],
  [-S(M11 v1 + M12 v2), -S(M21 v1 + M22 v2)]], which is skew-symmetric (does no work) and
  matches the legible entries of (6.2): C[0,4] = 34 w, C[0,5] = -34 v, C[1,5] = 19 u.
* For a constant irrotational current, the rigid-body terms written in nu equal those written
  in nu_r (Fossen 2011, Property 8.1), so (4.1) holds with C(nu_r).  For a time-varying
  current we keep the same equation: the vehicle is (to 1 N in 177 N) neutrally buoyant, so
  the Froude-Krylov force of an accelerating uniform current cancels the rigid-body inertia of
  the current, leaving the relative dynamics unchanged.
* Fin forces scale with u|u| (the thesis prints u^2): identical for u >= 0, and physically
  right (lift reverses with the flow) if the vehicle is ever pushed backwards.
* Positive rudder delta_R gives Y > 0 and N < 0 (fins at the tail): the vehicle turns to port
  (r < 0).  Positive stern plane delta_S gives Z < 0 and M < 0: nose down.
* g(eta2) (4.11) with W - B = -1 N (1 N positively buoyant) and z_G W = 2.646 N m is the
  gradient of the potential V = -(W - B) z + z_G W (1 - cos(theta) cos(phi)).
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
from hybridverify.vehicles.scalar import Rows, Scalar

# Names of the hydrodynamic derivatives that a robustness study may perturb.
HYDRODYNAMIC_DERIVATIVES = (
    "X_u", "Y_v", "Y_r", "Z_w", "Z_q", "K_p", "M_w", "M_q", "N_v", "N_r",
    "X_uu", "Y_vv", "Y_rr", "Z_ww", "Z_qq", "K_pp", "M_ww", "M_qq", "N_vv", "N_rr",
    "Y_uv", "Y_ur", "Z_uw", "Z_uq", "M_uw", "M_uq", "N_uv", "N_ur",
    "Y_uudr", "N_uudr", "Z_uuds", "M_uuds",
)


def skew_rows(a: Sequence[Scalar]) -> Rows:
    """S(a), the cross-product matrix: S(a) b = a x b."""
    return [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]


def kirchhoff_coriolis_rows(M: np.ndarray, nu: Sequence[Scalar]) -> Rows:
    """C(nu) from a symmetric inertia matrix M (Fossen's Kirchhoff form); skew-symmetric."""
    v1, v2 = list(nu[:3]), list(nu[3:])
    a = [S.dot(M[i, :3], v1) + S.dot(M[i, 3:], v2) for i in range(3)]
    b = [S.dot(M[i, :3], v1) + S.dot(M[i, 3:], v2) for i in range(3, 6)]
    Sa, Sb = skew_rows(a), skew_rows(b)
    rows: Rows = []
    for i in range(3):
        rows.append([0.0, 0.0, 0.0] + [-x for x in Sa[i]])
    for i in range(3):
        rows.append([-x for x in Sa[i]] + [-x for x in Sb[i]])
    return rows


@dataclass(frozen=True)
class LAUV:
    """The LAUV (1 m torpedo) parameters of section 6.1.1, SNAME right-hand-side signs.

    Inertia: M of (6.1), with m = 18 kg and m z_G = 0.27 kg m.
    """

    mass: float = 18.0
    m11: float = 19.0          # m - X_udot
    m22: float = 34.0          # m - Y_vdot
    m33: float = 34.0          # m - Z_wdot
    m44: float = 0.04          # I_x - K_pdot
    m55: float = 2.1           # I_y - M_qdot
    m66: float = 2.1           # I_z - N_rdot
    m_zG: float = 0.27         # m z_G
    # linear damping (6.3)
    X_u: float = -2.4
    Y_v: float = -23.0
    Y_r: float = 11.5
    Z_w: float = -23.0
    Z_q: float = -11.5
    K_p: float = -0.3
    M_w: float = 3.1
    M_q: float = -9.7
    N_v: float = -3.1
    N_r: float = -9.7
    # quadratic damping (6.3): force = X_uu |u| u, ...
    X_uu: float = -2.4
    Y_vv: float = -80.0
    Y_rr: float = 0.3
    Z_ww: float = -80.0
    Z_qq: float = -0.3
    K_pp: float = -6e-4
    M_ww: float = 1.5
    M_qq: float = -9.1
    N_vv: float = -1.5
    N_rr: float = -9.1
    # lift (6.4): force = Y_uv u v, ...
    Y_uv: float = -20.6
    Y_ur: float = 2.84
    Z_uw: float = -20.6
    Z_uq: float = -2.84
    M_uw: float = -8.96
    M_uq: float = -1.536
    N_uv: float = 8.96
    N_ur: float = -1.536
    # restoring (6.5)
    W_minus_B: float = -1.0     # N; negative: positively buoyant
    zG_W: float = 2.646         # N m
    # control (6.6): force = Y_uudr u|u| delta_R, ...
    Y_uudr: float = 9.6
    N_uudr: float = -3.84
    Z_uuds: float = -9.6
    M_uuds: float = -3.84
    K_prop: float = -0.0639     # roll torque per newton of propeller thrust
    # actuator limits and envelope (sections 5.14.1, 6.3.3, figure 6.3; table 4.1)
    fin_limit: float = float(np.deg2rad(20.0))
    thrust_limit: float = 20.0
    max_speed: float = 2.0
    nominal_speed: float = 1.5
    length: float = 1.0

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if not np.isfinite(value):
                raise ValueError(f"LAUV parameter {f.name} must be finite, got {value}")
        if not np.all(np.linalg.eigvalsh(self.mass_matrix) > 0):
            raise ValueError("LAUV mass matrix must be symmetric positive definite")

    # -- matrices -------------------------------------------------------------------------
    @cached_property
    def mass_matrix(self) -> np.ndarray:
        """M (4.6)/(6.1): rigid body plus added mass, symmetric positive definite."""
        M = np.diag([self.m11, self.m22, self.m33, self.m44, self.m55, self.m66])
        M[0, 4] = M[4, 0] = self.m_zG
        M[1, 3] = M[3, 1] = -self.m_zG
        return M

    @cached_property
    def mass_matrix_inverse(self) -> np.ndarray:
        return np.linalg.inv(self.mass_matrix)

    def coriolis_rows(self, nu: Sequence[Scalar]) -> Rows:
        """C(nu_r) (4.7)/(6.2), Kirchhoff form from M."""
        return kirchhoff_coriolis_rows(self.mass_matrix, nu)

    def damping_rows(self, nu: Sequence[Scalar]) -> Rows:
        """D(nu_r) (4.9)/(6.3): linear plus quadratic, left-hand-side sign."""
        u, v, w, p, q, r = nu
        au, av, aw, ap, aq, ar = (S.fabs(x) for x in nu)
        z = 0.0
        return [
            [-self.X_u - self.X_uu * au, z, z, z, z, z],
            [z, -self.Y_v - self.Y_vv * av, z, z, z, -self.Y_r - self.Y_rr * ar],
            [z, z, -self.Z_w - self.Z_ww * aw, z, -self.Z_q - self.Z_qq * aq, z],
            [z, z, z, -self.K_p - self.K_pp * ap, z, z],
            [z, z, -self.M_w - self.M_ww * aw, z, -self.M_q - self.M_qq * aq, z],
            [z, -self.N_v - self.N_vv * av, z, z, z, -self.N_r - self.N_rr * ar],
        ]

    def lift_rows(self, nu: Sequence[Scalar]) -> Rows:
        """L(nu_r) (4.10)/(6.4), left-hand-side sign: entries are -u times the derivatives."""
        u = nu[0]
        z = 0.0
        return [
            [z] * 6,
            [z, -self.Y_uv * u, z, z, z, -self.Y_ur * u],
            [z, z, -self.Z_uw * u, z, -self.Z_uq * u, z],
            [z] * 6,
            [z, z, -self.M_uw * u, z, -self.M_uq * u, z],
            [z, -self.N_uv * u, z, z, z, -self.N_ur * u],
        ]

    def restoring(self, eta2: Sequence[Scalar]) -> list[Scalar]:
        """g(eta2) (4.11)/(6.5)."""
        phi, theta = eta2[0], eta2[1]
        wb = self.W_minus_B
        return [
            wb * S.sin(theta),
            -wb * S.cos(theta) * S.sin(phi),
            -wb * S.cos(theta) * S.cos(phi),
            self.zG_W * S.cos(theta) * S.sin(phi),
            self.zG_W * S.sin(theta),
            0.0,
        ]

    def control_rows(self, u: Scalar) -> Rows:
        """B(u) (4.12)/(6.6) for inputs [X_prop, delta_R, delta_S]; fins scale with u|u|."""
        uu = u * S.fabs(u)
        return [
            [1.0, 0.0, 0.0],
            [0.0, self.Y_uudr * uu, 0.0],
            [0.0, 0.0, self.Z_uuds * uu],
            [self.K_prop, 0.0, 0.0],
            [0.0, 0.0, self.M_uuds * uu],
            [0.0, self.N_uudr * uu, 0.0],
        ]

    def potential_energy(self, eta: Sequence[float]) -> float:
        """V(eta) whose gradient through J is g(eta2): -(W-B) z + z_G W (1 - cos th cos ph)."""
        z, phi, theta = float(eta[2]), float(eta[3]), float(eta[4])
        return -self.W_minus_B * z + self.zG_W * (1.0 - np.cos(theta) * np.cos(phi))

    def kinetic_energy(self, nu: Sequence[float]) -> float:
        """(1/2) nu^T M nu."""
        nu = np.asarray(nu, dtype=float)
        return 0.5 * float(nu @ self.mass_matrix @ nu)

    # -- dynamics -------------------------------------------------------------------------
    def rhs(self, eta: Sequence[Scalar], nu: Sequence[Scalar], inputs: Sequence[Scalar],
            current: Sequence[Scalar]) -> tuple[list[Scalar], list[Scalar]]:
        """(eta_dot, nu_dot) of (4.1)-(4.2) on scalars (floats or CasADi symbols)."""
        phi, theta = eta[3], eta[4]
        eta_dot = eta_rate(eta, nu, current)
        forces = S.matvec(self.control_rows(nu[0]), inputs)
        c = S.matvec(self.coriolis_rows(nu), nu)
        d = S.matvec(self.damping_rows(nu), nu)
        l_ = S.matvec(self.lift_rows(nu), nu)
        g = self.restoring([phi, theta])
        net = [forces[i] - c[i] - d[i] - l_[i] - g[i] for i in range(6)]
        nu_dot = S.matvec(self.mass_matrix_inverse, net)
        return eta_dot, nu_dot

    @cached_property
    def _derivative_function(self) -> ca.Function:
        x = ca.SX.sym("x", 12)
        uin = ca.SX.sym("u", 3)
        vc = ca.SX.sym("vc", 3)
        xs, us, cs = S.to_list(x), S.to_list(uin), S.to_list(vc)
        ed, nd = self.rhs(xs[:6], xs[6:], us, cs)
        return ca.Function("lauv_rhs", [x, uin, vc], [ca.vertcat(*ed, *nd)])

    def state_derivative(self, x: ca.SX | np.ndarray, inputs, current) -> ca.SX:
        """d/dt [eta; nu] as a CasADi expression or numeric array (compiled function)."""
        return self._derivative_function(x, inputs, current)

    def derivatives(self, eta: Sequence[float], nu: Sequence[float], inputs: Sequence[float],
                    current: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple[np.ndarray, np.ndarray]:
        """(eta_dot, nu_dot) of (4.1)-(4.2) for numpy inputs; ValueError on bad input."""
        eta = validate_vector("eta", eta, 6)
        nu = validate_vector("nu", nu, 6)
        inputs = validate_vector("inputs", inputs, 3)
        current = validate_vector("current", current, 3)
        if abs(np.cos(eta[4])) < 1e-6:
            raise ValueError("pitch theta = +/-90 degrees: Euler-angle kinematics (2.4) singular")
        out = np.asarray(self._derivative_function(np.concatenate([eta, nu]), inputs, current))
        out = out.ravel()
        return out[:6], out[6:]

    # -- envelope -------------------------------------------------------------------------
    def saturate(self, inputs: Sequence[float]) -> np.ndarray:
        """Clip [X_prop, delta_R, delta_S] to the thrust and fin limits."""
        x, dr, ds = (float(v) for v in inputs)
        return np.array([
            min(max(x, -self.thrust_limit), self.thrust_limit),
            min(max(dr, -self.fin_limit), self.fin_limit),
            min(max(ds, -self.fin_limit), self.fin_limit),
        ])

    def steady_thrust(self, surge: float) -> float:
        """Propeller force that holds a steady surge relative to the water, from (5.36)."""
        return -(self.X_u * surge + self.X_uu * abs(surge) * surge)

    def scaled(self, factors: dict[str, float]) -> "LAUV":
        """A copy with the named hydrodynamic derivatives multiplied by the given factors."""
        unknown = set(factors) - set(HYDRODYNAMIC_DERIVATIVES)
        if unknown:
            raise ValueError(f"unknown hydrodynamic derivatives: {sorted(unknown)}")
        return dataclasses.replace(self, **{k: getattr(self, k) * f for k, f in factors.items()})

    def parameters(self) -> dict[str, float]:
        """All parameters as a plain dict (for hashing into certificates)."""
        return {f.name: float(getattr(self, f.name)) for f in dataclasses.fields(self)}
