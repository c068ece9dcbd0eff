"""Sliding and reaching conditions (2.69)-(2.70) on the 6-DOF model."""

import numpy as np
import pytest

from hybridverify.certificates import sliding as sl
from hybridverify.certificates.cover import CoverSettings, cell_bounds
from hybridverify.control.autopilot import References
from hybridverify.errors import InputError


@pytest.fixture(scope="module")
def trim(autopilot):
    return sl.trim_state(autopilot)


@pytest.fixture(scope="module")
def steering(autopilot, trim):
    box = sl.box_around(trim, sl.STEERING_BOX)
    return sl.check_sliding_condition(autopilot, "steering", box, eta_c=0.002)


def _float_sdot(autopilot, surface, point):
    """ds/dt through the float model: the autopilot laws and LAUV.derivatives."""
    eta = [point[n] for n in ("x", "y", "z", "phi", "theta", "psi")]
    nu = [point[n] for n in ("u", "v", "w", "p", "q", "r")]
    refs = References(psi=0.0, depth=0.0, surge=1.5)
    inputs, sig = autopilot.inputs(eta, nu, refs)
    ed, nd = autopilot.vehicle.derivatives(eta, nu, [float(x) for x in inputs],
                                           [point["ucx"], point["vcy"], point["wcz"]])
    d = autopilot.steering if surface == "steering" else autopilot.diving
    rates = [nd[1], nd[5], ed[5]] if surface == "steering" else [nd[2], nd[4], ed[4], ed[2]]
    key = "s_steer" if surface == "steering" else "s_dive"
    return float(sig[key]), float(np.dot(d.k, rates))


def test_trim_is_a_closed_loop_equilibrium(autopilot, trim):
    eta = [trim[n] for n in ("x", "y", "z", "phi", "theta", "psi")]
    nu = [trim[n] for n in ("u", "v", "w", "p", "q", "r")]
    inputs, _ = autopilot.inputs(eta, nu, References(psi=0.0, depth=0.0, surge=1.5))
    ed, nd = autopilot.vehicle.derivatives(eta, nu, [float(x) for x in inputs])
    assert np.abs(nd).max() < 1e-9 and np.abs(ed[2:]).max() < 1e-9
    # the propeller's roll torque trims the vehicle at about -0.22 rad of roll
    assert trim["phi"] == pytest.approx(-0.219, abs=2e-3)


@pytest.mark.parametrize("surface", ["steering", "diving"])
def test_symbolic_surface_model_matches_the_float_model(autopilot, trim, surface):
    hw = sl.STEERING_BOX if surface == "steering" else sl.DIVING_BOX
    box = sl.box_around(trim, hw)
    model = sl.surface_model(autopilot, surface, box)
    rng = np.random.default_rng(5)
    lo, hi = np.array(box.lower), np.array(box.upper)
    pts = lo + (hi - lo) * rng.random((20, len(lo)))
    s, sd = model.values(pts)
    for i, x in enumerate(pts):
        point = {**model.pinned, **dict(zip(box.names, x))}
        s_f, sd_f = _float_sdot(autopilot, surface, point)
        assert s[i] == pytest.approx(s_f, abs=1e-12)
        assert sd[i] == pytest.approx(sd_f, abs=1e-12)


def test_default_boxes_hold(autopilot, trim, steering):
    assert steering.verdict.status == "holds"
    assert steering.cover.volume_fraction == 1.0
    assert steering.verdict.margin > 0
    diving = sl.check_sliding_condition(autopilot, "diving", sl.box_around(trim, sl.DIVING_BOX),
                                        eta_c=0.05)
    assert diving.verdict.status == "holds"


