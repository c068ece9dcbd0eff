"""Closed-loop simulation of the LAUV and the ROV: controllers at a fixed rate, ZOH between.

The controllers are sampled every ``sample_time`` seconds (default 20 Hz); their outputs are
held while :class:`~hybridverify.sim.plant.Plant` integrates the joint dynamics accurately.
Runs are deterministic: the same inputs give the same trace, bit for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.control.rov_control import ROVController
from hybridverify.sim.plant import AUV_ETA, AUV_NU, ROV_ETA, ROV_NU, Current, Plant
from hybridverify.vehicles.kinematics import J1

AUVController = Callable[[float, np.ndarray], tuple[np.ndarray, dict[str, float]]]


@dataclass
class Trace:
    """Time, joint state, held inputs and controller signals at every control sample."""

    t: np.ndarray
    x: np.ndarray
    inputs: np.ndarray
    signals: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def eta_auv(self) -> np.ndarray:
        return self.x[:, AUV_ETA]

    @property
    def nu_auv(self) -> np.ndarray:
        return self.x[:, AUV_NU]

    @property
    def eta_rov(self) -> np.ndarray:
        return self.x[:, ROV_ETA]

    @property
    def nu_rov(self) -> np.ndarray:
        return self.x[:, ROV_NU]

    def auv_in_rov_frame(self) -> np.ndarray:
        """AUV position in the ROV body frame at every sample (5.46), shape (N, 3)."""
        out = np.empty((len(self.t), 3))
        for i, row in enumerate(self.x):
            out[i] = J1(row[ROV_ETA][3:6]).T @ (row[AUV_ETA][:3] - row[ROV_ETA][:3])
        return out


def autopilot_controller(autopilot: LAUVAutopilot,
                         references: Callable[[float, np.ndarray], References]) -> AUVController:
    """An AUV controller from the regulation layer and a reference source."""

    def control(t: float, x: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        refs = references(t, x)
        inputs, signals = autopilot.inputs(list(x[AUV_ETA]), list(x[AUV_NU]), refs)
        return np.array([float(v) for v in inputs]), {k: float(v) for k, v in signals.items()}

    return control


def simulate(plant: Plant, auv_controller: AUVController, rov_controller: ROVController,
             x0: np.ndarray, duration: float, current: Current | None = None,
             sample_time: float = 0.05,
             stop: Callable[[float, np.ndarray], bool] | None = None) -> Trace:
    """Run the closed loop from x0 for ``duration`` seconds (or until ``stop`` is true)."""
    x0 = np.asarray(x0, dtype=float)
    if x0.shape != (24,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"initial state must be 24 finite numbers, got shape {x0.shape}")
    if not (np.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive number of seconds, got {duration}")
    if not (np.isfinite(sample_time) and sample_time > 0):
        raise ValueError(f"sample_time must be positive, got {sample_time}")
    current = current or Current()
    n = int(round(duration / sample_time))
    ts = np.arange(n + 1) * sample_time
    xs = np.empty((n + 1, 24))
    us = np.empty((n + 1, 8))
    signals: dict[str, list[float]] = {}
    x = x0.copy()
    last = n
    for i in range(n + 1):
        t = ts[i]
        xs[i] = x
        u_auv, sig = auv_controller(t, x)
        u_rov = rov_controller.thrust(t, x[ROV_ETA], x[ROV_NU], current(t))
        us[i, :3], us[i, 3:] = u_auv, u_rov
        for key, value in sig.items():
            signals.setdefault(key, []).append(value)
        if i == n or (stop is not None and stop(t, x)):
            last = i
            break
        x = plant.advance(x, us[i], current, t, sample_time)
    return Trace(t=ts[:last + 1], x=xs[:last + 1], inputs=us[:last + 1],
                 signals={k: np.asarray(v) for k, v in signals.items()})
