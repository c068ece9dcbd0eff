"""The compiled per-sample path agrees with the reference Python step (sim/sample_step.py).

The compiled functions are the model's equations on symbols; these tests evaluate both paths
on random states, inputs and references, so the compiled path cannot silently diverge from
the model, and check that deferred quantity columns equal the point-by-point query.
"""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from hybridverify.automata.executor import Executor
from hybridverify.automata.trace import LazyColumns
from hybridverify.check.run import load_problem
from hybridverify.control.autopilot import References
from hybridverify.control.maneuver import ManeuverContext
from hybridverify.control.roundabout import zone_flags
from hybridverify.control.rov_control import ROVController, ROVMotion
from hybridverify.sim.docking_system import DockingSystem
from hybridverify.sim.plant import Current, Plant
from hybridverify.sim.sample_step import CompiledSample, deferred_columns, sample_reads
from hybridverify.vehicles.kinematics import J1, to_rov_frame, wrap_angle

TOL = 1e-9


@pytest.fixture(scope="module")
def problem3():
    return load_problem("problem3")


@pytest.fixture(scope="module")
def compiled():
    plant = Plant()
    from hybridverify.control.autopilot import LAUVAutopilot
    return CompiledSample(LAUVAutopilot(plant.lauv), plant, plant.rov, 0.5)


def random_state(rng: np.random.Generator) -> np.ndarray:
    x = np.zeros(24)
    x[0:3] = rng.uniform(-40, 40, 3)
    x[3:5] = rng.uniform(-0.3, 0.3, 2)
    x[5] = rng.uniform(-math.pi, math.pi)
    x[6] = rng.uniform(0.0, 2.0)
    x[7:12] = rng.uniform(-0.3, 0.3, 5)
    x[12:15] = rng.uniform(-5, 5, 3)
    x[15:17] = rng.uniform(-0.1, 0.1, 2)
    x[17] = rng.uniform(-math.pi, math.pi)
    x[18:24] = rng.uniform(-0.5, 0.5, 6)
    return x


def test_frames_agree_with_the_python_kinematics(compiled):
    rng = np.random.default_rng(1)
    for _ in range(50):
        x = random_state(rng)
        cur = rng.uniform(-0.8, 0.8, 3)
        ctx = ManeuverContext.from_state(0.0, x, cur)
        f = compiled.frames(x, cur, 0.0)
        np.testing.assert_allclose(f.pose, to_rov_frame(x[0:6], x[12:18]), atol=TOL, rtol=0)
        np.testing.assert_allclose(f.pose, ctx.pose, atol=TOL, rtol=0)
        np.testing.assert_allclose(f.velocity, ctx.velocity, atol=TOL, rtol=0)
        np.testing.assert_allclose(f.drift, ctx.drift, atol=TOL, rtol=0)
        np.testing.assert_allclose(f.current_rov, ctx.current_rov, atol=TOL, rtol=0)
        R_rov, R_auv = J1(x[15:18]), J1(x[3:6])
        np.testing.assert_allclose(f.v_rel, R_rov.T @ (R_auv @ x[6:9] - R_rov @ x[18:21]),
                                   atol=TOL, rtol=0)
        np.testing.assert_allclose(f.axis, R_rov.T @ R_auv[:, 0], atol=TOL, rtol=0)


def test_the_hull_distance_agrees_with_the_python_body_distance(problem3, compiled):
    system = DockingSystem(problem3, compiled=False)
    rng = np.random.default_rng(5)
    half = 0.5 * compiled.plant.lauv.length
    L = compiled.plant.rov.size[0]
    for i in range(400):
        x = random_state(rng) * 0.1
        x[12:15] = 0.0
        # near and inside the body, in the bore and in front of it
        x[0:3] = [rng.uniform(-2.5, L + 1.0), rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)]
        if i % 4 == 0:
            x[1:3] = rng.uniform(-0.3, 0.3, 2)
        f = compiled.frames(x, np.zeros(3), float(i))
        axis, (px, py, pz) = f.axis, f.pose[:3]
        ref = min(system._body_distance(px + k * axis[0], py + k * axis[1], pz + k * axis[2], 0.5)
                  for k in (half, 0.0, -half))
        assert f.body == pytest.approx(ref, abs=TOL)


