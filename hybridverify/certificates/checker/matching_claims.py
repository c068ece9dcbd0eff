"""Checker of ``matching`` claims (2.92): B and E rebuilt by finite differences of the vehicle
model at straight, level flight, and the projection residual recomputed with numpy.

Operating point (part of the format): eta = 0, nu = [U0, 0, 0, 0, 0, 0], inputs
[steady thrust, 0, 0], no current.  Relative formulation: the states are the model's
relative velocities.  Ground formulation: velocity states nu_g = nu_r + J1^T V_c, so
nu_r = nu_g - J1^T V_c, and d/dt nu_g = nu_r' + d/dt(J1^T V_c), whose second term,
-S(omega) J1^T V_c, vanishes at omega = 0.
"""

from __future__ import annotations

import numpy as np

from hybridverify.certificates.checker.models import mat
from hybridverify.certificates.checker.claim_kinds import Context, as_float, register_checker
from hybridverify.certificates.checker.report import Derived
from hybridverify.vehicles import J1
from hybridverify.vehicles.lauv import LAUV

# rows into [eta; nu] of each subsystem's states, and the input column of its fin
ROWS = {"steering": ((7, 11, 5), 1), "crosstrack": ((7, 11, 5, 1), 1),
        "diving": ((8, 10, 4, 2), 2)}
STEP = 1e-6


def _rhs(lauv, U0: float, formulation: str, inputs, vc) -> np.ndarray:
    eta = np.zeros(6)
    nu = np.array([U0, 0.0, 0.0, 0.0, 0.0, 0.0])
    vc = np.asarray(vc, dtype=float)
    if formulation == "relative":
        ed, nd = lauv.derivatives(eta, nu, inputs, vc)
    elif formulation == "ground":
        nu_r = nu.copy()
        nu_r[:3] -= J1(eta[3:]).T @ vc
        ed, nd = lauv.derivatives(eta, nu_r, inputs, vc)
    else:
        raise ValueError(f"unknown formulation {formulation!r}")
    return np.concatenate([ed, nd])


def rebuild(lauv: LAUV, sub: str, formulation: str, U0: float) -> tuple[np.ndarray, np.ndarray]:
    rows, fin = ROWS[sub]
    base = [lauv.steady_thrust(U0), 0.0, 0.0]
    B = np.zeros((len(rows), 1))
    E = np.zeros((len(rows), 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = STEP
        d = (_rhs(lauv, U0, formulation, base, e) - _rhs(lauv, U0, formulation, base, -e))
        E[:, j] = d[list(rows)] / (2 * STEP)
    up, dn = list(base), list(base)
    up[fin] += STEP
    dn[fin] -= STEP
    d = _rhs(lauv, U0, formulation, up, np.zeros(3)) - _rhs(lauv, U0, formulation, dn,
                                                              np.zeros(3))
    B[:, 0] = d[list(rows)] / (2 * STEP)
    return B, E


def check_matching(data: dict, ctx: Context) -> Derived:
    sub, form = data["subsystem"], data["formulation"]
    if sub not in ROWS:
        raise ValueError(f"unknown subsystem {sub!r}")
    U0 = as_float(data["U0"], "U0")
    tol = as_float(data["tol"], "tol")
    B, E = rebuild(ctx.vehicle, sub, form, U0)
    problems = []
    Bs = mat(data["B"], B.shape, "B")
    Es = mat(data["E"], E.shape, "E")
    scale = 1.0 + float(np.abs(B).max()) + float(np.abs(E).max())
    if np.abs(Bs - B).max() > 1e-4 * scale or np.abs(Es - E).max() > 1e-4 * scale:
        problems.append("stored B or E differ from the finite-difference linearization of "
                        "the vehicle model")
    # projection residual with the stored (verified) matrices
    gamma, *_ = np.linalg.lstsq(Bs, Es, rcond=None)
    resid = Es - Bs @ gamma
    if np.abs(resid - mat(data["residual"], E.shape, "residual")).max() > 1e-9 * scale:
        problems.append("stored residual differs from the recomputed projection")
    if np.abs(gamma - mat(data["gamma"], gamma.shape, "gamma")).max() > 1e-9 * (
            1.0 + float(np.abs(gamma).max())):
        problems.append("stored Gamma = B^+ E differs from the recomputed one")
    e_norm = float(np.linalg.norm(Es))
    if e_norm == 0.0:
        return Derived("holds", 0.0, tuple(problems))
    rel = float(np.linalg.norm(resid)) / e_norm
    if rel <= tol:
        return Derived("holds", 0.0, tuple(problems))
    return Derived("violated", -rel, tuple(problems))


register_checker("matching", check_matching)
