"""The campaign loop: plan the runs, stream them through an executor, search, write results.

:class:`Campaign` plans the sampled runs of a spec over a problem's base case, skips the runs
the results file already holds (``resume``), submits the rest to a local process pool or Dask
(a bounded window of in-flight runs), appends each row to ``results.csv`` as it arrives, then
optionally falsifies one target with differential evolution, and writes the attainability maps
and the summary.  A run that raises, times out or kills its worker process is recorded as
such; the campaign goes on.  Ctrl-C closes the executor and leaves a valid, resumable file.

The generic machinery is the search layer's (docs/architecture.md): the samplers, the runner
(:func:`hybridverify.search.runner.run_tasks`: in-flight window, time limit, failure rows),
differential evolution, the results file; the run itself is
:func:`hybridverify.check.run_task.run_task`.  The campaign adds the input space, the docking
targets, the maps and the summary.

Output directory: ``results.csv`` (one row per run), ``campaign.json`` (the manifest),
``summary.json``, ``summary.md``, ``map_start.png``, ``map_current.png``.
"""

from __future__ import annotations

import hashlib
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hybridverify import __version__
from hybridverify.campaign.campaign_spec import CampaignSpec, load_spec
from hybridverify.campaign.space import Space, build_space, run_key
from hybridverify.campaign.summary import build_summary, summary_markdown
from hybridverify.campaign.targets import Target, make_target
from hybridverify.check.run import load_problem, select_cases, uses_vehicles
from hybridverify.check.run_task import PRELOAD, RunTask, run_task
from hybridverify.search.executors import check_executor, open_executor
from hybridverify.search.falsify import BAD, minimise, population_size
from hybridverify.search.progress import Progress
from hybridverify.search.runner import run_tasks
from hybridverify.search.sampling import sample_unit, sobol
from hybridverify.search.store import ResultsFile, recover, write_bytes_atomic, \
    write_json_atomic
from hybridverify.errors import InputError
from hybridverify.data_files import resolve_data_file
from hybridverify.sim.docking_system import DockSettings
from hybridverify.verdicts import Status

METRIC_COLUMNS = ("outcome", "verdict", "dock_time", "final_distance", "offset_y", "offset_z",
                  "min_dist_rov", "closest_approach", "duration", "end_reason", "modes")
RESULTS = "results.csv"
MANIFEST = "campaign.json"
OUTPUTS = (RESULTS, MANIFEST, "summary.json", "summary.md", "map_start.png",
           "map_current.png")


@dataclass
class CampaignOptions:
    """How to run a campaign (the CLI flags)."""

    out: Path = Path("campaign")
    samples: int | None = None                 # overrides the spec's count
    grid: dict[str, int] | None = None         # levels per dimension: a grid sampler
    executor: str = "local"                    # one of executors.EXECUTORS
    scheduler: str | None = None               # dask scheduler address
    jobs: int | None = None                    # workers (default: all cores)
    resume: bool = False
    overwrite: bool = False
    falsify: str | None = None                 # property name, final_distance, min_dist_rov
    falsify_budget: int | None = None          # overrides the spec's budget
    base_case: str | None = None               # overrides the spec's base case
    timeout: float | None = 120.0              # seconds per run (local pool)
    maps: bool = True
    progress: bool | None = None               # None: when stderr is a terminal
    task_fn: Callable[[RunTask], dict] | None = None   # tests inject faults here (run_task)

    def __post_init__(self) -> None:
        """The string choices are checked here, where they enter (InputError, exit 2)."""
        check_executor(self.executor, self.scheduler)


@dataclass
class CampaignResult:
    """What a finished (or interrupted) campaign left in its output directory."""

    out: Path
    summary: dict[str, Any]
    rows: list[dict[str, Any]]
    falsification: dict[str, Any] | None = None
    interrupted: bool = False
    files: dict[str, Path] = field(default_factory=dict)

    @property
    def exit_code(self) -> int:
        """0 when every planned run completed and holds, 1 otherwise."""
        r = self.summary["runs"]
        clean = (r["done"] >= (r["planned"] or 0) and r["failed"] == 0
                 and set(self.summary["verdicts"]) <= {Status.HOLDS})
        return 0 if clean and not self.interrupted else 1


