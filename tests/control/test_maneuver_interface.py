"""The maneuver interface: context frames, velocity commands, turn-away, chaining, controller."""

import math

import numpy as np
import pytest

from hybridverify.control.autopilot import References
from hybridverify.control.maneuver import (Maneuver, ManeuverChain, ManeuverContext,
                                           ManeuverOutput, turn_away_heading, velocity_command)
from hybridverify.sim import plant as sim_plant
from hybridverify.vehicles.kinematics import J1, to_rov_frame, wrap_angle

from maneuver_sim import run


def test_joint_state_layout_matches_the_simulation_layer():
    from hybridverify.control import maneuver as m
    assert (m._AUV_ETA, m._AUV_NU, m._ROV_ETA, m._ROV_NU) == (
        sim_plant.AUV_ETA, sim_plant.AUV_NU, sim_plant.ROV_ETA, sim_plant.ROV_NU)


def context(eta_auv, nu_auv, eta_rov, nu_rov, current=(0.0, 0.0, 0.0)):
    return ManeuverContext.from_vehicles(0.0, eta_auv, nu_auv, eta_rov, nu_rov, current)


def test_context_pose_and_earth_references_round_trip():
    eta_auv = [10.0, 5.0, 3.0, 0.0, 0.0, 2.9]
    eta_rov = [2.0, 1.0, 1.0, 0.0, 0.0, -2.0]
    ctx = context(eta_auv, np.zeros(6), eta_rov, np.zeros(6))
    assert np.allclose(ctx.pose, to_rov_frame(eta_auv, eta_rov))
    # a heading/depth expressed in the ROV frame maps back to the earth values
    assert math.isclose(wrap_angle(ctx.earth_heading(ctx.psi) - 2.9), 0.0, abs_tol=1e-12)
    assert math.isclose(ctx.earth_depth(ctx.pose[2]), 3.0, abs_tol=1e-12)
    # depth references are level with the ROV, whatever its pitch and roll
    tilted = context(eta_auv, np.zeros(6), [2.0, 1.0, 1.0, 0.1, -0.14, -2.0], np.zeros(6))
    assert math.isclose(tilted.earth_depth(0.5), 1.5)


