"""Fly the reach tube's certified strategy (sections 5.4.3, 5.12.3).

From a state the backward reach tube calls inside, the tube names a strategy (a steering
law, possibly tracking a rest-to-rest reference) that brings the reduced model (5.1)-(5.9) into
the target for every current in the declared box.  This maneuver asks the tube for that
strategy at its first sample, then commands the rudder it gives at every sample, holds the
surge through the water that the reach model assumes, and the dock's depth.  It is the thesis'
"switch to the optimal controller" of section 5.4.3 with the certified strategy in place of
the optimizer's recorded controls.

The tube is a :class:`hybridverify.tube_view.TubeView` (``ctx.tube``: ``policy(state)`` and
``lauv_surge``), so the control layer does not import the reach layer.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hybridverify.control.autopilot import References
from hybridverify.control.maneuver import ManeuverBase, ManeuverContext, ManeuverOutput
from hybridverify.control.params import number, validate_fields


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
        self.policy = None
        self.t0: float | None = None
        self.searched = False

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        tube = ctx.tube
        if tube is None:
            raise ValueError("the tube_policy maneuver needs a reach tube")
        state = np.array([ctx.pose[0], ctx.pose[1], ctx.pose[5], ctx.nu_auv[5]])
        if not self.searched:
            self.policy = tube.policy(state)
            self.t0 = ctx.t
            self.searched = True
        surge = float(tube.lauv_surge)
        psi = ctx.earth_heading(ctx.psi)
        depth = ctx.earth_depth(self.params.z_dock)
        if self.policy is None:   # not inside: hold the heading, the supervisor must act
            refs = References(psi=psi, depth=depth, surge=surge)
            found = 0.0
        else:
            rudder = float(self.policy.control(state, ctx.t - self.t0))
            refs = References(psi=psi, depth=depth, surge=surge, rudder=rudder)
            found = 1.0
        return ManeuverOutput(refs, bool(ctx.pose[0] >= 0.0),
                              {"policy_time": ctx.t - (self.t0 or ctx.t), "policy_found": found})