@pytest.mark.parametrize("mode", ["hold", "surge", "heading"])
def test_control_agrees_with_the_python_autopilots_and_rov_law(compiled, mode):
    rng = np.random.default_rng(2)
    motion = ROVMotion(mode=mode, surge=0.3, heading=0.4)
    rov_ctl = ROVController(compiled.plant.rov, motion)
    ap = compiled.autopilot
    for i in range(40):
        x = random_state(rng)
        cur = rng.uniform(-0.8, 0.8, 3)
        t = float(rng.uniform(0, 100))
        refs = References(psi=float(rng.uniform(-math.pi, math.pi)),
                          depth=float(rng.uniform(-3, 3)), surge=float(rng.uniform(0.2, 2.2)),
                          rudder=None if i % 3 else float(rng.uniform(-0.5, 0.5)),
                          psi_rate=float(rng.uniform(-0.2, 0.2)))
        u_auv, _ = ap.inputs(list(x[0:6]), list(x[6:12]), refs)
        u_rov = rov_ctl.thrust(t, x[12:18], x[18:24], cur)
        ref = np.concatenate([[float(v) for v in u_auv], u_rov])
        p_d, psi_d, v_d, r_d = motion.reference(t)
        got = compiled.control(x, refs, p_d, v_d, r_d, wrap_angle(psi_d - x[17]), cur)
        np.testing.assert_allclose(got, ref, atol=TOL, rtol=0)


def test_step_agrees_with_the_plant_interval(compiled):
    rng = np.random.default_rng(3)
    plant = compiled.plant
    for _ in range(20):
        x = random_state(rng)
        u = np.concatenate([rng.uniform(-20, 20, 1), rng.uniform(-0.35, 0.35, 2),
                            rng.uniform(-40, 40, 4), rng.uniform(-100, 100, 1)])
        cur = Current(lambda t: (0.2 + 0.01 * t, -0.1, 0.0))
        dt = float(rng.uniform(1e-4, 0.05))
        out = compiled.advance(x, u, cur, 3.0, dt)
        np.testing.assert_allclose(out, plant.advance(x, u, cur, 3.0, dt), atol=TOL, rtol=0)
        # the frames of the state reached come with it, equal to a fresh evaluation
        kept = compiled.frames(out, cur(3.0 + dt), 3.0 + dt)
        fresh = compiled._frames(out, cur(3.0 + dt), compiled._params)[0]
        np.testing.assert_allclose(np.concatenate([kept.pose, kept.velocity, kept.drift,
                                                   kept.current_rov, kept.v_rel, kept.axis,
                                                   [kept.body]]), fresh, atol=TOL, rtol=0)


def test_a_compiled_run_matches_the_reference_run(problem3):
    case = problem3.cases[0]
    fast = Executor(problem3, DockingSystem(problem3, compiled=True)).run(case, t_final=12.0)
    slow = Executor(problem3, DockingSystem(problem3, compiled=False)).run(case, t_final=12.0)
    assert fast.mode_sequence() == slow.mode_sequence()
    np.testing.assert_array_equal(fast.times, slow.times)
    np.testing.assert_allclose(fast.states, slow.states, atol=TOL, rtol=0)
    for name in slow.quantities:
        a = np.asarray(fast.quantities[name], float)
        b = np.asarray(slow.quantities[name], float)
        np.testing.assert_allclose(a, b, atol=TOL, rtol=0, err_msg=name)


class DiscTube:
    reach_radius = 30.0

    def inside(self, state, t=None, semantics=None):
        m = 3.0 - math.hypot(state[0], state[1]) + 0.1 * state[2]
        return m > 0, m

    def inside_many(self, states, times=None, semantics=None):
        s = np.asarray(states, float)
        m = 3.0 - np.hypot(s[:, 0], s[:, 1]) + 0.1 * s[:, 2]
        return m > 0, m


