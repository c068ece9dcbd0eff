"""The LAUV regulation layer: heading, depth and speed autopilots (sections 5.9, 5.10).

* Heading: the steering sliding-mode design on x = [v, r, psi] (5.37)-(5.38), law (5.42), with
  the printed sliding poles [-15, -5, 0], eta = 0.5, phi = 0.2 (5.43).
* Depth: the diving sliding-mode design on x = [w, q, theta, z] (5.39)-(5.41), law (5.42), with
  the printed poles [-2 +/- 1.2i, -2, 0], eta = 0.5, phi = 1.2 (5.44).
* Speed: a first-order sliding-mode law on the speed model (5.36),
  X_prop = -X_u u - X_|u|u |u| u + (m - X_udot)(u_ref' - eta_u tanh((u - u_ref)/phi_u)).

Designs are computed from the decoupled models at the design speed U0 (default 1.5 m/s), or,
with gain scheduling (the default), at the commanded surge rounded to 0.05 m/s: fin authority
falls with u^2, so a law designed at 1.5 m/s leaves a 10 cm depth offset at the 0.6 m/s of
latching, and one designed at 0.6 m/s leaves 1 cm.  The models are derived from the 6-DOF
parameters (:mod:`hybridverify.vehicles.linear`); they are
not copied from the printed gains.  Fins are clipped to +/-20 degrees, thrust to +/-20 N.

All laws are written on backend-neutral scalars, so the same code runs in the Python
simulation loop (floats) and inside compiled CasADi closed loops (symbols).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

from hybridverify.control.smc import (LawGains, SlidingModeDesign, design_sliding_mode,
                                      sliding_law)
from hybridverify.vehicles import scalar as S
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.linear import diving_subsystem, steering_subsystem
from hybridverify.vehicles.scalar import Scalar

STEERING_POLES = (-15.0, -5.0, 0.0)
DIVING_POLES = (complex(-2.0, 1.2), complex(-2.0, -1.2), -2.0, 0.0)


@dataclass(frozen=True)
class References:
    """What the maneuver layer asks of the regulation layer at one control sample.

    ``psi``: heading (rad); ``depth``: z (m, down positive); ``surge``: u relative to the
    water (m/s).  ``rudder``: a direct rudder command that replaces the heading autopilot (the
    cross-track law (5.28) commands the rudder itself).
    """

    psi: Scalar = 0.0
    depth: Scalar = 0.0
    surge: Scalar = 1.5
    rudder: Scalar | None = None
    psi_rate: Scalar = 0.0


@dataclass(frozen=True)
class AutopilotGains:
    """Tunable parameters of the three autopilots."""

    design_speed: float = 1.5
    steering_poles: tuple[complex, ...] = STEERING_POLES
    steering_eta: float = 0.5
    steering_phi: float = 0.2
    diving_poles: tuple[complex, ...] = DIVING_POLES
    diving_eta: float = 0.5
    diving_phi: float = 1.2
    speed_eta: float = 0.5
    speed_phi: float = 0.5
    # Gain scheduling: design the steering and diving laws at the commanded surge (rounded to
    # ``schedule_step``, clamped to ``schedule_range``) instead of at ``design_speed`` alone.
    schedule: bool = True
    schedule_step: float = 0.05
    schedule_range: tuple[float, float] = (0.3, 2.0)


@dataclass(frozen=True)
class LAUVAutopilot:
    """Heading, depth and speed control of the LAUV (regulation layer)."""

    vehicle: LAUV = field(default_factory=LAUV)
    gains: AutopilotGains = field(default_factory=AutopilotGains)

    @cached_property
    def steering(self) -> SlidingModeDesign:
        """Steering design (5.43) at the design speed."""
        return self.steering_at(self.gains.design_speed)

    @cached_property
    def diving(self) -> SlidingModeDesign:
        """Diving design (5.44) at the design speed."""
        return self.diving_at(self.gains.design_speed)

    @cached_property
    def _designs(self) -> dict:
        return {}

    def steering_at(self, U0: float) -> SlidingModeDesign:
        """Steering design (5.43) on the steering model (5.38) at surge U0 (cached)."""
        key = ("steering", round(float(U0), 6))
        if key not in self._designs:
            sub = steering_subsystem(self.vehicle, U0)
            self._designs[key] = design_sliding_mode(
                sub.A, sub.B, self.gains.steering_poles, eta=self.gains.steering_eta,
                phi=self.gains.steering_phi, angle_states=(2,))
        return self._designs[key]

    def diving_at(self, U0: float) -> SlidingModeDesign:
        """Diving design (5.44) on the diving model (5.41) at surge U0 (cached)."""
        key = ("diving", round(float(U0), 6))
        if key not in self._designs:
            sub = diving_subsystem(self.vehicle, U0)
            self._designs[key] = design_sliding_mode(
                sub.A, sub.B, self.gains.diving_poles, eta=self.gains.diving_eta,
                phi=self.gains.diving_phi, angle_states=(2,), c=sub.affine)
        return self._designs[key]

    def scheduled_speed(self, surge_ref: Scalar) -> float:
        """The design speed used for a commanded surge (the fixed one for symbolic refs)."""
        g = self.gains
        if not g.schedule or not isinstance(surge_ref, (int, float)):
            return g.design_speed
        lo, hi = g.schedule_range
        u = min(max(float(surge_ref), lo), hi)
        return round(round(u / g.schedule_step) * g.schedule_step, 6)

    def rudder(self, nu: Sequence[Scalar], eta: Sequence[Scalar], psi_ref: Scalar,
               psi_rate: Scalar = 0.0, speed: float | None = None,
               gains: LawGains | None = None) -> tuple[Scalar, Scalar]:
        """Unsaturated rudder and steering surface s from (5.42)/(5.43) (``gains``: the
        design's, given instead of ``speed``, e.g. as symbols)."""
        if gains is None:
            gains = (self.steering if speed is None else self.steering_at(speed)).gains
        x = [nu[1], nu[5], eta[5]]
        return sliding_law(gains, x, [0.0, psi_rate, psi_ref], [0.0, 0.0, psi_rate])

    def sternplane(self, nu: Sequence[Scalar], eta: Sequence[Scalar],
                   depth_ref: Scalar, speed: float | None = None,
                   gains: LawGains | None = None) -> tuple[Scalar, Scalar]:
        """Unsaturated stern plane and diving surface s from (5.42)/(5.44)."""
        if gains is None:
            gains = (self.diving if speed is None else self.diving_at(speed)).gains
        x = [nu[2], nu[4], eta[4], eta[2]]
        return sliding_law(gains, x, [0.0, 0.0, 0.0, depth_ref])

    def thrust(self, nu: Sequence[Scalar], surge_ref: Scalar) -> tuple[Scalar, Scalar]:
        """Unsaturated propeller force and speed surface from the speed model (5.36)."""
        v = self.vehicle
        u = nu[0]
        s = u - surge_ref
        force = (-v.X_u * u - v.X_uu * S.fabs(u) * u
                 - v.m11 * self.gains.speed_eta * S.tanh(s / self.gains.speed_phi))
        return force, s

    def inputs(self, eta: Sequence[Scalar], nu: Sequence[Scalar], refs: References,
               speed: float | None = None,
               gains: tuple[LawGains, LawGains] | None = None
               ) -> tuple[list[Scalar], dict[str, Scalar]]:
        """Saturated inputs [X_prop, delta_R, delta_S] and the internal signals.

        ``speed``: the design speed of the steering and diving laws (default: scheduled on
        the commanded surge); ``gains``: (steering, diving) gains to use instead (the
        compiled loop passes them as symbols, ``hybridverify/sim/compiled.py``).
        """
        veh = self.vehicle
        if gains is None:
            speed = self.scheduled_speed(refs.surge) if speed is None else speed
            gains = (self.steering_at(speed).gains, self.diving_at(speed).gains)
        if refs.rudder is None:
            dr, s_steer = self.rudder(nu, eta, refs.psi, refs.psi_rate, gains=gains[0])
        else:
            dr, s_steer = refs.rudder, 0.0
        ds, s_dive = self.sternplane(nu, eta, refs.depth, gains=gains[1])
        x_prop, s_speed = self.thrust(nu, refs.surge)
        out = [S.clip(x_prop, -veh.thrust_limit, veh.thrust_limit),
               S.clip(dr, -veh.fin_limit, veh.fin_limit),
               S.clip(ds, -veh.fin_limit, veh.fin_limit)]
        signals = {"s_steer": s_steer, "s_dive": s_dive, "s_speed": s_speed,
                   "psi_ref": refs.psi, "depth_ref": refs.depth, "surge_ref": refs.surge}
        return out, signals
