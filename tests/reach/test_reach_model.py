"""The docking reach model (5.5)-(5.8): coefficients from the vehicle, signs, currents."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.reach import load_spec
from hybridverify.reach.dynamics import DockingModel, steady_turn_rate
from hybridverify.reach.strategy import ChainStrategy, TrackingPolicy
from hybridverify.vehicles import LAUV, steering_rate_model


def test_coefficients_come_from_the_vehicle():
    m = DockingModel.from_spec(load_spec("docking"))
    assert (m.a, m.c, m.b) == steering_rate_model(LAUV(), 1.0)
    assert m.b < 0 and m.a < 0


def test_positive_rudder_turns_to_port_and_current_adds():
    m = DockingModel.from_spec(load_spec("docking"))
    s = np.array([-1.0, 0.0, 0.0, 0.0])
    assert m.rhs(s, 0.1, np.zeros(2))[3] < 0          # r' < 0: port
    base = m.rhs(s, 0.0, np.zeros(2))
    assert base[0] == pytest.approx(m.U - m.u_rov)    # closing speed 0.7 m/s
    shifted = m.rhs(s, 0.0, np.array([0.05, -0.07]))
    assert shifted[:2] - base[:2] == pytest.approx([0.05, -0.07])
    assert shifted[2:] == pytest.approx(base[2:])     # current enters additively in (5.5)-(5.6)


def test_steady_turn_rate_is_an_equilibrium_of_5_8():
    a, c, b = steering_rate_model(LAUV(), 1.0)
    d = LAUV().fin_limit
    r = steady_turn_rate(a, c, b, d)
    assert a * r + c * abs(r) * r + b * (-d) == pytest.approx(0.0, abs=1e-12)
    assert r > 0


@pytest.mark.parametrize("name", ["docking", "docking_lateral04", "docking_kinematic"])
def test_law_makes_the_lateral_chain_exactly_linear(name):
    """Without saturation and disturbance, xi(s) = e^{As} xi0 under the law (strategy.py)."""
    from scipy.integrate import solve_ivp
    from scipy.linalg import expm
    m = DockingModel.from_spec(load_spec(name))
    st = ChainStrategy.from_poles(m, (-0.5, -0.8, -1.2)[: 3 if m.n == 4 else 2])
    s0 = np.array([-2.0, 0.2, 0.05, 0.01][: m.n])
    pol = TrackingPolicy.plain(st)
    sol = solve_ivp(lambda t, s: m.rhs(s, pol.control(s, t, saturate=False), np.zeros(2)),
                    (0, 3.0), s0, rtol=1e-10, atol=1e-12, dense_output=True)
    for t in (0.5, 1.5, 3.0):
        xi = st.xi(sol.sol(t))
        assert xi == pytest.approx(expm(st.A * t) @ st.xi(s0), abs=1e-7)


def test_tracking_policy_follows_its_reference():
    """The reference of a transfer is a feasible motion: tracking it leaves zero error."""
    from scipy.integrate import solve_ivp
    from hybridverify.reach.reference import RestToRest
    m = DockingModel.from_spec(load_spec("docking"))
    st = ChainStrategy.from_poles(m, (-0.5, -0.8, -1.2))
    s0 = np.array([-3.0, 0.4, 0.0, 0.0])
    pol = TrackingPolicy.transfer(st, s0, 7.0)
    R = RestToRest(3, 7.0)
    c = R.coefficients(st.xi(s0)[None])
    sol = solve_ivp(lambda t, s: m.rhs(s, pol.control(s, t, saturate=False), np.zeros(2)),
                    (0, 4.0), s0, rtol=1e-10, atol=1e-12, dense_output=True)
    for t in (1.0, 2.5, 4.0):
        ref = [R.evaluate(c, t, q)[0] for q in range(3)]
        assert st.xi(sol.sol(t)) == pytest.approx(ref, abs=1e-7)
