"""The joint plant: the LAUV and the ROV simulated together under one ocean current.

State x (24) = [eta_auv (6), nu_auv (6), eta_rov (6), nu_rov (6)], with nu relative to the
water (4.1), (4.14).  Input (8) = [X_prop, delta_R, delta_S, F1h, F2h, F3h, F4h, F5v].
The current is earth-fixed [ucx, vcy, wcz], constant or a function of time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import casadi as ca
import numpy as np

from hybridverify.sim.integrate import make_stepper
from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.rov import ROV

CurrentLike = Sequence[float] | Callable[[float], Sequence[float]]

AUV_ETA = slice(0, 6)
AUV_NU = slice(6, 12)
ROV_ETA = slice(12, 18)
ROV_NU = slice(18, 24)
STATE_SIZE = 24
INPUT_SIZE = 8


class Current:
    """An earth-fixed ocean current, constant or a function of time (2.14)-(2.18)."""

    def __init__(self, value: CurrentLike = (0.0, 0.0, 0.0)) -> None:
        if callable(value):
            self._fn = value
            self.constant = None
        else:
            arr = np.asarray(value, dtype=float)
            if arr.shape != (3,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"current must be 3 finite numbers [ucx, vcy, wcz], got {value!r}")
            self.constant = arr
            self._fn = None

    def __call__(self, t: float) -> np.ndarray:
        if self.constant is not None:
            return self.constant
        arr = np.asarray(self._fn(t), dtype=float)
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise ValueError(f"current function returned {arr!r} at t = {t}")
        return arr


@dataclass(frozen=True)
class Plant:
    """LAUV + ROV dynamics with a compiled RK4 stepper for one zero-order-hold interval."""

    lauv: LAUV = field(default_factory=LAUV)
    rov: ROV = field(default_factory=ROV)
    substeps: int = 4

    @cached_property
    def rhs(self) -> ca.Function:
        """d/dt x for the joint state, as a CasADi function (x, u, current)."""
        x = ca.SX.sym("x", STATE_SIZE)
        u = ca.SX.sym("u", INPUT_SIZE)
        c = ca.SX.sym("c", 3)
        xs, us, cs = S.to_list(x), S.to_list(u), S.to_list(c)
        ea, na = self.lauv.rhs(xs[0:6], xs[6:12], us[0:3], cs)
        er, nr = self.rov.rhs(xs[12:18], xs[18:24], us[3:8], cs)
        return ca.Function("plant_rhs", [x, u, c], [ca.vertcat(*ea, *na, *er, *nr)])

    @cached_property
    def stepper(self) -> ca.Function:
        return make_stepper(self.rhs, self.substeps, "plant_step")

    def advance(self, x: np.ndarray, inputs: np.ndarray, current: Current, t: float,
                dt: float) -> np.ndarray:
        """The state at t + dt with the inputs held (pure function of its arguments)."""
        out = np.asarray(self.stepper(x, inputs, current(t), current(t + dt), dt)).ravel()
        if not np.all(np.isfinite(out)):
            raise FloatingPointError(
                f"the simulation diverged (non-finite state) between t = {t:.3f} and "
                f"t = {t + dt:.3f} s")
        return out


def initial_state(auv_eta: Sequence[float], auv_nu: Sequence[float],
                  rov_eta: Sequence[float] = (0.0,) * 6,
                  rov_nu: Sequence[float] = (0.0,) * 6) -> np.ndarray:
    """The joint state vector from the two vehicles' poses and velocities (validated)."""
    from hybridverify.vehicles.kinematics import validate_vector
    parts = [validate_vector("auv eta", auv_eta, 6), validate_vector("auv nu", auv_nu, 6),
             validate_vector("rov eta", rov_eta, 6), validate_vector("rov nu", rov_nu, 6)]
    return np.concatenate(parts)
