"""The checker's own small re-implementations: subsystem matrices via the vehicle model, the
sliding-mode design test (2.84)-(2.85), and the autopilot laws (5.42)-(5.44) on floats.

Nothing here imports the solver-side code (control, certificates); the only shared code is
the vehicle model, ``hybridverify.vehicles``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

from hybridverify.vehicles import LAUV, diving_subsystem, steering_subsystem

VARIABLES = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r",
             "ucx", "vcy", "wcz")


def vehicle_from(params: Mapping) -> LAUV:
    if not isinstance(params, Mapping):
        raise ValueError("vehicle parameters must be an object")
    return LAUV(**{str(k): float(v) for k, v in params.items()})


def affine_term(lauv: LAUV, subsystem: str, U: float) -> np.ndarray:
    """The constant term c of x' = A x + B u + c (the diving model's net buoyancy), or zeros
    when the vehicle model has none."""
    sub = steering_subsystem(lauv, U) if subsystem == "steering" else diving_subsystem(lauv, U)
    c = getattr(sub, "affine", None)
    return np.zeros(np.asarray(sub.A).shape[0]) if c is None else np.asarray(c, dtype=float)


def matrices(lauv: LAUV, subsystem: str, U: float) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of the steering (5.38) or diving (5.41) subsystem at speed U (B as a column)."""
    if subsystem == "steering":
        sub = steering_subsystem(lauv, U)
    elif subsystem == "diving":
        sub = diving_subsystem(lauv, U)
    else:
        raise ValueError(f"unknown subsystem {subsystem!r}")
    return np.array(sub.A, dtype=float), np.array(sub.B, dtype=float).reshape(-1, 1)


def vec(x: object, n: int | None = None, what: str = "vector") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or (n is not None and a.size != n) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be a finite vector" + (f" of length {n}" if n else ""))
    return a


def mat(x: object, shape: tuple[int, int] | None = None, what: str = "matrix") -> np.ndarray:
    a = np.asarray(x, dtype=float)
    if a.ndim != 2 or (shape is not None and a.shape != shape) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what} must be a finite matrix" + (f" {shape}" if shape else ""))
    return a


def design_problems(lauv: LAUV, subsystem: str, gains: Mapping, U0: float) -> list[str]:
    """Is (K, k) a sliding-mode design (2.84)-(2.85) for the model at the design speed?"""
    A, B = matrices(lauv, subsystem, U0)
    n = A.shape[0]
    K = vec(gains["K"], n, "K")
    k = vec(gains["k"], n, "k")
    out = []
    if abs(np.linalg.norm(k) - 1.0) > 1e-9:
        out.append("surface vector k is not a unit vector")
    kb = float(k @ B.ravel())
    if not kb > 0:
        out.append("k^T B <= 0: the law has the wrong sign")
    Ac = A - B @ K.reshape(1, -1)
    scale = 1.0 + float(np.abs(A).max()) + float(np.abs(B).max() * np.abs(K).max())
    if float(np.abs(k @ Ac).max()) > 1e-9 * scale:
        out.append("k is not a left null vector of A - B K (2.85) for the vehicle's model")
    poles = np.array([complex(p[0], p[1]) for p in gains["poles"]])
    eig = np.linalg.eigvals(Ac)
    if poles.size != n or not _same_spectrum(eig, poles, 1e-6 * scale):
        out.append("eig(A - B K) differ from the stored poles")
    for name in ("eta", "phi"):
        if not float(gains[name]) > 0:
            out.append(f"{name} must be positive")
    if "kc" in gains:
        kc = float(k @ affine_term(lauv, subsystem, U0))
        if abs(kc - float(gains["kc"])) > 1e-12 * (1.0 + abs(kc)):
            out.append("stored k^T c differs from the vehicle model's constant term")
    return out