def test_certified_cells_satisfy_the_condition_at_dense_samples(autopilot, steering):
    """Empirical soundness: sample points of certified cells outside the layer."""
    cv = steering.cover
    model = sl.surface_model(autopilot, "steering", steering.box)
    rng = np.random.default_rng(11)
    pts = []
    for b, p, st in zip(cv.bases, cv.paths, cv.status):
        if st == "certified":
            lo, hi = cell_bounds(cv.lower, cv.upper, cv.grid, b, p)
            pts.append(lo + (hi - lo) * rng.random((200, len(lo))))
    pts = np.vstack(pts)
    s, sd = model.values(pts)
    out = np.abs(s) >= steering.phi
    assert out.sum() > 1000
    assert np.all(np.sign(s[out]) * sd[out] <= -steering.eta_c)


def test_refinement_budget_too_small_gives_unknown(autopilot, trim):
    box = sl.box_around(trim, sl.STEERING_BOX)
    res = sl.check_sliding_condition(autopilot, "steering", box, eta_c=0.002,
                                     settings=CoverSettings(max_depth=8))
    assert res.verdict.status == "unknown"
    assert 0.0 < res.verdict.details["covered_fraction"] < 1.0
    assert "%" in res.verdict.reason


def test_box_too_large_is_not_holds(autopilot, trim):
    hw = {"u": 0.3, "v": 0.3, "r": 0.3, "psi": 1.5, "phi": 0.2, "p": 0.5}
    res = sl.check_sliding_condition(autopilot, "steering", sl.box_around(trim, hw),
                                     eta_c=0.002, settings=CoverSettings(max_cells=3000))
    assert res.verdict.status == "violated"
    if res.verdict.status == "violated":
        ce = res.verdict.details["counterexample"]
        point = {**res.pinned, **ce["state"]}
        s, sd = _float_sdot(autopilot, "steering", point)
        assert abs(s) >= res.phi and np.sign(s) * sd > -res.eta_c


def test_bad_boxes_are_input_errors(autopilot):
    with pytest.raises(InputError):
        sl.StateBox({"speed": (0.0, 1.0)})
    with pytest.raises(InputError):
        sl.StateBox({"u": (1.0, 1.0)})
    with pytest.raises(InputError):
        sl.StateBox({"u": (1.0, 2.0)}, fixed={"u": 1.5})
    with pytest.raises(InputError):
        sl.check_sliding_condition(autopilot, "steering", sl.StateBox({"u": (1.4, 1.6)}),
                                   eta_c=-1.0)


# -- reaching time (2.70) ------------------------------------------------------------------

def test_reaching_time_holds_on_an_ideal_trace():
    t = np.linspace(0, 10, 1001)
    s = np.maximum(2.0 - 0.5 * t, 0.1)           # d|s|/dt = -0.5 until the layer
    v = sl.check_reaching_time(t, s, eta=0.4, phi=0.2)
    assert v.status == "holds"
    assert v.details["t_reach"] == pytest.approx(3.6, abs=1e-9)   # |s| = 0.2 at t = 3.6
    assert v.margin == pytest.approx((2.0 - 0.2) / 0.4 - 3.6)


def test_reaching_time_violated_when_slower_than_the_bound():
    t = np.linspace(0, 20, 201)
    s = -2.0 * np.exp(-0.1 * t)
    v = sl.check_reaching_time(t, s, eta=0.5)
    assert v.status == "violated" and v.margin < 0


def test_reaching_time_unknown_when_the_trace_is_short():
    t = np.linspace(0, 1, 11)
    v = sl.check_reaching_time(t, 2.0 - 0.1 * t, eta=0.5, phi=0.1)
    assert v.status == "unknown" and v.margin is None


def test_reaching_time_rejects_bad_series():
    with pytest.raises(InputError):
        sl.check_reaching_time([0, 1], [1.0], eta=1.0)
    with pytest.raises(InputError):
        sl.check_reaching_time([0, 0], [1.0, 1.0], eta=1.0)
    with pytest.raises(InputError):
        sl.check_reaching_time([0, 1], [1.0, np.nan], eta=1.0)
