"""Fly the reach tube's certified strategy (sections 5.4.3, 5.12.3).

From a state the backward reach tube calls inside, the tube names a strategy (a steering
law, possibly tracking a rest-to-rest reference) that brings the reduced model (5.1)-(5.9) into
the target for every current in the declared box.  :class:`CertifiedFlight` asks the tube for
that strategy at its first sample, then commands the rudder it gives at every control sample
(held in between by the simulation: the zero-order hold a spec's ``[hold]`` certifies), holds
the surge through the water that the reach model assumes, and the dock's depth.  The strategy's
time is the sample count times the tube's hold period (s_k = k h, membership.py step 6), and its
state is the reach model's: ROV-frame [x, y, psi] and r = psi', the Euler heading rate relative
to the ROV (with it (5.7) holds exactly on the 6-DOF vehicle; check/conformance.py).  It is the
thesis' "switch to the optimal controller" of section 5.4.3 with the certified strategy in
place of the optimizer's recorded controls; both ``tube_policy`` and ``direct_dock`` fly it.

The tube is a :class:`hybridverify.tube_view.TubeView` (``ctx.tube``: ``policy(state)`` and
``lauv_surge``), so the control layer does not import the reach layer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hybridverify.control.autopilot import References
from hybridverify.control.maneuver import ManeuverBase, ManeuverContext, ManeuverOutput
from hybridverify.control.params import number, validate_fields


def reach_state(ctx: ManeuverContext) -> np.ndarray:
    """The reach model's state [x, y, psi, r] of the LAUV: ROV-frame pose and r = psi', the
    Euler heading rate (q sin phi + r cos phi) / cos theta less the ROV's yaw rate."""
    phi, theta = float(ctx.eta_auv[3]), float(ctx.eta_auv[4])
    q, r = float(ctx.nu_auv[4]), float(ctx.nu_auv[5])
    psi_rate = (q * math.sin(phi) + r * math.cos(phi)) / math.cos(theta)
    return np.array([ctx.pose[0], ctx.pose[1], ctx.pose[5], psi_rate - float(ctx.nu_rov[5])])


class CertifiedFlight:
    """The tube's certified strategy from the state of the first sample, sampled and held."""

    def __init__(self) -> None:
        self.policy = None
        self.t0: float | None = None
        self.searched = False

    def start(self, ctx: ManeuverContext) -> bool:
        """Ask the tube for the strategy once (at the first sample); True when it gave one."""
        if not self.searched:
            self.policy = ctx.tube.policy(reach_state(ctx)) if ctx.tube is not None else None
            self.t0 = ctx.t
            self.searched = True
        return self.policy is not None

    def elapsed(self, ctx: ManeuverContext) -> float:
        """Strategy time: whole samples of the tube's hold period since the start."""
        s = ctx.t - (self.t0 if self.t0 is not None else ctx.t)
        h = getattr(ctx.tube, "hold_period", None)
        return round(s / h) * h if h else s

    def references(self, ctx: ManeuverContext, z_dock: float) -> References:
        """The held rudder of the strategy, the reach model's surge, the dock's depth."""
        rudder = float(self.policy.control(reach_state(ctx), self.elapsed(ctx)))
        return References(psi=ctx.earth_heading(ctx.psi), depth=ctx.earth_depth(z_dock),
                          surge=float(ctx.tube.lauv_surge), rudder=rudder)


@dataclass(frozen=True)
class TubePolicyParams:
    """Parameters of the tube-policy maneuver."""

    z_dock: float = number(0.0, doc="ROV-frame depth of the dock (m)")

    def __post_init__(self) -> None:
        validate_fields(self)


class TubePolicyManeuver(ManeuverBase):
    """The certified strategy of the reach tube, from the state it was entered in."""

    name = "tube_policy"
    signal_names = ("policy_time", "policy_found")
    params_type = TubePolicyParams

    def reset(self) -> None:
        self.flight = CertifiedFlight()

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        tube = ctx.tube
        if tube is None:
            raise ValueError("the tube_policy maneuver needs a reach tube")
        fl = self.flight
        if fl.start(ctx):
            refs = fl.references(ctx, self.params.z_dock)
            found = 1.0
        else:   # not inside: hold the heading, the supervisor must act
            refs = References(psi=ctx.earth_heading(ctx.psi),
                              depth=ctx.earth_depth(self.params.z_dock),
                              surge=float(tube.lauv_surge))
            found = 0.0
        return ManeuverOutput(refs, bool(ctx.pose[0] >= 0.0),
                              {"policy_time": fl.elapsed(ctx), "policy_found": found})
