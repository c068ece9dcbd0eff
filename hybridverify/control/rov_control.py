"""ROV control (sections 5.10, 5.11.2): dynamic positioning, constant surge, turn to a heading.

The ROV is over-actuated in the horizontal plane, so one law serves all three maneuvers: it
tracks a ground-fixed reference pose p_d(t), psi_d(t) with velocity feed-forward,

    tau = D nu_ff + M (Kp e_b + Kd (nu_ff - nu)),

where e_b is the pose error in the body frame and nu_ff the water-relative velocity that moves
the ROV along the reference over ground (the known current is subtracted, (2.14)).  The wrench
is turned into thruster forces by the saturating allocation of :meth:`ROV.allocate`.

* ``hold``: dynamic positioning at a fixed pose (problem 1);
* ``surge``: constant speed over ground along the initial heading, holding the track against a
  cross current (problems 2-5);
* ``heading``: turn to a heading on the spot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from hybridverify.vehicles.kinematics import J1, wrap_angle
from hybridverify.vehicles.rov import ROV

ROV_MODES = ("hold", "surge", "heading")


@dataclass(frozen=True)
class ROVMotion:
    """The ROV's motion in a scenario: a maneuver, its speed/heading and its start pose."""

    mode: str = "hold"
    surge: float = 0.0
    heading: float = 0.0
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    start_heading: float = 0.0

    def __post_init__(self) -> None:
        if self.mode not in ROV_MODES:
            raise ValueError(f"unknown ROV mode {self.mode!r}; expected one of {ROV_MODES}")
        if not all(math.isfinite(v) for v in (self.surge, self.heading, self.start_heading,
                                              *self.start)):
            raise ValueError("ROV motion parameters must be finite")

    @cached_property
    def _direction(self) -> np.ndarray:
        return np.array([math.cos(self.start_heading), math.sin(self.start_heading), 0.0])

    @cached_property
    def _start(self) -> np.ndarray:
        out = np.asarray(self.start, dtype=float)
        out.setflags(write=False)
        return out

    @cached_property
    def _velocity(self) -> np.ndarray:
        out = self.surge * self._direction
        out.setflags(write=False)
        return out

    def reference(self, t: float) -> tuple[np.ndarray, float, np.ndarray, float]:
        """(position, heading, ground velocity, yaw rate) of the reference at time t."""
        p0 = self._start
        if self.mode == "surge":   # the velocity, surge * direction, made once
            return p0 + self.surge * t * self._direction, self.start_heading, self._velocity, 0.0
        if self.mode == "heading":
            return p0, self.heading, np.zeros(3), 0.0
        return p0, self.start_heading, np.zeros(3), 0.0


@dataclass(frozen=True)
class ROVController:
    """Pose-tracking PD with feed-forward and saturating thruster allocation."""

    rov: ROV = field(default_factory=ROV)
    motion: ROVMotion = field(default_factory=ROVMotion)
    omega: float = 0.6        # closed-loop natural frequency (rad/s)
    zeta: float = 1.0

    def thrust(self, t: float, eta: np.ndarray, nu: np.ndarray,
               current: np.ndarray) -> np.ndarray:
        """Thruster forces [F1h..F4h, F5v] at one control sample."""
        p_d, psi_d, v_d, r_d = self.motion.reference(t)
        R = J1(eta[3:6])
        nu_c = R.T @ current
        e_b = R.T @ (p_d - eta[:3])
        e_psi = wrap_angle(psi_d - eta[5])
        nu_ff = np.concatenate([R.T @ v_d - nu_c, [0.0, 0.0, r_d]])
        err = np.array([e_b[0], e_b[1], e_b[2], 0.0, 0.0, e_psi])
        kp, kd = self.omega ** 2, 2.0 * self.zeta * self.omega
        M = np.asarray(self.rov.inertia_diag)
        D = np.asarray(self.rov.damping_diag)
        tau = D * nu_ff + M * (kp * err + kd * (nu_ff - nu))
        return self.rov.allocate([tau[0], tau[1], tau[2], tau[5]])
