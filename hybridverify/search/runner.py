"""Run many tasks through an executor: one row per task, whatever the task does.

The runner knows a run only as a picklable function ``fn(task) -> dict`` of a picklable task.
:func:`run_tasks` streams the tasks through a local process pool or Dask
(:mod:`hybridverify.search.executors`) with a bounded window of in-flight runs, and turns every
way a run can fail into a row instead of an exception:

* ``fn`` raises: ``outcome = "error"`` with the exception and where it was raised;
* ``fn`` runs longer than ``timeout`` seconds: ``outcome = "timeout"``.  The limit is a
  *repeating* SIGALRM (see :func:`call`), so it holds where the run executes on a process's
  main thread (the local pool); on Dask's worker threads a run is bounded by its own model
  alone;
* the worker process dies (a segfault, ``os._exit``): ``outcome = "crashed"``.  A dead worker
  breaks the whole local pool, so the runs in flight with it are run again, each alone in a
  fresh pool, to find the one that kills workers; the others give their normal rows.

Every such row has ``verdict = "unknown"`` (a run that did not finish decides nothing,
hybridverify/verdicts.py) and an ``error`` text; every row has ``wall_time`` and ``cpu_time``.
Ctrl-C in the parent stops the loop, closes (cancels) an executor the runner opened, and
propagates; the rows recorded so far have reached ``on_row``.  The campaign
(docs/campaign.md) and the envelope search of ``check`` (docs/architecture.md) both run
through here.
"""

from __future__ import annotations

import signal
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, Future, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, TypeVar

from hybridverify.search.executors import check_executor, open_executor
from hybridverify.search.progress import Progress
from hybridverify.verdicts import Status

T = TypeVar("T")

#: Outcomes the runner itself assigns (a docking run's own outcomes are docked, aborted, ...).
ERROR_OUTCOMES = ("error", "timeout", "crashed")

#: Seconds between repeats of the time-limit alarm once it has fired.
ALARM_REPEAT = 0.05

#: Whether a time limit is armed in this process (an inner :func:`call` leaves it alone).
_LIMIT = threading.local()


class RunTimeout(BaseException):
    """Raised by the alarm inside a run that exceeded its time limit.

    A BaseException, so that no ``except Exception`` inside a solver swallows it.
    """


def one_line(text: str, limit: int = 400) -> str:
    """``text`` on one line (its lines joined by ``|``), cut to ``limit`` characters."""
    text = " | ".join(line.strip() for line in str(text).splitlines() if line.strip())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def failed_row(outcome: str, error: str) -> dict[str, Any]:
    """The row of a run that did not finish (``outcome`` one of :data:`ERROR_OUTCOMES`)."""
    return {"outcome": outcome, "verdict": Status.UNKNOWN, "error": error}


def _timeout_text(timeout: float | None) -> str:
    return (f"run exceeded its time limit of {timeout:g} s" if timeout is not None
            else "run exceeded its time limit")


def call(fn: Callable[[T], Mapping[str, Any]], task: T,
         timeout: float | None = None) -> dict[str, Any]:
    """``fn(task)`` as a row that never raises for a failing run (see the module docstring).

    The time limit is a *repeating* alarm: an exception raised from a signal handler can be
    swallowed by C code that converts arguments by trial (CasADi's typemaps do), so the alarm
    fires again every :data:`ALARM_REPEAT` seconds until the run is gone.  When a limit is
    already armed in this process (a ``call`` inside a ``call``), the outer one governs.
    """
    state = {"armed": False}
    try:
        return _call(fn, task, timeout, state)
    except RunTimeout:            # a late repeat of the alarm, after the run was judged
        state["armed"] = False
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        _LIMIT.active = False
        return failed_row("timeout", _timeout_text(timeout))


def _call(fn, task, timeout: float | None, state: dict) -> dict[str, Any]:
    t0 = time.perf_counter()
    c0 = time.process_time()
    row: dict[str, Any] = {}
    use_alarm = (timeout is not None and timeout > 0 and hasattr(signal, "setitimer")
                 and threading.current_thread() is threading.main_thread()
                 and not getattr(_LIMIT, "active", False))
    old = None
    try:
        if use_alarm:
            def _alarm(signum, frame):
                if state["armed"]:
                    raise RunTimeout()
            old = signal.signal(signal.SIGALRM, _alarm)
            state["armed"] = True
            _LIMIT.active = True
            signal.setitimer(signal.ITIMER_REAL, float(timeout), ALARM_REPEAT)
        try:
            row.update(fn(task))
            row.setdefault("error", "")
        finally:
            state["armed"] = False
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0.0)
                _LIMIT.active = False
    except RunTimeout:
        if not use_alarm:
            raise                 # an outer call's limit: it records the timeout
        row = failed_row("timeout", _timeout_text(timeout))
    except Exception as exc:     # a failing run is a finding, not the end of the search
        where = traceback.extract_tb(exc.__traceback__)[-1] if exc.__traceback__ else None
        at = f" at {where.filename.rsplit('/', 1)[-1]}:{where.lineno}" if where else ""
        row = failed_row("error", one_line(f"{type(exc).__name__}: {exc}{at}"))
    finally:
        if use_alarm:             # again: a repeat may have cut the inner cleanup short
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            state["armed"] = False
            _LIMIT.active = False
        if old is not None:
            signal.signal(signal.SIGALRM, old)
    row["wall_time"] = time.perf_counter() - t0
    row["cpu_time"] = time.process_time() - c0      # all threads of the worker process
    return row


