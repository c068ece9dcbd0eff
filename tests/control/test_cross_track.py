"""Follow track: the cross-track sliding-mode law (5.16)-(5.29) and its settled signs."""

import math

import numpy as np
import pytest

from hybridverify.control.cross_track import (CrossTrackGains, FollowTrackManeuver,
                                              FollowTrackParams, YawModel, cross_track_error,
                                              cross_track_heading_error, cross_track_rudder,
                                              cross_track_surface, sideslip, track_angle,
                                              yaw_model)
from hybridverify.control.planning import Waypoint
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.linear import steering_subsystem

from maneuver_sim import first_done, run

GAINS = CrossTrackGains()
MODEL = yaw_model(LAUV(), 1.5)


def test_cross_track_error_is_positive_to_port_of_the_track():
    # track along +x through (10, 0): starboard is +y
    assert math.isclose(cross_track_error((0, 1), (10, 0), 0.0), -1.0)
    assert math.isclose(cross_track_error((0, -2), (10, 0), 0.0), 2.0)
    rng = np.random.default_rng(0)
    for _ in range(20):
        p, wp = rng.normal(0, 20, 2), rng.normal(0, 20, 2)
        trk = rng.uniform(-math.pi, math.pi)
        n_starboard = np.array([-math.sin(trk), math.cos(trk)])
        assert math.isclose(cross_track_error(p, wp, trk), -float((p - wp) @ n_starboard),
                            abs_tol=1e-9)
    assert cross_track_error((3, 3), (3, 3), 1.0) == 0.0       # waypoint on the vehicle


def test_eps_dot_is_minus_u_sin_psi_cte():
    """The settled sign: eps' = -U sin(psi_cte) (the thesis prints +U sin psi_cte)."""
    rng = np.random.default_rng(1)
    for _ in range(20):
        p, wp = rng.normal(0, 20, 2), rng.normal(0, 20, 2)
        trk = rng.uniform(-math.pi, math.pi)
        psi = rng.uniform(-math.pi, math.pi)
        u, v = 1.5, rng.normal(0, 0.3)
        c, s = math.cos(psi), math.sin(psi)
        vel = np.array([u * c - v * s, u * s + v * c])
        h = 1e-6
        fd = (cross_track_error(p + h * vel, wp, trk)
              - cross_track_error(p - h * vel, wp, trk)) / (2 * h)
        cte = cross_track_heading_error(psi, trk, sideslip(u, v))
        assert math.isclose(fd, -math.hypot(u, v) * math.sin(cte), abs_tol=1e-6)


def _sigma_rate(eps, cte, r, v, U, delta, model):
    """sigma' along eps' = -U sin(cte), cte' = r, r' = a1 r + a2 v + b delta (v, U frozen)."""
    h = 1e-6
    r_dot = model.a1 * r + model.a2 * v + model.b * delta
    s = lambda k: cross_track_surface(eps + k * (-U * math.sin(cte)), cte + k * r,
                                      r + k * r_dot, U, GAINS.lambda1, GAINS.lambda2)
    return (s(h) - s(-h)) / (2 * h)


def test_rudder_law_imposes_the_reaching_law_on_the_design_model():
    """sigma' = -eta tanh(sigma/phi) (5.23) with the rudder of (5.28)* (settled signs)."""
    rng = np.random.default_rng(2)
    for _ in range(50):
        eps, cte = rng.normal(0, 3), rng.uniform(-1.4, 1.4)
        r, v, U = rng.normal(0, 0.2), rng.normal(0, 0.2), rng.uniform(0.5, 2.0)
        delta, sigma = cross_track_rudder(eps, cte, r, v, U, MODEL, GAINS)
        assert math.isclose(_sigma_rate(eps, cte, r, v, U, delta, MODEL),
                            -GAINS.eta * math.tanh(sigma / GAINS.phi), rel_tol=1e-5,
                            abs_tol=1e-7)