def test_context_velocity_is_the_time_derivative_of_the_rov_frame_position():
    """The relative velocity (current, ROV motion and ROV yaw rate) against finite differences."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        eta_auv = np.r_[rng.normal(0, 10, 3), 0.0, 0.0, rng.uniform(-3, 3)]
        eta_rov = np.r_[rng.normal(0, 10, 3), 0.0, 0.0, rng.uniform(-3, 3)]
        nu_auv = np.r_[rng.normal(0, 1, 3), 0.0, 0.0, rng.normal(0, 0.2)]
        nu_rov = np.r_[rng.normal(0, 0.5, 3), 0.0, 0.0, rng.normal(0, 0.2)]
        cur = rng.normal(0, 0.4, 3)
        ctx = context(eta_auv, nu_auv, eta_rov, nu_rov, cur)

        def rel_at(h):
            ea, er = eta_auv.copy(), eta_rov.copy()
            ea[:3] += h * (J1(ea[3:]) @ nu_auv[:3] + cur)
            er[:3] += h * (J1(er[3:]) @ nu_rov[:3] + cur)
            ea[5] += h * nu_auv[5]
            er[5] += h * nu_rov[5]
            return to_rov_frame(ea, er)[:3]

        h = 1e-6
        fd = (rel_at(h) - rel_at(-h)) / (2 * h)
        assert np.allclose(ctx.velocity, fd, atol=1e-6)


def test_drift_is_the_water_seen_from_the_rov():
    # a LAUV at rest in the water (nu = 0) moves, relative to the ROV, with the drift
    cur = (0.2, -0.5, 0.0)
    ctx = context([-10, 3, 0, 0, 0, 0.4], np.zeros(6), [0, 0, 0, 0, 0, 0.3],
                  [0.3, 0.1, 0, 0, 0, 0], cur)
    assert np.allclose(ctx.velocity[:2], ctx.drift)
    assert np.allclose(ctx.drift, [-0.3, -0.1])


@pytest.mark.parametrize("drift", [(0.0, 0.0), (-0.3, 0.0), (0.3, 0.4), (-0.4, 0.7)])
@pytest.mark.parametrize("angle", [0.0, 1.0, 2.5, -2.0, math.pi])
def test_velocity_command_flies_along_the_direction_relative_to_the_rov(drift, angle):
    g = np.array([math.cos(angle), math.sin(angle)])
    w = np.array(drift)
    psi, u = velocity_command(g, 1.2, w, frame="rov", compensate_drift=True)
    v_rel = u * np.array([math.cos(psi), math.sin(psi)]) + w
    assert np.allclose(v_rel, 1.2 * g, atol=1e-12)
    # without compensation: pure pursuit heading, the speed along it is right
    psi, u = velocity_command(g, 1.2, w, frame="rov", compensate_drift=False)
    assert math.isclose(wrap_angle(psi - angle), 0.0, abs_tol=1e-12)
    assert math.isclose(u + float(w @ g), 1.2, abs_tol=1e-12)
    # water frame with crab: the surge is kept and the motion has no cross component
    psi, u = velocity_command(g, 1.5, w, frame="water", compensate_drift=True)
    assert u == 1.5
    v = u * np.array([math.cos(psi), math.sin(psi)]) + w
    assert abs(float(-g[1] * v[0] + g[0] * v[1])) < 1e-12 and float(v @ g) > 0


def test_velocity_command_edges():
    # zero direction (the goal on the vehicle): keep the heading
    assert velocity_command((0.0, 0.0), 1.0, (0.3, 0.0), fallback_heading=0.7) == (0.7, 1.0)
    # zero speed relative to the ROV: stem the drift exactly
    psi, u = velocity_command((1.0, 0.0), 0.0, (-0.3, 0.0), frame="rov")
    assert math.isclose(u, 0.3) and math.isclose(psi, 0.0, abs_tol=1e-12)
    # surge clipped to the vehicle's envelope, never negative
    assert velocity_command((1.0, 0.0), 5.0, (0.0, 0.0), max_surge=2.0)[1] == 2.0
    assert velocity_command((1.0, 0.0), 0.2, (0.5, 0.0), compensate_drift=False)[1] == 0.0
    with pytest.raises(ValueError):
        velocity_command((1.0, 0.0), 1.0, (0.0, 0.0), frame="earth")


def test_turn_away_heading_turns_the_long_way_only_when_the_short_way_faces_the_rov():
    # LAUV at (10, 10) heading +x; ROV (origin) to port; the goal straight behind to port
    pos = (10.0, 10.0)
    desired = math.radians(-170.0)          # short way: to port, towards the ROV
    cmd = turn_away_heading(0.0, desired, pos)
    assert math.isclose(cmd, math.pi / 2)    # a quarter turn to starboard instead
    # the short way is already away from the ROV: unchanged
    assert turn_away_heading(0.0, math.radians(170.0), pos) == math.radians(170.0)
    # small turns are never changed
    assert turn_away_heading(0.0, -0.5, pos) == -0.5


class _Fixed:
    """A stub maneuver that is done after n calls."""

    signal_names = ("k",)

    def __init__(self, name, n):
        self.name, self.n, self.calls = name, n, 0

    def reset(self):
        self.calls = 0

    def references(self, ctx):
        self.calls += 1
        return ManeuverOutput(References(surge=1.0), self.calls >= self.n, {"k": self.calls})


def test_chain_advances_on_done_and_reports_done_only_at_the_end():
    a, b = _Fixed("a", 2), _Fixed("b", 3)
    chain = ManeuverChain([a, b])
    assert isinstance(chain, Maneuver) and isinstance(a, Maneuver)
    ctx = context(np.zeros(6), np.zeros(6), [5, 0, 0, 0, 0, 0], np.zeros(6))
    outs = [chain.references(ctx) for _ in range(5)]
    assert [o.signals["stage"] for o in outs] == [0, 1, 1, 1, 1]
    assert [o.done for o in outs] == [False, False, False, True, True]
    assert chain.signal_names == ("stage", "k")
    chain.reset()
    assert chain.stage == 0 and a.calls == 0


def test_controller_signals_stay_aligned_with_time():
    from hybridverify.control import make_maneuver
    chain = ManeuverChain([make_maneuver("move_away"),
                           make_maneuver("los", {"waypoints": [[-30.0, 0.0]]})])
    r = run(chain, auv=(-3.0, 0.0, 0.0, math.pi), duration=8.0)
    for key, values in r.trace.signals.items():
        assert len(values) == len(r.t), key
    # NaN where the active maneuver does not define a signal
    stage = r.signal("stage")
    assert np.all(np.isnan(r.signal("waypoint_index")[stage == 0]))
    assert np.all(np.isfinite(r.signal("waypoint_index")[stage == 1]))


def test_of_fields_is_the_dataclass_made_the_plain_way():
    """ManeuverContext.of_fields (one context per control sample, without the frozen
    dataclass's per-field setattr) gives the object ManeuverContext(**fields) gives; with a
    field missing or unknown it is the plain constructor (defaults, TypeError)."""
    import dataclasses

    import numpy as np
    import pytest

    from hybridverify.control.maneuver import ManeuverContext

    rng = np.random.default_rng(0)
    values = {f.name: rng.normal(size=6) for f in dataclasses.fields(ManeuverContext)}
    values.update(t=1.25, plan=None, cone=None, tube=None)
    fast, plain = ManeuverContext.of_fields(**values), ManeuverContext(**values)
    for f in dataclasses.fields(ManeuverContext):
        assert getattr(fast, f.name) is getattr(plain, f.name)
    assert fast.psi == plain.psi and np.array_equal(fast.xy, plain.xy)
    with pytest.raises(dataclasses.FrozenInstanceError):
        fast.t = 2.0
    short = {k: v for k, v in values.items() if k != "tube"}
    assert ManeuverContext.of_fields(**short).tube is None          # the default
    with pytest.raises(TypeError):
        ManeuverContext.of_fields(**values, extra=1.0)
