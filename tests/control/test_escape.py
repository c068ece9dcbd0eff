"""Move away from the safety zone (5.30), section 5.13.1, and the abort escape, section 6.7.1."""

import math

import numpy as np

from hybridverify.control.escape import (AbortEscapeManeuver, AbortEscapeParams,
                                         MoveAwayManeuver, MoveAwayParams, escape_direction,
                                         radial_direction)
from hybridverify.control.maneuver import ManeuverContext

from maneuver_sim import first_done, run


def test_radial_direction_and_its_fallback():
    assert np.allclose(radial_direction((3.0, -4.0)), [0.6, -0.8])
    assert np.allclose(radial_direction((0.0, 0.0), fallback=math.pi / 2), [0.0, 1.0], atol=1e-12)


def test_escape_direction_uses_the_drift_only_where_it_helps():
    p = np.array([-6.0, 0.0])
    # no horizon: straight away (5.30)
    assert np.allclose(escape_direction(p, (0.0, 0.7), 0.0), [-1.0, 0.0])
    # a cross drift bends the escape downstream, and it still opens the distance
    d = escape_direction(p, (0.0, 0.7), 10.0)
    assert d[1] > 0.5 and float(d @ radial_direction(p)) > 0
    assert np.allclose(d, np.array([-6.0, 7.0]) / math.hypot(6, 7))
    # drift straight at the ROV is ignored, drift away from it is followed
    assert np.allclose(escape_direction(p, (0.5, 0.0), 10.0), [-1.0, 0.0])
    assert np.allclose(escape_direction(p, (-0.5, 0.0), 10.0), [-1.0, 0.0])
    # a drift with an inward part keeps only its cross part
    d = escape_direction(p, (0.5, 0.5), 10.0)
    assert np.allclose(d, np.array([-6.0, 5.0]) / math.hypot(6, 5))
    rng = np.random.default_rng(0)
    for _ in range(100):
        p, w = rng.normal(0, 10, 2), rng.normal(0, 1, 2)
        assert float(escape_direction(p, w, rng.uniform(0, 30)) @ radial_direction(p)) > 0


def test_move_away_leaves_the_safety_zone_p4_case_2():
    """P4 case 2: (-2, 1) heading at the ROV, ROV at 0.3 m/s, vcy = 0.3 m/s."""
    m = MoveAwayManeuver(MoveAwayParams())
    r = run(m, auv=(-2.0, 1.0, 0.0, 0.0), rov_surge=0.3, current=(0.0, 0.3, 0.0),
            duration=30.0)
    done = first_done(r)
    assert done is not None and r.t[done] < 15.0
    assert r.dist[done] >= 6.0
    # it passes beside the ROV hull (2.1 m x 1.6 m, wherever along x the dock puts it
    # relative to the frame origin: centred on it or ahead of it), never through it
    near = (r.rel[:done, 0] > -1.05 - 0.5) & (r.rel[:done, 0] < 2.1 + 0.5)
    assert near.any() and np.all(np.abs(r.rel[:done, 1][near]) > 0.8 + 0.1)


def test_move_away_at_the_rov_centre_and_at_zero_speed():
    m = MoveAwayManeuver()
    ctx = ManeuverContext.from_vehicles(0.0, [0, 0, 0, 0, 0, 0.5], np.zeros(6), np.zeros(6),
                                        np.zeros(6))
    out = m.references(ctx)
    assert not out.done and all(math.isfinite(v) for v in (out.references.psi,
                                                            out.references.surge))


def test_abort_escape_drives_away_p5_case_1_current():
    """Abort during the approach, 6 m from the ROV, heading at it, in the P5 case 1 current."""
    m = AbortEscapeManeuver(AbortEscapeParams())
    r = run(m, auv=(-6.0, -2.0, 0.0, 0.0), rov_surge=0.3, current=(-0.4, 0.7, 0.0),
            duration=60.0)
    done = first_done(r)
    assert done is not None and r.t[done] < 30.0
    assert r.dist.min() > 2.0
    # once turned onto the escape heading, the distance only grows
    psi_rel = r.trace.eta_auv[:, 5] - r.trace.eta_rov[:, 5]
    err = np.abs(np.angle(np.exp(1j * (psi_rel - r.signal("escape_heading")))))
    turned = int(np.argmax(err < np.radians(10)))
    assert turned > 0 and np.all(np.diff(r.dist[turned:done]) > 0)
    # the depth reference is the depth at the abort, held level with the ROV
    assert np.allclose(r.signal("depth_ref") - r.trace.eta_rov[:, 2], 0.0)


def test_abort_escape_at_rest_on_the_rov_and_heading_straight_at_it():
    m = AbortEscapeManeuver()
    for pos, psi in (((0.0, 0.0), 0.3), ((-6.0, 0.0), 0.0), ((8.0, 0.0), math.pi)):
        m.reset()
        ctx = ManeuverContext.from_vehicles(0.0, [pos[0], pos[1], 2.0, 0, 0, psi], np.zeros(6),
                                            [0, 0, 1.0, 0, 0, 0], [0.3, 0, 0, 0, 0, 0])
        out = m.references(ctx)
        assert not out.done
        assert math.isfinite(out.references.psi) and out.references.surge == 1.5
        assert math.isclose(out.references.depth, 2.0)       # the depth at the abort
        # astern of the ROV heading at it: the escape heading is 180 deg off the heading
        if pos == (-6.0, 0.0):
            assert math.isclose(abs(out.signals["escape_heading"]), math.pi)