def _printed_law(eps, cte, r, v, U, model, g):
    """(5.28)-(5.29) exactly as printed."""
    c, s = math.cos(cte), math.sin(cte)
    sigma = -U * r * c + g.lambda1 * U * s + g.lambda2 * eps
    bracket = (U * (model.a1 * r + model.a2 * v) * c + U * r * r * s + g.lambda1 * U * r * c
               - g.lambda2 * U * s - g.eta * math.tanh(sigma / g.phi))
    return -bracket / (U * model.b * c), sigma


def test_printed_law_does_not_impose_the_reaching_law_with_its_own_definitions():
    """Documents why the signs were changed: with (5.17), (5.20)-(5.21) as printed, the
    printed (5.28) misses sigma' = -eta tanh(sigma/phi) by a wide margin."""
    worst = 0.0
    rng = np.random.default_rng(4)
    for _ in range(20):
        eps, cte = rng.normal(0, 3), rng.uniform(-1.2, 1.2)
        r, v, U = rng.normal(0, 0.2), rng.normal(0, 0.2), rng.uniform(0.5, 2.0)
        delta, sigma_p = _printed_law(eps, cte, r, v, U, MODEL, GAINS)
        # the printed surface's own rate along the true kinematics
        h = 1e-6
        r_dot = MODEL.a1 * r + MODEL.a2 * v + MODEL.b * delta
        sp = lambda k: (-U * (r + k * r_dot) * math.cos(cte + k * r)
                        + GAINS.lambda1 * U * math.sin(cte + k * r)
                        + GAINS.lambda2 * (eps + k * (-U * math.sin(cte))))
        rate = (sp(h) - sp(-h)) / (2 * h)
        worst = max(worst, abs(rate + GAINS.eta * math.tanh(sigma_p / GAINS.phi)))
    assert worst > 0.1


def test_zero_command_where_the_law_is_undefined():
    assert cross_track_rudder(1.0, math.pi / 2, 0.1, 0.0, 1.5, MODEL)[0] == 0.0
    assert cross_track_rudder(1.0, -math.pi / 2, 0.1, 0.0, 1.5, MODEL)[0] == 0.0
    d, s = cross_track_rudder(1.0, 0.3, 0.0, 0.0, 0.0, MODEL)          # zero speed
    assert d == 0.0 and math.isfinite(s)
    d, _ = cross_track_rudder(1.0, 0.3, 0.0, 0.0, 1.0, yaw_model(LAUV(), 0.0))  # b = 0
    assert d == 0.0


def test_heading_error_wraps_at_180_degrees():
    assert cross_track_heading_error(math.pi, 0.0, 0.0) == -math.pi
    assert cross_track_heading_error(0.0, math.pi, 0.0) == -math.pi
    assert math.isclose(cross_track_heading_error(3.0, -3.0, 0.1), 6.1 - 2 * math.pi)
    # pointing back along the track: the law stays finite (cos = -1)
    d, s = cross_track_rudder(0.5, math.pi - 1e-3, 0.0, 0.0, 1.5, MODEL)
    assert math.isfinite(d) and math.isfinite(s)


def test_sideslip_and_track_angle():
    assert sideslip(0.0, 0.0) == 0.0
    assert math.isclose(sideslip(1.0, 1.0), math.pi / 4)
    assert math.isclose(sideslip(-1.0, 0.0), math.pi)               # pushed backwards
    assert math.isclose(track_angle((0, 0), (0, 5)), math.pi / 2)
    with pytest.raises(ValueError):
        track_angle((1, 1), (1, 1))


def test_yaw_model_comes_from_the_vehicle_with_our_rudder_sign():
    lauv = LAUV()
    for U in (0.6, 1.0, 1.5):
        sub = steering_subsystem(lauv, U)
        m = yaw_model(lauv, U)
        assert (m.a1, m.a2, m.b) == (sub.A[1, 1], sub.A[1, 0], sub.B[1, 0])
        assert m.b < 0                       # positive rudder -> r' < 0 (turn to port)
        assert m.a1 < 0                      # yaw is damped
        assert math.isclose(m.b, lauv.N_uudr * U * U / lauv.m66)
    # a perturbed vehicle gives a different design model
    assert yaw_model(lauv.scaled({"N_uudr": 1.2}), 1.5).b != yaw_model(lauv, 1.5).b


