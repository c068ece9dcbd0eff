"""Matching condition (2.92) for the current, and the cross-track sliding condition."""

import numpy as np
import pytest

from hybridverify.certificates import matching as mt
from hybridverify.certificates import sliding as sl
from hybridverify.certificates.cover import CoverSettings
from hybridverify.certificates.crosstrack import CrossTrackGains
from hybridverify.errors import InputError


def test_rank_test_on_known_cases():
    B = np.array([[1.0], [2.0], [0.0]])
    assert mt.matching_condition(B, 3 * B).status == "holds"
    assert mt.matching_condition(B, np.zeros((3, 2))).status == "holds"
    v = mt.matching_condition(B, np.array([[0.0], [0.0], [1.0]]))
    assert v.status == "violated" and v.margin == pytest.approx(-1.0)
    assert v.details["structural_rank_BE"] > v.details["structural_rank_B"]
    # partly matched: the unmatched part is the component orthogonal to range(B)
    E = np.array([[1.0], [0.0], [0.0]])
    v = mt.matching_condition(B, E)
    resid = np.array(v.details["residual"]).ravel()
    assert resid == pytest.approx([0.8, -0.4, 0.0])
    assert v.margin == pytest.approx(-np.linalg.norm(resid))


def test_structural_rank():
    assert mt.structural_rank(np.array([[1.0, 0.0], [1.0, 0.0]])) == 1
    assert mt.structural_rank(np.array([[1.0, 1.0], [1.0, 1.0]])) == 2   # generic rank
    assert mt.structural_rank(np.zeros((3, 3))) == 0


def test_mismatched_shapes_are_input_errors():
    with pytest.raises(InputError):
        mt.matching_condition(np.ones((3, 1)), np.ones((2, 1)))


@pytest.fixture(scope="module")
def results():
    return mt.check_current_matching()


def test_current_enters_only_position_kinematics_in_relative_velocities(results):
    st = results["steering.relative"]
    assert st.status == "holds" and "vacuously" in st.reason     # v, r, psi see no current
    ct = results["crosstrack.relative"]
    E = np.array(ct.details["E"])
    assert ct.status == "violated"
    assert E[:3].tolist() == [[0.0] * 3] * 3 and E[3].tolist() == [0.0, 1.0, 0.0]   # eps' += Vcy
    dv = results["diving.relative"]
    assert dv.status == "violated"
    assert np.array(dv.details["E"])[3].tolist() == [0.0, 0.0, 1.0]                 # z' += Wcz


def test_ground_velocities_put_the_current_into_the_dynamics(results, autopilot):
    st = results["steering.ground"]
    E = np.array(st.details["E"])
    # E[:, Vcy] = -(d f / d v_r): the damping, lift and Coriolis terms acting on the sway
    lin = mt.current_linearization(autopilot.vehicle, "steering", 1.5)
    A_v = -E[:2, 1]
    sub = autopilot.steering
    assert np.sign(A_v).tolist() == np.sign(sub.A[:2, 0]).tolist()
    assert st.status == "violated" and -1.0 < st.margin < 0.0
    assert np.allclose(lin.B[:2, 0], np.array(st.details["B"])[:2, 0])


def test_crosstrack_slab_holds(autopilot):
    trim = sl.trim_state(autopilot)
    box = mt.crosstrack_slab(trim, 1, sl.CROSSTRACK_BOX, sigma_max=sl.CROSSTRACK_SIGMA_MAX)
    res = mt.check_crosstrack_sliding(autopilot, box, eta_c=0.01)
    assert res.verdict.status == "holds"
    model = mt.crosstrack_model(autopilot, box)
    pts = np.array(box.lower) + (np.array(box.upper) - np.array(box.lower)) * \
        np.random.default_rng(2).random((3000, len(box.names)))
    s, sd = model.values(pts)
    assert np.allclose(s, pts[:, 0], atol=1e-12)       # sigma is the first coordinate
    assert np.all(sd <= -0.01)


def test_crosstrack_strong_current_is_not_holds(autopilot):
    """The current is unmatched: a strong cross current beats the reaching rate eta."""
    trim = sl.trim_state(autopilot)
    hw = dict(sl.CROSSTRACK_BOX, vcy=1.5)
    box = mt.crosstrack_slab(trim, 1, hw, sigma_max=0.3)
    res = mt.check_crosstrack_sliding(autopilot, box, eta_c=0.01,
                                      settings=CoverSettings(max_cells=2000))
    assert res.verdict.status == "violated"


def test_crosstrack_box_must_bound_sigma(autopilot):
    with pytest.raises(InputError):
        mt.check_crosstrack_sliding(autopilot, sl.StateBox({"u": (1.4, 1.6), "v": (-0.1, 0.1),
                                                            "r": (-0.1, 0.1)}), eta_c=0.01)
    with pytest.raises(InputError):
        mt.crosstrack_slab(sl.trim_state(autopilot), 1, {"y": 1.0}, sigma_max=0.3,
                           gains=CrossTrackGains())
