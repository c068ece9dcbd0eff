"""The runner: every task gives one row; raising, hanging and crashing runs become rows."""

import pytest

import search_faults
from hybridverify.search import runner
from hybridverify.search.runner import ERROR_OUTCOMES, call, run_tasks

TASKS = [("ok", 1), ("raise", 2), ("hang", 3), ("exit", 4), ("ok", 5)]


def test_failing_runs_become_rows_in_task_order():
    seen = []
    rows = run_tasks(search_faults.act, TASKS, jobs=2, timeout=0.5, on_row=seen.append,
                     tag=lambda t: {"task": t[0], "n": t[1]})
    assert [(r["task"], r["n"]) for r in rows] == [(w, v) for w, v in TASKS]
    assert [r["outcome"] for r in rows] == ["done", "error", "timeout", "crashed", "done"]
    assert rows[0]["value"] == 2 and rows[4]["value"] == 10 and rows[0]["error"] == ""
    assert "ValueError: bad value 2 at search_faults.py:" in rows[1]["error"]
    assert "time limit of 0.5 s" in rows[2]["error"]
    assert "worker process died" in rows[3]["error"]
    for r in rows[1:4]:
        assert r["outcome"] in ERROR_OUTCOMES and r["verdict"] == "unknown"
    assert all("wall_time" in r and "cpu_time" in r for r in rows if r["outcome"] != "crashed")
    assert sorted(seen, key=lambda r: r["n"]) == rows          # on_row saw every row once


def test_call_in_process_never_raises_for_a_failing_run():
    assert call(search_faults.act, ("ok", 4))["value"] == 8
    assert call(search_faults.act, ("raise", 1))["outcome"] == "error"
    assert call(search_faults.act, ("hang", 1), timeout=0.2)["outcome"] == "timeout"
    # a guarded call inside a guarded call: the outer limit governs and records the timeout
    nested = call(lambda t: call(search_faults.act, t, timeout=None), ("hang", 1), timeout=0.2)
    assert nested["outcome"] == "timeout"


def test_ctrl_c_closes_the_executor_the_runner_opened(monkeypatch):
    closed = []
    real = runner.open_executor

    def spy(*args, **kwargs):
        pool = real(*args, **kwargs)
        close = pool.close

        def recorded(cancel=False):
            closed.append(cancel)
            close(cancel=cancel)
        pool.close = recorded
        return pool
    monkeypatch.setattr(runner, "open_executor", spy)

    def interrupt(row):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run_tasks(search_faults.act, [("ok", 1), ("ok", 2)], jobs=1, on_row=interrupt)
    assert closed == [True]


def test_no_tasks_open_no_executor(monkeypatch):
    monkeypatch.setattr(runner, "open_executor", None)
    assert run_tasks(search_faults.act, []) == []


def test_run_tasks_runs_the_check_layers_run_task_in_order():
    """The function both campaign and check run: tagged rows, one per task, on the pool."""
    from types import SimpleNamespace

    from hybridverify.check.run_task import RunTask, run_task
    inputs = SimpleNamespace(data={"auv_position": [-45.0, 1.0, 0.0]}, events=(), factors={})
    tasks = [RunTask.for_inputs("problem3", 1, f"k{i}", i, "envelope", inputs) for i in range(2)]
    tasks.append(RunTask("problem3", 1, "bad", 2, "envelope", {"auv_position": "here"}))
    rows = run_tasks(run_task, tasks, jobs=2, timeout=60.0, tag=RunTask.tag)
    assert [r["run"] for r in rows] == ["k0", "k1", "bad"]
    assert [r["outcome"] for r in rows] == ["docked", "docked", "error"]
    assert rows[0]["m_docked"] == rows[1]["m_docked"] and rows[0]["v_docked"] == "holds"