def _straight_track(current, rov_surge=0.0, sideslip_mode="rov_frame", y0=0.0, psi0=0.0,
                    surge0=1.5):
    params = FollowTrackParams(waypoints=(Waypoint(-60.0, 0.0), Waypoint(-10.0, 0.0)),
                               sideslip=sideslip_mode, surge=1.2, watch_radius=0.5)
    r = run(FollowTrackManeuver(params), auv=(-60.0, y0, 0.0, psi0), surge0=surge0,
            rov_surge=rov_surge, current=current, duration=70.0)
    end = first_done(r)
    assert end is not None, "the track's end was never reached"
    return r, r.signal("cross_track_error")[:end], r.t[:end]


def settle_time(t, err, band):
    """First time after which |err| < band for the rest of the record (None if never)."""
    out = np.nonzero(np.abs(err) >= band)[0]
    if len(out) == 0:
        return t[0]
    if out[-1] == len(err) - 1:
        return None
    return t[out[-1] + 1]


@pytest.mark.parametrize("rov_surge", [0.0, 0.3])
@pytest.mark.parametrize("vcy", [0.3, -0.3])
def test_50_m_track_with_cross_current_error_falls_below_20_cm_and_stays(rov_surge, vcy):
    r, err, t = _straight_track((0.0, vcy, 0.0), rov_surge=rov_surge)
    ts = settle_time(t, err, 0.2)
    assert ts is not None and ts < 20.0
    assert abs(err[-1]) < 0.05
    assert np.nanmax(np.abs(r.trace.inputs[:, 1])) <= LAUV().fin_limit + 1e-12


def test_water_sideslip_settles_off_track_by_lambda1_vc_over_lambda2():
    """The thesis' literal side slip: the steady offset the docs explain (k = lambda1/lambda2
    in (5.11) cancels it)."""
    r, err, t = _straight_track((0.0, 0.3, 0.0), sideslip_mode="water")
    predicted = -GAINS.lambda1 * 0.3 / GAINS.lambda2          # downstream = starboard = eps < 0
    assert abs(err[-1] - predicted) < 0.15 * abs(predicted)


def test_recovers_from_a_start_square_to_the_track_and_from_rest():
    r, err, t = _straight_track((0.0, 0.3, 0.0), psi0=math.pi / 2)
    assert r.signal("captured")[0] == 0.0 and r.signal("captured")[-1] == 1.0
    assert abs(err[-1]) < 0.2
    r, err, t = _straight_track((0.0, 0.0, 0.0), y0=3.0, surge0=0.0)
    assert abs(err[-1]) < 0.2 and np.all(np.isfinite(r.trace.inputs))


def test_waypoint_on_the_vehicle_and_single_waypoint_track():
    from hybridverify.control.maneuver import ManeuverContext
    m = FollowTrackManeuver(FollowTrackParams(waypoints=(Waypoint(-25.0, 5.0),)))  # ROV frame
    ctx = ManeuverContext.from_vehicles(0.0, [5.0, 5.0, 0, 0, 0, 0], [1.5, 0, 0, 0, 0, 0],
                                        [30, 0, 0, 0, 0, 0], np.zeros(6))
    out = m.references(ctx)
    assert out.done and out.signals["cross_track_error"] == 0.0


def test_gains_must_be_positive():
    with pytest.raises(ValueError):
        CrossTrackGains(lambda1=0.0)
    with pytest.raises(ValueError):
        FollowTrackParams(phi=-1.0)
    assert YawModel(1.0, 2.0, 3.0).b == 3.0
