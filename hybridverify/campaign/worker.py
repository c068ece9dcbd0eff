"""One campaign run, as executed in a worker process (local pool or Dask worker).

:func:`execute_task` loads the problem once per process, applies the run's case-data
overrides and hydrodynamic factors, computes the reach tube when the problem reads one (a
small per-process LRU, because every current gives its own tube), runs the closed loop with
:func:`hybridverify.check.run.run_case` and returns one flat results row.  It never raises for
a failing run: an exception becomes ``outcome = "error"`` with the message, and a run that
exceeds its time limit becomes ``outcome = "timeout"``.  The time limit uses SIGALRM, so it is
enforced where the run executes on a process's main thread (the local pool); on Dask's worker
threads the run is bounded by the automaton's ``t_final`` alone.
"""

from __future__ import annotations

import math
import signal
import threading
import time
import traceback
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridverify.verdicts import Status

#: Outcomes the campaign itself assigns (the closed loop gives docked, aborted, missed ...).
ERROR_OUTCOMES = ("error", "timeout", "crashed")

_PROBLEMS: dict[str, Any] = {}
_TUBES: OrderedDict[str, Any] = OrderedDict()
TUBE_LRU = 8


class RunTimeout(BaseException):
    """Raised by the alarm inside a run that exceeded its time limit.

    A BaseException, so that no ``except Exception`` inside the solver swallows it.
    """


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs for one run (picklable plain data)."""

    problem: str                      # built-in name or absolute path of the automaton file
    case: int | str                   # the base case
    key: str
    index: int
    phase: str                        # sample | falsify
    data: dict[str, Any]              # case-data overrides (Space.case_data)
    factors: dict[str, float] = field(default_factory=dict)
    timeout: float | None = None
    events: tuple[tuple[str, float], ...] = ()   # extra input events (name, time)


def worker_init() -> None:
    """Pool-worker initializer: leave Ctrl-C to the parent, which shuts the pool down."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):   # pragma: no cover - not on the main thread
        pass


def _problem(ref: str):
    from hybridverify.check.run import load_problem
    if ref not in _PROBLEMS:
        _PROBLEMS[ref] = load_problem(ref)
    return _PROBLEMS[ref]


def _tube(automaton, case):
    from hybridverify.check.tubes import needs_tube, spec_for_case
    from hybridverify.reach import compute_tube
    if not needs_tube(automaton):
        return None
    spec = spec_for_case(automaton, case)
    key = spec.digest()
    if key in _TUBES:
        _TUBES.move_to_end(key)
        return _TUBES[key]
    tube = compute_tube(spec, cache=False)
    _TUBES[key] = tube
    while len(_TUBES) > TUBE_LRU:
        _TUBES.popitem(last=False)
    return tube


def _finite(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _one_line(text: str, limit: int = 400) -> str:
    text = " | ".join(line.strip() for line in str(text).splitlines() if line.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def result_row(result) -> dict[str, Any]:
    """The flat metrics of a :class:`~hybridverify.check.results.CaseResult`."""
    dist = result.series.get("distance") if result.series else None
    closest = _finite(np.min(dist)) if dist is not None and len(dist) else None
    row: dict[str, Any] = {
        "outcome": result.outcome, "verdict": result.status,
        "dock_time": _finite(result.dock_time), "final_distance": _finite(result.final_distance),
        "offset_y": _finite(result.offset_y), "offset_z": _finite(result.offset_z),
        "min_dist_rov": _finite(result.min_dist_rov_before_final_approach),
        "closest_approach": closest, "duration": _finite(result.duration),
        "end_reason": result.end_reason, "modes": ">".join(result.modes),
    }
    for name, p in result.properties.items():
        row[f"v_{name}"] = p.status
        row[f"m_{name}"] = _finite(p.margin)
    return row


def execute_task(task: RunTask) -> dict[str, Any]:
    """Run one task and return its row (never raises for a failing run).

    The time limit is a *repeating* alarm: an exception raised from a signal handler can be
    swallowed by C code that converts arguments by trial (CasADi's typemaps do), so the alarm
    fires again every :data:`ALARM_REPEAT` seconds until the run is gone.
    """
    state = {"armed": False}
    try:
        return _execute(task, state)
    except RunTimeout:            # a late repeat of the alarm, after the run was judged
        state["armed"] = False
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        return {"run": task.key, "index": task.index, "phase": task.phase,
                "outcome": "timeout", "verdict": Status.UNKNOWN,
                "error": f"run exceeded its time limit of {task.timeout:g} s"}


ALARM_REPEAT = 0.05


def _execute(task: RunTask, state: dict) -> dict[str, Any]:
    t0 = time.perf_counter()
    c0 = time.process_time()
    row: dict[str, Any] = {"run": task.key, "index": task.index, "phase": task.phase}
    use_alarm = (task.timeout is not None and task.timeout > 0 and hasattr(signal, "setitimer")
                 and threading.current_thread() is threading.main_thread())
    old = None
    try:
        if use_alarm:
            def _alarm(signum, frame):
                if state["armed"]:
                    raise RunTimeout()
            old = signal.signal(signal.SIGALRM, _alarm)
            state["armed"] = True
            signal.setitimer(signal.ITIMER_REAL, float(task.timeout), ALARM_REPEAT)
        try:
            from hybridverify.check.run import run_case, select_cases, with_overrides
            automaton = _problem(task.problem)
            base = select_cases(automaton, task.case)[0]
            case = with_overrides(base, task.data, list(task.events) or None)
            lauv = None
            if task.factors:
                from hybridverify.vehicles import LAUV
                lauv = LAUV().scaled(dict(task.factors))
            result = run_case(automaton, case, tube=_tube(automaton, case), lauv=lauv)
            row.update(result_row(result))
            row["error"] = ""
        finally:
            state["armed"] = False
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0.0)
    except RunTimeout:
        row.update(outcome="timeout", verdict=Status.UNKNOWN,
                   error=f"run exceeded its time limit of {task.timeout:g} s")
    except Exception as exc:     # a failing run is a finding, not the end of the campaign
        where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        at = f" at {where.filename.rsplit('/', 1)[-1]}:{where.lineno}" if where else ""
        row.update(outcome="error", verdict=Status.UNKNOWN,
                   error=_one_line(f"{type(exc).__name__}: {exc}{at}"))
    finally:
        if old is not None:
            signal.signal(signal.SIGALRM, old)
    row["wall_time"] = time.perf_counter() - t0
    row["cpu_time"] = time.process_time() - c0      # all threads of the worker process
    return row
