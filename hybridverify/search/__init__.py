"""The search layer: sampling, falsification, executors, the runner and the results file.

Between ``certificates`` and ``check`` (docs/architecture.md).  It knows a run only as a
picklable function of picklable inputs, and a point only as a row of the unit cube: the
layers above map points to inputs (a campaign's input space, a problem's envelope) and give
the run function (:func:`hybridverify.check.run_task.run_task`).  It imports no ``check``,
``campaign``, ``report`` or ``cli``.

Public API::

    sampling.sobol(n, dims, seed) -> ndarray (n, dims)         seeded scrambled Sobol'
    sampling.latin_hypercube(n, dims, seed), sampling.grid(names, levels),
    sampling.sample_unit(method, names, n, seed, levels)
    executors.open_executor(kind, jobs, scheduler, preload) / check_executor(kind, scheduler)
    runner.run_tasks(fn, tasks, *, executor, jobs, scheduler, timeout, on_row, tag,
                     progress, preload) -> list[dict]           one row per task
    runner.call(fn, task, timeout) -> dict                     one guarded run
    runner.ERROR_OUTCOMES = ("error", "timeout", "crashed")
    falsify.minimise(evaluate, seeds, dims, budget, seed) -> SearchResult
    falsify.population_size(budget, dims), falsify.PropertyTarget(name, expected)
    store.ResultsFile(path, columns), store.recover(path, columns),
    store.write_json_atomic(path, data), store.write_bytes_atomic(path, data)
    progress.Progress(total, label)

The package imports nothing on its own: import the module you need (a pool worker that runs
:func:`runner.call` need not load scipy's optimizers).
"""
