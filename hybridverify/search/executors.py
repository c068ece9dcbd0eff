"""Executors behind one ``concurrent.futures`` interface: a local process pool or Dask.

Both return :class:`concurrent.futures.Future` objects from ``submit``, so the runner
(:func:`hybridverify.search.runner.run_tasks`) waits on them with
:func:`concurrent.futures.wait` whatever runs them.

* ``local`` (default): a :class:`~concurrent.futures.ProcessPoolExecutor` whose workers fork
  from a server that has already imported the modules named in ``preload`` (``forkserver``
  where the platform has it), so each worker starts with the simulation stack loaded.  A
  worker that dies breaks the pool; :meth:`LocalExecutor.restart` gives a fresh one, so the
  runner can isolate and record the run that killed it.
* ``dask``: ``dask.distributed``: ``Client(address)`` for a running cluster, or a
  ``LocalCluster`` of ``jobs`` single-threaded worker processes that import ``preload`` when
  they start.  Dask is an optional extra (``pip install hybridverify[dask]``), imported only
  here and only when asked for.  Workers of a remote cluster need the same hybridverify
  installed and the problem file at the same path.

The executors know no run: ``preload`` is a list of module names given by the layer that
knows what the runs import (docs/architecture.md, the search layer).
"""

from __future__ import annotations

import multiprocessing
import os
import signal
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from typing import Any

from hybridverify.errors import InputError, did_you_mean

EXECUTORS = ("local", "dask")

#: Dask settings for the LocalCluster's workers (a remote cluster keeps its own).
QUIET_WORKERS = {"distributed.worker.profile.enabled": False,
                 "distributed.admin.system-monitor.gil.enabled": False}


def worker_init() -> None:
    """Pool-worker initializer: leave Ctrl-C to the parent, which shuts the pool down."""
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    except (ValueError, OSError):   # pragma: no cover - not on the main thread
        pass


class LocalExecutor:
    """A restartable local process pool; its workers fork from a server that imported
    ``preload`` (module names) once."""

    kind = "local"

    def __init__(self, jobs: int, preload: Sequence[str] = ()) -> None:
        self.jobs = int(jobs)
        self.preload = list(preload)
        self._pool = self._make()

    def _make(self) -> ProcessPoolExecutor:
        methods = multiprocessing.get_all_start_methods()
        ctx = None
        if "forkserver" in methods:
            ctx = multiprocessing.get_context("forkserver")
            # effective when the (process-wide) server starts, that is for the first pool
            ctx.set_forkserver_preload(self.preload)
        return ProcessPoolExecutor(max_workers=self.jobs, mp_context=ctx,
                                   initializer=worker_init)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self._pool.submit(fn, *args)

    def restart(self) -> None:
        """Replace a broken pool by a fresh one."""
        self._pool.shutdown(wait=False, cancel_futures=True)
        self._pool = self._make()

    def close(self, cancel: bool = False) -> None:
        self._pool.shutdown(wait=not cancel, cancel_futures=cancel)

    def describe(self) -> str:
        return f"local process pool, {self.jobs} workers"


class DaskExecutor:
    """dask.distributed behind the concurrent.futures interface (``Client.get_executor``)."""

    kind = "dask"

    def __init__(self, jobs: int, scheduler: str | None = None,
                 preload: Sequence[str] = ()) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise InputError("--executor dask needs dask.distributed, which is not installed",
                             hint='pip install "hybridverify[dask]" (or "dask[distributed]")'
                             ) from None
        self.jobs = int(jobs)
        self.scheduler = scheduler
        self.cluster = None
        try:
            if scheduler:
                self.client = Client(scheduler, timeout="20s")
            else:
                import dask
                # the workers' statistical profiler walks every thread's stack each 10 ms:
                # a measurable tax on CPU-bound Python runs, and nothing here reads it
                settings = dict(QUIET_WORKERS)
                if preload:   # import the run's modules while the cluster starts
                    settings["distributed.worker.preload"] = list(preload)
                with dask.config.set(settings):
                    self.cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1,
                                                processes=True, dashboard_address=None)
                self.client = Client(self.cluster)
        except OSError as exc:
            if self.cluster is not None:
                self.cluster.close()
            raise InputError(f"cannot reach the Dask scheduler: {exc}",
                             hint="check --scheduler ADDRESS (tcp://host:8786)") from None
        if scheduler:       # size the in-flight window by what the cluster really has
            workers = self.client.scheduler_info().get("workers", {})
            self.jobs = max(self.jobs, sum(int(w.get("nthreads", 1)) for w in workers.values()))
        self._executor = self.client.get_executor(pure=False)

    def submit(self, fn: Callable[..., Any], *args: Any) -> Future:
        return self._executor.submit(fn, *args)

    def restart(self) -> None:
        """Dask reschedules the tasks of a lost worker itself: nothing to do."""

    def close(self, cancel: bool = False) -> None:
        try:
            self._executor.shutdown(wait=not cancel)
        finally:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()

    def describe(self) -> str:
        where = self.scheduler or "LocalCluster"
        return f"dask ({where}), {len(self.client.scheduler_info().get('workers', {}))} workers"


def check_executor(kind: str, scheduler: str | None = None) -> None:
    """InputError unless ``kind`` is one of :data:`EXECUTORS` (naming the close match) and a
    ``scheduler`` address comes with ``dask``.  The layers above call it where the choice
    enters (``CampaignOptions``, the ``check`` flags), so :func:`open_executor` gets a valid
    one."""
    if kind not in EXECUTORS:
        raise InputError(f"unknown executor `{kind}`",
                         hint=did_you_mean(str(kind), EXECUTORS)
                         or "choose from " + ", ".join(EXECUTORS))
    if scheduler and kind != "dask":
        raise InputError("--scheduler needs --executor dask")


def open_executor(kind: str, jobs: int | None = None, scheduler: str | None = None,
                  preload: Sequence[str] = ()) -> LocalExecutor | DaskExecutor:
    """A :class:`LocalExecutor` or :class:`DaskExecutor` for a ``kind`` that
    :func:`check_executor` accepted; ``jobs`` defaults to all cores, ``preload`` names the
    modules its workers import before their first run."""
    jobs = int(jobs or os.cpu_count() or 1)
    if kind == "local":
        return LocalExecutor(jobs, preload)
    return DaskExecutor(jobs, scheduler, preload)
