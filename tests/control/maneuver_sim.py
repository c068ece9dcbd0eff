"""Closed-loop runs of maneuvers on the full 6-DOF LAUV next to the ROV (shared by the tests)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.control.maneuver import maneuver_controller
from hybridverify.control.rov_control import ROVController, ROVMotion
from hybridverify.sim.closed_loop import Trace, simulate
from hybridverify.sim.plant import Current, Plant, initial_state
from hybridverify.vehicles.kinematics import J1

AUTOPILOT = LAUVAutopilot()
PLANT = Plant()


@dataclass
class Run:
    trace: Trace
    rel: np.ndarray          # AUV position in the ROV frame, (N, 3)

    @property
    def t(self) -> np.ndarray:
        return self.trace.t

    @property
    def dist(self) -> np.ndarray:
        """Horizontal distance from the ROV (the safety-zone distance)."""
        return np.hypot(self.rel[:, 0], self.rel[:, 1])

    def signal(self, name: str) -> np.ndarray:
        return self.trace.signals[name]


def rov_position(x: np.ndarray) -> np.ndarray:
    return J1(x[15:18]).T @ (x[0:3] - x[12:15])


def crossed_dock_plane(t: float, x: np.ndarray) -> bool:
    """Stop rule: the LAUV has reached x = 0 in the ROV frame (section 6.3.1)."""
    return bool(rov_position(x)[0] >= 0.0)


def run(maneuver, *, auv=(0.0, 0.0, 0.0, 0.0), surge0: float = 1.5, rov_surge: float = 0.0,
        current=(0.0, 0.0, 0.0), duration: float = 60.0, plan=None, cone=None,
        stop=None) -> Run:
    """Run ``maneuver`` from the LAUV pose (x, y, z, psi) (earth = ROV frame at t = 0)."""
    rov = ROVController(motion=ROVMotion(mode="surge" if rov_surge else "hold",
                                         surge=rov_surge))
    x, y, z, psi = auv
    x0 = initial_state([x, y, z, 0.0, 0.0, psi], [surge0, 0, 0, 0, 0, 0])
    controller = maneuver_controller(AUTOPILOT, maneuver, tuple(current), plan=plan, cone=cone)
    tr = simulate(PLANT, controller, rov, x0, duration, current=Current(tuple(current)),
                  stop=stop)
    return Run(tr, tr.auv_in_rov_frame())


def first_done(r: Run) -> int | None:
    """Index of the first sample where the maneuver reported done."""
    idx = np.nonzero(r.signal("done") > 0)[0]
    return int(idx[0]) if len(idx) else None
