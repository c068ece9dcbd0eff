"""A stand-in reach tube for the maneuver tests (test_tube_policy.py, test_direct_dock_certified.py):
it records the strategy's calls, and its rudder is ``rudder0 + 0.01 s`` at strategy time s."""

from __future__ import annotations

import numpy as np


class FakePolicy:
    def __init__(self, rudder0: float):
        self.rudder0 = rudder0
        self.calls = []

    def control(self, state, s):
        self.calls.append((np.array(state), s))
        return self.rudder0 + 0.01 * s


class FakeTube:
    def __init__(self, inside: bool = True, *, lauv_surge: float, rudder0: float,
                 hold_period: float | None = None):
        self.inside = inside
        self.lauv_surge = lauv_surge
        if hold_period is not None:
            self.hold_period = hold_period
        self.policy_obj = FakePolicy(rudder0)
        self.queries = 0

    def policy(self, state):
        self.queries += 1
        return self.policy_obj if self.inside else None