def test_deferred_columns_equal_the_point_queries():
    rng = np.random.default_rng(4)
    n = 300
    q = {"x_rel": rng.uniform(-40, 10, n), "y_rel": rng.uniform(-20, 20, n),
         "psi_rel": rng.uniform(-3, 3, n), "r": rng.uniform(-0.5, 0.5, n)}
    q["x_rel"][:5] = [-2.0, 0.0, -40.0, -20.0, 3.0]     # on the goal, at the dock, ...
    q["y_rel"][:5] = [0.0, 0.0, 0.0, 5.0, 0.0]
    q["dist_rov"] = np.hypot(q["x_rel"], q["y_rel"])
    goal = np.array([-40.0, 0.0])
    tube = DiscTube()
    cols = deferred_columns(q, tube, tube.reach_radius, goal, 5.0)
    for i in range(n):
        z = zone_flags([q["x_rel"][i], q["y_rel"][i]], goal, 5.0)
        assert cols["in_avoidance_zone"][i] == z["in_avoidance_zone"]
        assert cols["in_los_zone"][i] == z["in_los_zone"]
        if q["dist_rov"][i] <= tube.reach_radius:
            ins, m = tube.inside([q["x_rel"][i], q["y_rel"][i], q["psi_rel"][i], q["r"][i]])
        else:
            ins, m = False, tube.reach_radius - q["dist_rov"][i]
        assert cols["inside_brs"][i] == ins and cols["brs_margin"][i] == pytest.approx(m, abs=1e-12)
    none = deferred_columns(q, None, 0.0, goal, 5.0)
    assert not none["inside_brs"].any() and np.all(none["brs_margin"] == -1.0)


def test_modes_read_the_tube_only_where_a_guard_does():
    problem5 = load_problem("problem5")
    reads = sample_reads(problem5)
    # final_in_tube's guards read inside_brs: nothing deferred there
    assert "tube" not in reads["final_in_tube"]
    # approach reads the tube only through its abort-command edge, at the event instant
    assert "tube" in reads["approach"] and "zones" in reads["approach"]


def test_a_run_gives_the_deferred_columns_of_the_point_queries(problem3):
    case = problem3.cases[0]
    system = DockingSystem(problem3, compiled=True)
    trace = Executor(problem3, system).run(case, t_final=6.0)
    assert isinstance(trace.quantities, LazyColumns)
    for i in range(0, len(trace), 17):
        mode = problem3.modes[int(trace.mode_index[i])]
        full = system.quantities(mode, float(trace.times[i]), trace.states[i])
        for name in ("in_avoidance_zone", "in_los_zone", "inside_brs", "brs_margin"):
            assert trace.quantities[name][i] == pytest.approx(full[name], abs=1e-12), name


def test_lazy_columns_compute_once_and_pickle_as_values():
    calls = []

    def produce():
        calls.append(1)
        return {"a": np.arange(3.0), "b": np.ones(3)}

    cols = LazyColumns({"t": np.zeros(3)})
    cols.defer(("a", "b"), produce)
    assert list(cols) == ["t", "a", "b"] and "a" in cols and calls == []
    assert cols["b"][0] == 1.0 and cols["a"][2] == 2.0 and calls == [1]
    again = pickle.loads(pickle.dumps(cols))
    assert np.array_equal(again["a"], cols["a"]) and calls == [1]


def test_at_an_input_event_the_edges_read_every_quantity():
    problem5 = load_problem("problem5")
    from hybridverify.check.run import with_overrides

    class Spy(DockingSystem):
        full_at: list = []

        def quantities(self, mode, t, x):
            self.full_at.append(float(t))
            return super().quantities(mode, t, x)

    case = with_overrides(problem5.cases[1], None, [("abort_cmd", 30.0)])
    system = Spy(problem5)
    trace = Executor(problem5, system).run(case, t_final=31.0)
    assert trace.events and trace.events[0].time == pytest.approx(30.0)
    # the samples use the deferring path; the event instant asks for all quantities
    assert system.full_at and all(abs(t - 30.0) < 1e-9 for t in system.full_at)


@pytest.mark.parametrize("m", [1, 63, 64, 65, 200])
def test_the_compiled_plant_rates_are_the_casadi_ones(compiled, m):
    """CompiledSample.rates (the between-samples bounds' model evaluations) equals
    docking_rates.plant_rates, across the chunk edges."""
    from hybridverify.sim.docking_rates import plant_rates
    rng = np.random.default_rng(m)
    x = rng.normal(size=(m, 24)) * 0.5
    u = rng.normal(size=(m, 8))
    c = rng.normal(size=(m, 3)) * 0.3
    want = plant_rates(compiled.plant.rhs, x, u, c)
    np.testing.assert_allclose(compiled.rates(x, u, c), want, rtol=1e-12, atol=1e-12)
