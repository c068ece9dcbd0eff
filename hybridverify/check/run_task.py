"""One closed-loop run of a problem as plain picklable data, for a worker process.

:func:`run_task` is the function the search layer's runner (:func:`hybridverify.search.
runner.run_tasks`) executes on a local pool or a Dask worker, for a campaign and for the
envelope search of ``check`` alike (docs/architecture.md).  It loads the problem once per
process, applies the run's case-data overrides, input events and hydrodynamic factors
(:class:`RunTask`, :func:`hybridverify.check.run.case_for_inputs`), takes the reach tube of
its own current when the problem reads one (:func:`hybridverify.check.tubes.tube_for_case`,
the rule of ``simulate`` too, so a replay gives the run), runs the closed loop with
:func:`hybridverify.check.run.run_case` and returns one flat results row
(:func:`result_row`): the docking metrics and a ``v_<property>`` / ``m_<property>`` pair per
property.  It never raises for a failing run: an exception becomes ``outcome = "error"`` and a
run over ``task.timeout`` seconds ``outcome = "timeout"`` (the runner's rules,
:func:`hybridverify.search.runner.call`).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

# A worker runs one small problem at a time, one per core: BLAS threads only contend with
# the other workers (and OpenBLAS's spin in a tube's matrix exponentials costs more than the
# 3 x 3 solves themselves), and give the same floats.  Set before numpy is first imported in
# a worker's process (this module is the workers' preload), for the processes started after
# it in the parent (the pool's server, Dask's local workers); a value already set is kept.
for _threads in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_threads, "1")

import numpy as np  # noqa: E402

from hybridverify.check.run import case_for_inputs, load_problem, run_case, select_cases  # noqa: E402
from hybridverify.check.tubes import tube_for_case  # noqa: E402
from hybridverify.search.runner import call  # noqa: E402

_PROBLEMS: dict[str, Any] = {}

#: Modules a worker imports before its first run (the executors' ``preload``): this one, which
#: imports the simulation stack at the top for that reason.
PRELOAD = ("hybridverify.check.run_task",)


@dataclass(frozen=True)
class RunTask:
    """Everything a worker needs for one run (picklable plain data)."""

    problem: str                      # built-in name or absolute path of the automaton file
    case: int | str                   # the base case
    key: str
    index: int
    phase: str                        # sample | falsify | envelope ...
    data: dict[str, Any]              # case-data overrides, as check.run.with_overrides takes
    factors: dict[str, float] = field(default_factory=dict)   # hydrodynamic factors
    timeout: float | None = None
    events: tuple[tuple[str, float], ...] = ()   # extra input events (name, time)

    @classmethod
    def for_inputs(cls, problem: str, case: int | str, key: str, index: int, phase: str,
                   inputs: Any, timeout: float | None = None) -> "RunTask":
        """The task of one envelope run: ``inputs`` is a ``RunInputs`` of
        :mod:`hybridverify.automata.envelope` (its ``data``, ``events`` and ``factors``)."""
        return cls(problem=problem, case=case, key=key, index=index, phase=phase,
                   data=dict(inputs.data), factors=dict(getattr(inputs, "factors", {}) or {}),
                   timeout=timeout, events=tuple(tuple(e) for e in
                                                 (getattr(inputs, "events", ()) or ())))

    def tag(self) -> dict[str, Any]:
        """The fields that name this run in its row (the runner's ``tag``)."""
        return {"run": self.key, "index": self.index, "phase": self.phase}


def load_once(ref: str):
    """The automaton of ``ref`` (a built-in name or an absolute path), loaded once per
    process."""
    if ref not in _PROBLEMS:
        _PROBLEMS[ref] = load_problem(ref)
    return _PROBLEMS[ref]


def _finite(v: Any) -> float | None:
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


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


def _run(task: RunTask) -> dict[str, Any]:
    automaton = load_once(task.problem)
    base = select_cases(automaton, task.case)[0]
    case, lauv = case_for_inputs(base, task.data, task.events, task.factors)
    result = run_case(automaton, case, tube=tube_for_case(automaton, case, cache=False),
                      lauv=lauv)
    return result_row(result)


def warm() -> None:
    """Nothing: a first task that makes a local pool start its workers now (they import
    :data:`PRELOAD` when they start), ahead of the first real run."""


def run_task(task: RunTask) -> dict[str, Any]:
    """Run one task and return its row (never raises for a failing run)."""
    return {**task.tag(), **call(_run, task, task.timeout)}