def _crashed(exc: BaseException, what: str = "") -> dict[str, Any]:
    msg = " ".join(f"{type(exc).__name__}: {exc}".split())
    return failed_row("crashed", (what + msg)[:400])


def _exception(f: Future) -> BaseException | None:
    try:
        return f.exception()
    except CancelledError as exc:
        return exc


def run_tasks(fn: Callable[[T], Mapping[str, Any]], tasks: Sequence[T], *,
              executor: Any = "local", jobs: int | None = None, scheduler: str | None = None,
              timeout: float | None = None, on_row: Callable[[dict], None] | None = None,
              tag: Callable[[T], Mapping[str, Any]] | None = None,
              progress: Progress | None = None,
              preload: Sequence[str] | None = None) -> list[dict[str, Any]]:
    """Run ``fn`` on every task; one row per task, in the order of ``tasks``.

    ``executor`` is ``"local"`` or ``"dask"`` (the runner opens it with ``jobs`` workers, the
    ``scheduler`` address for Dask, and closes it at the end), or an executor already open
    (:func:`~hybridverify.search.executors.open_executor`), which the runner uses and leaves
    open.  ``timeout`` is the time limit of one run in seconds.  ``on_row(row)`` is called in
    the parent as each row arrives (to append it to a results file, say); ``tag(task)`` gives
    fields every row of that task carries, its failure rows included (a run's key, say);
    ``progress`` is updated as rows arrive.  ``preload`` names the modules the workers of an
    executor the runner opens import before their first run (default: ``fn``'s module).

    Never raises for a failing run (module docstring); KeyboardInterrupt propagates after an
    executor the runner opened was closed.
    """
    tasks = list(tasks)
    rows: list[dict[str, Any] | None] = [None] * len(tasks)
    if not tasks:
        return []
    own = isinstance(executor, str)
    if own:
        check_executor(executor, scheduler)
        if preload is None:
            module = getattr(fn, "__module__", None)
            preload = [module] if module and module != "__main__" else []
        pool = open_executor(executor, jobs, scheduler, preload)
    else:
        pool = executor
    tags = [dict(tag(t)) if tag is not None else {} for t in tasks]

    def record(i: int, result: Mapping[str, Any]) -> None:
        row = {**tags[i], **dict(result), **tags[i]}
        rows[i] = row
        if progress is not None:
            progress.update(1, 1 if row.get("outcome") in ERROR_OUTCOMES else 0)
        if on_row is not None:
            on_row(row)

    interrupted = False
    try:
        _drive(pool, fn, tasks, timeout, record, progress)
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        if own:
            pool.close(cancel=interrupted)
    return [r for r in rows if r is not None]


def _drive(pool, fn, tasks: list, timeout: float | None,
           record: Callable[[int, Mapping[str, Any]], None],
           progress: Progress | None) -> None:
    """The loop of :func:`run_tasks`: a window of in-flight runs, a dead pool recovered."""
    window = max(2, 3 * int(getattr(pool, "jobs", 1)))
    queue = deque(range(len(tasks)))
    inflight: dict[Future, int] = {}
    while queue or inflight:
        while queue and len(inflight) < window:
            i = queue.popleft()
            inflight[pool.submit(call, fn, tasks[i], timeout)] = i
        done, _ = wait(list(inflight), timeout=0.5, return_when=FIRST_COMPLETED)
        if progress is not None:
            progress.update()
        suspects: list[int] = []
        for f in done:
            i = inflight.pop(f)
            exc = _exception(f)
            if exc is None:
                record(i, f.result())
            elif isinstance(exc, BrokenProcessPool):
                suspects.append(i)
            else:
                record(i, _crashed(exc))
        if suspects:
            # the pool is dead: every other in-flight run fails too; finish the ones that
            # completed, then re-run each suspect alone to find the one that kills workers
            for f, i in list(inflight.items()):
                exc = _exception(f)
                if exc is None:
                    record(i, f.result())
                else:
                    suspects.append(i)
            inflight.clear()
            pool.restart()
            for i in sorted(suspects):
                fut = pool.submit(call, fn, tasks[i], timeout)
                exc = _exception(fut)
                if exc is None:
                    record(i, fut.result())
                else:
                    record(i, _crashed(exc, "the worker process died running it: "))
                    pool.restart()
