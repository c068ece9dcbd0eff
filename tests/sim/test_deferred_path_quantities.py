"""The path predictions are computed only where a guard reads them, and their trace columns are
the point-by-point values (automata/executor_env.py, docs/simulation.md "Speed")."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hybridverify.sim.docking_system as docking_system
from hybridverify.automata.executor import Executor
from hybridverify.automata.executor_env import Deferred, Env
from hybridverify.check.run import load_problem
from hybridverify.sim.docking_system import PATH_QUANTITIES, DockingSystem


@pytest.fixture(scope="module")
def problem5():
    return load_problem("problem5")


def test_a_deferred_entry_is_computed_once_and_only_when_read():
    calls = []
    env = Env({"a": 1.0})
    env.deferred = {"b": Deferred(lambda: calls.append(1) or 2.0)}
    assert "b" not in env and env.get("b") is None and calls == []
    assert env["b"] == 2.0 and env["b"] == 2.0 and calls == [1]
    with pytest.raises(KeyError):
        env["c"]
    assert Deferred.known(3.0)() == 3.0


def test_guards_that_do_not_get_to_the_turns_do_not_predict_them(problem5, monkeypatch):
    calls = []
    real = docking_system.turning_circle_clearance

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(docking_system, "turning_circle_clearance", counting)
    system = DockingSystem(problem5)
    trace = Executor(problem5, system).run(problem5.cases[1], t_final=30.0)
    # approach reads the turns only behind `X_prop < min_final_thrust`, false in case 2
    assert set(trace.modes) == {"approach"} and calls == []
    column = trace.quantities["turn_clearance_port"]
    assert len(calls) == 2 * len(trace)        # the columns: both turns at every point
    for i in range(0, len(trace), 37):
        mode = problem5.modes[int(trace.mode_index[i])]
        eager = system.quantities(mode, float(trace.times[i]), trace.states[i])
        assert column[i] == eager["turn_clearance_port"]
        assert math.isnan(trace.quantities["los_path_clearance"][i])   # no guard reads it


def test_the_columns_keep_their_place_and_a_point_needs_no_column(problem5):
    system = DockingSystem(problem5)
    trace = Executor(problem5, system).run(problem5.cases[1], t_final=5.0)
    names = list(trace.quantities)
    at = names.index("delta_S")
    assert names[at + 1:at + 1 + len(PATH_QUANTITIES)] == list(PATH_QUANTITIES)
    point = trace.point(40)["quantities"]
    assert trace.quantities._pending.get("turn_clearance_port") is not None   # not computed
    assert list(point) == names
    assert point["turn_clearance_starboard"] == float(trace.quantities[
        "turn_clearance_starboard"][40])
    assert np.isnan(point["los_path_clearance"])


class _QueryOnly:
    """A tube that answers only the full query (no ``decide_inside``)."""

    def __init__(self, tube) -> None:
        self._tube = tube

    def __getattr__(self, name):
        if name == "decide_inside":
            raise AttributeError(name)
        return getattr(self._tube, name)


def test_the_tube_decision_gives_the_run_of_the_full_query(problem5):
    from hybridverify.check.tubes import tube_for_case
    case = problem5.cases[1]
    tube = tube_for_case(problem5, case)
    fast = Executor(problem5, DockingSystem(problem5, tube=tube)).run(case)
    full = Executor(problem5, DockingSystem(problem5, tube=_QueryOnly(tube))).run(case)
    assert "final_in_tube" in fast.modes and fast.final_mode == "docked"
    assert [(j.time, j.edge.name) for j in fast.jumps] == [(j.time, j.edge.name)
                                                            for j in full.jumps]
    assert np.array_equal(fast.states, full.states)
    assert np.array_equal(fast.quantities["brs_margin"], full.quantities["brs_margin"])