def _problem_ref(problem: str | Path) -> str:
    """What a worker passes to load_problem: the built-in name, or the absolute path."""
    found = resolve_data_file(problem, "automaton")
    return found.builtin or str(found.path.resolve())


class Campaign:
    """A planned campaign of one spec over one problem (see the module docstring)."""

    def __init__(self, problem: str | Path, spec: CampaignSpec | str | Path,
                 options: CampaignOptions | None = None) -> None:
        self.options = o = options or CampaignOptions()
        self.spec = spec if isinstance(spec, CampaignSpec) else load_spec(spec)
        self.problem_arg = str(problem)
        self.automaton = load_problem(problem)
        if not uses_vehicles(self.automaton):
            raise InputError("a campaign varies vehicle start states and currents; this "
                             "automaton has no vehicle maneuvers", file=self.automaton.source,
                             hint="use a docking problem such as problem3")
        self.problem_ref = _problem_ref(problem)
        path = resolve_data_file(problem, "automaton").path
        self.problem_sha256 = hashlib.sha256(Path(path).read_bytes()).hexdigest()
        case_id = o.base_case if o.base_case is not None else self.spec.base_case
        self.base = select_cases(self.automaton, case_id)[0] if case_id is not None \
            else self.automaton.cases[0]
        self.case_id = self.base.key
        self.settings = DockSettings.from_metadata(self.automaton.metadata,
                                                   self.automaton.source)
        self.space: Space = build_space(self.spec, self.automaton, self.base)
        self.method = "grid" if o.grid is not None else self.spec.method
        levels = o.grid if o.grid is not None else self.spec.grid
        if self.method == "grid" and levels is not None and "*" in levels:
            levels = {n: int(levels["*"]) for n in self.space.names} | \
                {k: v for k, v in levels.items() if k != "*"}
        self.levels = dict(levels or {})
        self.samples = int(o.samples if o.samples is not None else self.spec.samples)
        if self.samples < 1:
            raise InputError("--samples must be at least 1")
        unit = sample_unit(self.method, self.space.names, self.samples, self.spec.seed,
                           self.levels)
        self.plan: list[tuple[str, int, dict[str, float]]] = []
        seen: set[str] = set()
        for i, u in enumerate(unit):
            point = self.space.point(u)
            key = run_key(self.automaton.name, self.case_id, point)
            if key not in seen:
                seen.add(key)
                self.plan.append((key, i, point))
        self.properties = [p.name for p in self.automaton.properties]
        self.columns = (["run", "index", "phase", *self.space.columns, *METRIC_COLUMNS]
                        + [c for name in self.properties for c in (f"v_{name}", f"m_{name}")]
                        + ["wall_time", "cpu_time", "error"])
        self.target: Target | None = (make_target(o.falsify, self.automaton, self.base,
                                                  self.settings) if o.falsify else None)
        self.budget = int(o.falsify_budget if o.falsify_budget is not None
                          else self.spec.falsify_budget)
        if self.budget < 1:
            raise InputError("--falsify-budget must be at least 1")
        self.out = Path(o.out)
        self.rows: dict[str, dict[str, Any]] = {}
        self.points: dict[str, dict[str, float]] = {k: p for k, _, p in self.plan}
        self._executor = None
        self.executor_description: str | None = None
        self._store: ResultsFile | None = None
        self._progress: Progress | None = None
        self.new_runs = 0
        self.sample_runs = 0
        self.resumed_runs = 0
        self.recovery: dict[str, int] = {"torn": 0, "bad": 0, "rows": 0}

    # -- manifest and results file -------------------------------------------------------
    def manifest(self) -> dict[str, Any]:
        return {"format": 1, "problem": self.automaton.name, "problem_ref": self.problem_ref,
                "problem_sha256": self.problem_sha256, "case": self.case_id,
                "space": self.space.to_dict(), "space_sha256": self.space.digest(),
                "columns": self.columns, "spec": self.spec.to_dict(),
                "hybridverify": __version__}

    def _prepare_out(self) -> None:
        o = self.options
        out = self.out
        if out.exists() and not out.is_dir():
            raise InputError("the output path exists and is not a directory", file=str(out),
                             hint="choose another --out")
        results = out / RESULTS
        has_rows = _has_rows(results)
        if has_rows and not (o.resume or o.overwrite):
            raise InputError("the output directory already holds campaign results",
                             file=str(out), hint="--resume to continue them, --overwrite to "
                                                 "start again, or choose another --out")
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create the output directory: {exc.strerror}",
                             file=str(out)) from None
        if o.overwrite and not o.resume:
            for name in OUTPUTS:
                (out / name).unlink(missing_ok=True)
            return
        if o.resume and (out / MANIFEST).exists():
            import json
            try:
                old = json.loads((out / MANIFEST).read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = {}
            new = self.manifest()
            for key, what in (("problem_sha256", "problem file"), ("case", "base case"),
                              ("space_sha256", "input space (spec ranges)"),
                              ("columns", "results columns")):
                if old.get(key) != new[key]:
                    raise InputError(f"cannot resume: the {what} differs from the campaign in "
                                     "this directory", file=str(out / MANIFEST),
                                     hint="resume with the same problem and spec, or choose "
                                          "a new --out")
        if o.resume and results.exists():
            rows, self.recovery = recover(results, self.columns)
            for row in rows:
                self.rows[row["run"]] = row

    # -- running -------------------------------------------------------------------------
    def _task(self, key: str, index: int, phase: str, point: Mapping[str, float]) -> RunTask:
        return RunTask(problem=self.problem_ref, case=self.case_id, key=key, index=index,
                       phase=phase, data=self.space.case_data(point),
                       factors=self.space.factors(point), timeout=self.options.timeout,
                       events=tuple(self.space.case_events(point)))

    def _record(self, result: Mapping[str, Any]) -> None:
        """Append one run's row (from the runner, named by its task's tag) to the file."""
        key, index, phase = result["run"], result["index"], result["phase"]
        row = {"run": key, "index": index, "phase": phase, **self.points[key], **dict(result)}
        row["run"], row["index"], row["phase"] = key, index, phase
        assert self._store is not None
        self._store.append(row)
        self.rows[key] = row
        self.new_runs += 1
        if phase == "sample":
            self.sample_runs += 1

    def _run(self, tasks: Sequence[RunTask]) -> None:
        """Execute tasks through the executor, recording each row as it arrives."""
        if not tasks:
            return
        run_tasks(self.options.task_fn or run_task, tasks, executor=self._executor,
                  timeout=self.options.timeout, on_row=self._record, tag=RunTask.tag,
                  progress=self._progress)

    def evaluate(self, items: Sequence[tuple[str, int, str, Mapping[str, float]]],
                 allow_new: bool = True) -> int:
        """Make sure the runs of ``items`` (key, index, phase, point) are recorded.

        Returns how many new runs that took (already-recorded keys are free).
        """
        tasks, seen = [], set()
        for key, index, phase, point in items:
            self.points.setdefault(key, dict(point))
            if key in self.rows or key in seen:
                continue
            seen.add(key)
            tasks.append(self._task(key, index, phase, point))
        if not allow_new or not tasks:
            return 0
        if self._progress is not None:
            self._progress.add_total(len(tasks))
        self._run(tasks)
        return len(tasks)

    # -- falsification -------------------------------------------------------------------
    def _falsify(self) -> dict[str, Any]:
        target = self.target
        assert target is not None
        d = len(self.space.dims)
        sample_rows = [self.rows[k] for k, _, _ in self.plan if k in self.rows]
        ranked = sorted((r for r in sample_rows if target.score(r) < BAD),
                        key=target.score)
        pop = population_size(self.budget, d)
        seeds = [self.space.unit(r) for r in ranked[:pop]]
        if len(seeds) < pop:
            fill = sobol(pop - len(seeds), d, self.spec.seed + 7919)
            seeds += list(fill)
        seeds_arr = np.array(seeds, dtype=float).reshape(pop, d)
        counter = {"next": len(self.plan)}
        keys_seen: list[str] = []

        def batch(units, limit: int):
            items, fresh = [], set()
            for u in units:
                point = self.space.point(u)
                key = run_key(self.automaton.name, self.case_id, point)
                if key not in self.rows and key not in fresh:
                    if len(fresh) >= limit:
                        continue                    # over budget: not simulated, scores BAD
                    fresh.add(key)
                items.append((key, counter["next"], "falsify", point))
                counter["next"] += 1
                keys_seen.append(key)
            new = self.evaluate(items)
            scores = []
            for u in units:
                key = run_key(self.automaton.name, self.case_id, self.space.point(u))
                scores.append(target.score(self.rows[key]) if key in self.rows else BAD)
            return scores, new

        res = minimise(batch, seeds_arr, d, self.budget, self.spec.seed)
        pool = {k: self.rows[k] for k in [*(k for k, _, _ in self.plan), *keys_seen]
                if k in self.rows}
        scored = [r for r in pool.values() if target.score(r) < BAD]
        info: dict[str, Any] = {"target": target.name, "description": target.description,
                                "budget": self.budget, "new_runs": res.new_runs,
                                "generations": res.generations, "population": res.population,
                                "evaluated": len(set(keys_seen))}
        if not scored:
            info.update(worst_run=None, violated=False, command=None,
                        worst_text="no completed run")
            return info
        worst = min(scored, key=target.score)
        violations = sum(1 for r in pool.values() if target.violated(r))
        info.update(worst_run=worst["run"], worst_score=target.score(worst),
                    worst_text=target.value_text(worst), violated=target.violated(worst),
                    violations_found=violations, worst_phase=worst.get("phase"),
                    worst_inputs={c: worst.get(c) for c in self.space.columns},
                    command=self.command(worst))
        factors = self.space.factors(worst)
        if factors:
            info["note"] = ("The run also scaled hydrodynamic derivatives (" +
                            ", ".join(f"{k} x {v:g}" for k, v in factors.items()) +
                            "); `hybridverify simulate` runs the nominal vehicle, so use "
                            "run_case(..., lauv=LAUV().scaled(factors)) to reproduce it "
                            "exactly.")
        return info

    def command(self, row: Mapping[str, Any]) -> str:
        """The ``hybridverify simulate`` command line that reruns ``row``."""
        data = self.space.case_data(row)

        def vec(v):
            return ",".join(repr(float(x)) if float(x) != 0.0 else "0.0" for x in v)
        events = "".join(f" --abort-at={t!r}" for _, t in self.space.case_events(row))
        return (f"hybridverify simulate {self.problem_arg} --case {self.case_id} "
                f"--auv-position={vec(data['auv_position'])} "
                f"--auv-attitude={vec(data['auv_attitude'])} "
                f"--current={vec(data['current'])} "
                f"--rov-surge={repr(float(data['rov_surge']))}{events}")

    # -- outputs -------------------------------------------------------------------------
    def _tube_outline(self) -> dict[str, Any] | None:
        """The certified t = -T slice of the reach tube for the base case, for the map."""
        if not self.automaton.reach_spec:
            return None
        from hybridverify.check.tubes import spec_for_case
        from hybridverify.reach import compute_tube
        tube = compute_tube(spec_for_case(self.automaton, self.base), cache=True)
        b = tube.certified_boundary()
        if b.size < 2:
            return None
        return {"x": b.x, "upper": b.upper, "lower": b.lower,
                "label": f"reach tube, t = {b.t:g} s slice (base-case current)"}

    def _write_outputs(self, falsification, timing, interrupted: bool) -> dict[str, Any]:
        out = self.out
        sample_rows = [self.rows[k] for k, _, _ in self.plan if k in self.rows]
        others = len(self.rows) - len(sample_rows)
        files = {"results": str(out / RESULTS), "manifest": str(out / MANIFEST),
                 "summary_json": str(out / "summary.json"),
                 "summary_md": str(out / "summary.md")}
        if self.options.maps and not interrupted and sample_rows:
            from hybridverify.campaign.maps import current_map, start_plane_map
            title = f"{self.automaton.name}: campaign {self.spec.name} ({len(sample_rows)} runs)"
            write_bytes_atomic(out / "map_start.png", start_plane_map(
                sample_rows, safety_radius=self.settings.safety_radius,
                tube=self._tube_outline(), title=title))
            write_bytes_atomic(out / "map_current.png", current_map(
                sample_rows, title=f"{self.automaton.name}: fraction docked per current"))
            files["map_start"] = str(out / "map_start.png")
            files["map_current"] = str(out / "map_current.png")
        info = {"campaign": self.spec.name, "description": self.spec.description,
                "problem": self.automaton.name, "base_case": self.case_id,
                "sampler": self.method, "seed": self.spec.seed, "planned": len(self.plan),
                "executor": self.executor_description,
                "space": self.space.to_dict(), "spec": self.spec.to_dict(),
                "levels": self.levels or None, "interrupted": interrupted,
                "other_rows_in_file": others, "recovered": self.recovery, "files": files}
        summary = build_summary(info=info, rows=sample_rows, properties=self.properties,
                                falsification=falsification, timing=timing)
        write_json_atomic(out / "summary.json", summary)
        write_bytes_atomic(out / "summary.md", summary_markdown(summary).encode("utf-8"))
        return summary

    def run(self) -> CampaignResult:
        """Run (or resume) the campaign; returns its summary.  KeyboardInterrupt propagates
        after the results file and the summary were left consistent."""
        self._prepare_out()
        write_json_atomic(self.out / MANIFEST, self.manifest())
        before = len(self.rows)
        self._store = ResultsFile(self.out / RESULTS, self.columns).open()
        t0 = time.perf_counter()
        falsification = None
        interrupted = False
        pending = [(k, i, "sample", p) for k, i, p in self.plan if k not in self.rows]
        self.resumed_runs = sum(1 for k, _, _ in self.plan if k in self.rows)
        self._progress = Progress(0, label=f"campaign {self.spec.name}",
                                  enabled=self.options.progress)
        try:
            self._executor = open_executor(self.options.executor, self.options.jobs,
                                           self.options.scheduler, PRELOAD)
            self.executor_description = self._executor.describe()
            self.evaluate(pending)
            if self.target is not None:
                falsification = self._falsify()
        except KeyboardInterrupt:
            interrupted = True
        finally:
            self._progress.close()
            if self._executor is not None:
                self._executor.close(cancel=interrupted)
            self._store.close()
        wall = time.perf_counter() - t0
        timing = {"wall_s": wall, "new_runs": self.new_runs, "resumed_runs": self.resumed_runs,
                  "new_sample_runs": self.sample_runs,
                  "new_falsify_runs": self.new_runs - self.sample_runs,
                  "runs_per_min": (self.new_runs / wall * 60.0) if wall > 0 else None,
                  "rows_before": before}
        summary = self._write_outputs(falsification, timing, interrupted)
        result = CampaignResult(out=self.out, summary=summary,
                                rows=[self.rows[k] for k, _, _ in self.plan if k in self.rows],
                                falsification=falsification, interrupted=interrupted,
                                files={k: Path(v) for k, v in summary["files"].items()})
        if interrupted:
            raise CampaignInterrupted(result)
        return result


class CampaignInterrupted(KeyboardInterrupt):
    """Ctrl-C during a campaign; carries the partial :class:`CampaignResult`."""

    def __init__(self, result: CampaignResult) -> None:
        super().__init__("campaign interrupted")
        self.result = result


def _has_rows(path: Path) -> bool:
    """Whether a results file holds at least one row beyond its header."""
    try:
        with open(path, "rb") as fh:
            return fh.read(1 << 16).count(b"\n") >= 2 or path.stat().st_size > (1 << 16)
    except FileNotFoundError:
        return False


def run_campaign(problem: str | Path, spec: CampaignSpec | str | Path,
                 options: CampaignOptions | None = None, **kwargs: Any) -> CampaignResult:
    """Plan and run a campaign; keyword arguments are :class:`CampaignOptions` fields."""
    if kwargs:
        from dataclasses import fields
        known = {f.name for f in fields(CampaignOptions)}
        unknown = set(kwargs) - known
        if unknown:
            raise TypeError(f"unknown campaign options: {sorted(unknown)}")
        base = options or CampaignOptions()
        from dataclasses import replace
        options = replace(base, **kwargs)
    return Campaign(problem, spec, options).run()