def _same_spectrum(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    left = list(b)
    for x in a:
        j = int(np.argmin([abs(x - y) for y in left]))
        if abs(x - left[j]) > tol:
            return False
        left.pop(j)
    return True


def wrap(a: float) -> float:
    return math.atan2(math.sin(a), math.cos(a))


def clip(x: float, lim: float) -> float:
    return min(max(x, -lim), lim)


class Laws:
    """The regulation-layer laws on floats, from stored gains (not from the control code).

    Steering (5.43): x = [v, r, psi], s = k . (x - [0, psi_rate, psi_ref]) (angle wrapped),
    delta_R = -K x + (k . [0, 0, psi_rate] - k^T c - eta tanh(s/phi)) / (k^T B).  Diving
    (5.44): x = [w, q, theta, z], s = k . (x - [0, 0, 0, z_ref]), delta_S = -K x - (k^T c
    + eta tanh(s/phi)) / (k^T B).  Speed: X = -X_u u - X_uu |u| u - m11 eta_u tanh((u -
    u_ref)/phi_u).  Inputs are clipped to the thrust and fin limits.  B and the constant term
    c (the model's net buoyancy, zero for steering) are those of the design model at the
    design speed.
    """

    def __init__(self, lauv: LAUV, gains: Mapping) -> None:
        self.lauv = lauv
        U0 = float(gains["design_speed"])
        self.st = {k: np.asarray(v, dtype=float) if k in ("K", "k") else v
                   for k, v in gains["steering"].items()}
        self.dv = {k: np.asarray(v, dtype=float) if k in ("K", "k") else v
                   for k, v in gains["diving"].items()}
        self.kb_st = float(self.st["k"] @ matrices(lauv, "steering", U0)[1].ravel())
        self.kb_dv = float(self.dv["k"] @ matrices(lauv, "diving", U0)[1].ravel())
        self.kc_st = float(self.st["k"] @ affine_term(lauv, "steering", U0))
        self.kc_dv = float(self.dv["k"] @ affine_term(lauv, "diving", U0))
        self.speed = gains["speed"]

    def steering(self, eta: Sequence[float], nu: Sequence[float], psi_ref: float,
                 psi_rate: float = 0.0) -> tuple[float, float]:
        x = np.array([nu[1], nu[5], eta[5]])
        e = np.array([x[0], x[1] - psi_rate, wrap(x[2] - psi_ref)])
        k, K = self.st["k"], self.st["K"]
        s = float(k @ e)
        ff = float(k[2] * psi_rate) - self.kc_st
        u = -float(K @ x) + (ff - float(self.st["eta"]) * math.tanh(s / float(self.st["phi"]))
                             ) / self.kb_st
        return u, s

    def diving(self, eta: Sequence[float], nu: Sequence[float],
               depth_ref: float) -> tuple[float, float]:
        x = np.array([nu[2], nu[4], eta[4], eta[2]])
        e = np.array([x[0], x[1], wrap(x[2]), x[3] - depth_ref])
        k, K = self.dv["k"], self.dv["K"]
        s = float(k @ e)
        u = -float(K @ x) + (-self.kc_dv - float(self.dv["eta"])
                             * math.tanh(s / float(self.dv["phi"]))) / self.kb_dv
        return u, s

    def thrust(self, nu: Sequence[float], surge_ref: float) -> float:
        v = self.lauv
        u = nu[0]
        return (-v.X_u * u - v.X_uu * abs(u) * u
                - v.m11 * float(self.speed["eta"]) * math.tanh((u - surge_ref)
                                                               / float(self.speed["phi"])))

    def inputs(self, eta: Sequence[float], nu: Sequence[float], refs: Mapping,
               rudder: float | None = None) -> list[float]:
        lim_f, lim_t = self.lauv.fin_limit, self.lauv.thrust_limit
        dr = (self.steering(eta, nu, float(refs["psi"]), float(refs.get("psi_rate", 0.0)))[0]
              if rudder is None else rudder)
        ds = self.diving(eta, nu, float(refs["depth"]))[0]
        return [clip(self.thrust(nu, float(refs["surge"])), lim_t), clip(dr, lim_f),
                clip(ds, lim_f)]


def split_state(point: Mapping[str, float]) -> tuple[list[float], list[float], list[float]]:
    """eta, nu, current from a full assignment of VARIABLES."""
    vals = [float(point[v]) for v in VARIABLES]
    return vals[:6], vals[6:12], vals[12:]


def full_assignment(names: Sequence[str], x: Sequence[float], pinned: Mapping[str, float]
                    ) -> dict[str, float]:
    out = {v: float(pinned[v]) for v in pinned}
    for n, val in zip(names, x):
        out[n] = float(val)
    if set(out) != set(VARIABLES):
        raise ValueError("box names and pinned values must assign every state variable once")
    return out
