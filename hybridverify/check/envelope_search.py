"""The envelope search of `check`: seeded coverage, then falsification of every property.

Syntax:   result = search_envelope(automaton, "problem4", runs=300, seed=0)
Inputs:   an automaton with an ``[envelope]`` table (:attr:`Automaton.envelope`, interface A of
          docs/check.md), the problem reference the runs load (a built-in name or an absolute
          path), the number of runs, a seed, and where the runs execute (a local process pool
          or Dask, :func:`hybridverify.search.runner.run_tasks`).
Method:   (docs/check.md, "The envelope search")
          1. *Coverage*: about half the runs are scrambled Sobol' points of the envelope's unit
             cube (:func:`hybridverify.search.sampling.sobol`, seeded: the same seed gives the
             same points).
          2. *Falsification*: the other half is split over the properties the envelope's
             claim covers (``Envelope.properties``; the others are not searched).  For each property
             (in file order) differential evolution over the unit cube
             (:func:`hybridverify.search.falsify.minimise`) minimises its signed STL margin,
             its first population the worst runs so far for that property.  The sign follows
             the property's expectation in the envelope's base case: a property the base case
             expects to fail is searched for a run where it holds.  A property that already
             has a counterexample gets no guided runs; its share goes to the next ones.
          Every run is judged on every property, so a run guided for one property is evidence
          for all of them.
Outputs:  an :class:`EnvelopeResult`: per property a :class:`PropertySearch` that is
          ``violated`` (a counterexample: the worst violating point, its margin, the time and
          mode of the violation from a re-simulation, the exact replay command), ``holds``
          with evidence ``search`` (no counterexample found in N runs: evidence, not proof;
          how many were optimizer-guided, the smallest margin and where), or ``unknown``
          (some runs were undecided or failed: the envelope is not covered there).  Runs that
          fail (error, timeout, crash) are reported apart and never counted as evidence.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridverify.automata.model import Automaton, Case
from hybridverify.check.run import case_for_inputs, run_case, select_cases
from hybridverify.check.results import CaseResult, clean_json
from hybridverify.check.run_task import PRELOAD, RunTask, run_task
from hybridverify.errors import InputError
from hybridverify.search.falsify import BAD, PropertyTarget, minimise, population_size
from hybridverify.search.executors import check_executor, open_executor
from hybridverify.search.runner import ERROR_OUTCOMES, run_tasks
from hybridverify.search.sampling import sobol
from hybridverify.verdicts import EVIDENCE_MEANING, Evidence, Status, Verdict, combine

__all__ = ["PropertySearch", "EnvelopeResult", "search_envelope", "envelope_case",
           "replay_point",
           "property_expectations", "point_text"]

Progress = Callable[[str], None]
SAMPLE, GUIDED = "sample", "guided"
RESTARTS = 4          # differential evolution restarts from the worst runs, at most


# -- what a run says about a property ----------------------------------------------------------

def property_expectations(automaton: Automaton, base: Case) -> dict[str, Status]:
    """Each property's expected verdict in the envelope's base case (the case's ``expect``,
    else the property's): the sign of its margin in the search."""
    overrides = dict(base.expect or {})
    return {p.name: Status(overrides.get(p.name, p.expect) or Status.HOLDS)
            for p in automaton.properties}


def _failed(row: Mapping[str, Any]) -> bool:
    return row.get("outcome") in ERROR_OUTCOMES


def _status(row: Mapping[str, Any], name: str) -> Status | None:
    v = row.get(f"v_{name}")
    return None if v in (None, "") else Status(v)


def _undecided(row: Mapping[str, Any], name: str) -> bool:
    return _status(row, name) in (None, Status.UNKNOWN)


def point_text(point: Mapping[str, Any], varied: Sequence[str] = ()) -> str:
    """``x=3.49, y=-8.38, heading_deg=...``: a point in words, the start position (x, y) and
    the ``varied`` inputs (every input when none are named)."""
    names = [n for n in ("x", "y") if n in point] + [n for n in varied if n in point]
    names = list(dict.fromkeys(names)) if varied else list(point)
    return ", ".join(f"{k}={float(point[k]):.6g}" for k in names)


# -- results ----------------------------------------------------------------------------------

@dataclass
class PropertySearch:
    """What the envelope search found for one property (see the module docstring)."""

    name: str
    expected: Status
    status: Status
    reason: str
    runs: int                              # completed runs judged on it (the evidence)
    guided_runs: int                       # of them, optimizer-guided (any property's search)
    searched_runs: int                     # the guided runs spent on this property's search
    violations: int                        # runs that were counterexamples
    unknown_runs: int                      # completed runs where it was undecided
    min_margin: float | None               # smallest margin towards the expectation
    worst_point: dict[str, float] | None   # where (the worst violating point when violated)
    replay: str | None                     # the `hybridverify simulate` command of that point
    counterexample: dict[str, Any] | None = None   # time, mode, state of the violation

    @property
    def verdict(self) -> Verdict:
        """The :class:`~hybridverify.verdicts.Verdict` record, evidence ``search``."""
        details = {"runs": self.runs, "guided_runs": self.guided_runs,
                   "worst_point": self.worst_point, "replay": self.replay}
        return Verdict(self.status, self.min_margin, self.reason, details,
                       evidence=Evidence.SEARCH)

    def to_json(self) -> dict[str, Any]:
        return clean_json({
            "verdict": self.status, "evidence": Evidence.SEARCH, "expected": self.expected,
            "reason": self.reason, "runs": self.runs, "guided_runs": self.guided_runs,
            "searched_runs": self.searched_runs, "violations": self.violations,
            "unknown_runs": self.unknown_runs, "min_margin": self.min_margin,
            "worst_point": self.worst_point, "replay": self.replay,
            "counterexample": self.counterexample})


@dataclass
class EnvelopeResult:
    """The envelope search of one problem: its runs and a :class:`PropertySearch` each."""

    problem: str
    base_case: int | str
    claim: str
    not_claimed: list[str]                 # properties the claim leaves out: not searched
    dims: list[dict[str, Any]]
    seed: int
    planned: int
    budget_note: str | None                # why fewer runs were made than planned
    sample_runs: int
    guided_runs: int
    errors: list[dict[str, Any]]           # failed runs: point, outcome, error text
    properties: dict[str, PropertySearch]
    envelope: dict[str, Any]               # Envelope.to_dict()
    executor: str
    wall_seconds: float
    rows: list[dict[str, Any]] = field(default_factory=list, repr=False)   # for the map
    worst_runs: dict[str, CaseResult] = field(default_factory=dict, repr=False)  # replays

    @property
    def runs(self) -> int:
        """Every run made (completed or failed)."""
        return self.sample_runs + self.guided_runs

    @property
    def completed(self) -> int:
        return self.runs - len(self.errors)

    @property
    def status(self) -> Status:
        """The Kleene combination of the property verdicts (``unknown`` is never rounded up)."""
        return combine(p.status for p in self.properties.values())

    def counterexamples(self) -> list[dict[str, Any]]:
        """One entry per violated property, in the shape of the case counterexamples."""
        out = []
        for name, p in self.properties.items():
            if p.status is not Status.VIOLATED:
                continue
            ce = dict(p.counterexample or {})
            out.append({"case": "envelope", "property": name, "verdict": Status.VIOLATED,
                        "expected": p.expected, "evidence": Evidence.SEARCH,
                        "reason": p.reason, "point": p.worst_point, "replay": p.replay,
                        "margin": p.min_margin, **ce})
        return out

    def to_json(self) -> dict[str, Any]:
        return clean_json({
            "evidence": Evidence.SEARCH, "meaning": EVIDENCE_MEANING[Evidence.SEARCH],
            "verdict": self.status, "claim": self.claim, "base_case": self.base_case,
            "not_claimed": self.not_claimed,
            "dims": self.dims, "seed": self.seed, "planned_runs": self.planned,
            "budget_note": self.budget_note,
            "runs": self.runs, "completed_runs": self.completed,
            "sample_runs": self.sample_runs, "guided_runs": self.guided_runs,
            "errors": len(self.errors), "error_runs": self.errors,
            "properties": {n: p.to_json() for n, p in self.properties.items()},
            "executor": self.executor, "wall_seconds": self.wall_seconds,
            "envelope": self.envelope})


# -- the search --------------------------------------------------------------------------------

def _key(point: Mapping[str, float]) -> str:
    return json.dumps({k: float(v) for k, v in sorted(point.items())}, sort_keys=True)


class _Search:
    """The runs of one envelope search, keyed by their (rounded) point: a point already
    simulated is free, so the optimizer's revisits cost nothing."""

    def __init__(self, problem_ref: str, envelope: Any, executor: Any,
                 timeout: float | None, progress: Progress | None) -> None:
        self.problem_ref = problem_ref
        self.envelope = envelope
        self.executor = executor            # an open executor (search.executors)
        self.timeout = timeout
        self.progress = progress
        self.rows: dict[str, dict[str, Any]] = {}
        self.order: list[str] = []
        self.new_runs = 0
        self.failed = 0

    def _task(self, index: int, phase: str, point: Mapping[str, float]) -> RunTask:
        return RunTask.for_inputs(self.problem_ref, self.envelope.base_case, _key(point),
                                  index, phase, self.envelope.inputs(point),
                                  timeout=self.timeout)

    def run(self, points: Sequence[Mapping[str, float]], phase: str, limit: int) -> int:
        """Simulate the points not yet run (at most ``limit`` new ones); how many ran."""
        tasks, fresh = [], set()
        for point in points:
            key = _key(point)
            if key in self.rows or key in fresh or len(fresh) >= limit:
                continue
            fresh.add(key)
            tasks.append(self._task(len(self.order) + len(tasks), phase, point))
        if not tasks:
            return 0
        rows = run_tasks(run_task, tasks, executor=self.executor, timeout=self.timeout)
        wanted = {_key(p): dict(p) for p in points}
        for task, row in zip(tasks, rows):
            row = dict(row)
            row["phase"] = phase
            row["point"] = wanted[task.key]
            row["inputs"] = {"data": task.data, "events": list(task.events),
                             "factors": task.factors}
            self.rows[task.key] = row
            self.order.append(task.key)
            self.failed += 1 if _failed(row) else 0
        self.new_runs += len(tasks)
        if self.progress is not None:
            self.progress(f"envelope: {self.new_runs} runs ({phase})"
                          + (f", {self.failed} failed" if self.failed else ""))
        return len(tasks)

    def done(self) -> list[dict[str, Any]]:
        """Every row, in the order the runs were made."""
        return [self.rows[k] for k in self.order]

    def scored(self, target: PropertyTarget) -> list[tuple[float, dict[str, Any]]]:
        """(score, row) of every completed run for ``target``, worst first."""
        out = [(target.score(r), r) for r in self.done() if not _failed(r)]
        return sorted(out, key=lambda sr: sr[0])


def _budget_split(total: int, parts: int) -> list[int]:
    base, extra = divmod(max(0, total), max(1, parts))
    return [base + (1 if i < extra else 0) for i in range(parts)]


def _first_population(search: _Search, target: PropertyTarget, pop: int,
                      seed: int) -> np.ndarray:
    """The ``pop`` worst runs so far for ``target`` in the unit cube, fresh Sobol' points
    filling up when there are fewer runs."""
    dims = len(search.envelope.dims)
    seeds = [_unit_of(search.envelope, r["point"]) for _, r in search.scored(target)[:pop]]
    if len(seeds) < pop:
        seeds += list(sobol(pop - len(seeds), dims, seed + 7919))
    return np.clip(np.array(seeds, dtype=float).reshape(pop, dims), 0.0, 1.0)


def _falsify(search: _Search, target: PropertyTarget, budget: int, seed: int) -> int:
    """Differential evolution on the target property's margin, restarted from the worst runs
    while it stops early with budget left (revisited points are free); the runs it spent."""
    dims = len(search.envelope.dims)
    if budget <= 0 or dims == 0:
        return 0
    pop = population_size(budget, dims)

    def evaluate(units: Sequence[np.ndarray], limit: int) -> tuple[list[float], int]:
        points = [search.envelope.point(np.asarray(u, dtype=float)) for u in units]
        new = search.run(points, f"{GUIDED}:{target.name}", limit)
        rows = [search.rows.get(_key(p)) for p in points]
        return [BAD if r is None else target.score(r) for r in rows], new

    spent = 0
    for restart in range(RESTARTS):
        start = _first_population(search, target, pop, seed + restart)
        result = minimise(evaluate, start, dims, budget - spent, seed + 7919 * restart)
        spent += int(result.new_runs)
        if spent >= budget or result.new_runs == 0:
            break
    return spent


def _unit_of(envelope: Any, point: Mapping[str, float]) -> np.ndarray:
    """The unit-cube coordinates of a point of the envelope (the inverse of ``point``)."""
    out = []
    for d in envelope.dims:
        span = float(d.hi) - float(d.lo)
        v = float(point.get(d.name, d.lo))
        out.append(0.0 if span <= 0 else (v - float(d.lo)) / span)
    return np.clip(np.array(out, dtype=float), 0.0, 1.0)


def _property_result(search: _Search, target: PropertyTarget, searched: int,
                     problem: str) -> PropertySearch:
    name, expected = target.name, target.expected
    rows = search.done()
    done = [r for r in rows if not _failed(r)]
    guided = sum(1 for r in done if str(r.get("phase", "")).startswith(GUIDED))
    failed = len(rows) - len(done)
    undecided = [r for r in done if _undecided(r, name)]
    bad = [r for r in done if target.violated(r)]
    numeric = sorted(((target.score(r), r) for r in done
                      if not _undecided(r, name) and r.get(f"m_{name}") is not None),
                     key=lambda sr: sr[0])
    pick = min(((target.score(r), r) for r in bad), key=lambda sr: sr[0]) \
        if bad else (numeric[0] if numeric else None)
    margin = None if pick is None or pick[1].get(f"m_{name}") is None else pick[0]
    point = None if pick is None else dict(pick[1]["point"])
    replay = None if point is None else search.envelope.replay(problem, point)
    of_n = f"{len(done)} run{'s' if len(done) != 1 else ''}"
    how = f"{guided} optimizer-guided"
    where = "" if point is None else \
        f" at {point_text(point, [d.name for d in search.envelope.dims])}"
    m_text = "" if margin is None else f"margin {margin:.4g}"
    if bad:
        status = Status.VIOLATED
        reason = (f"counterexample found in the envelope: {len(bad)} of {of_n} violate it"
                  f" (expected {expected}); worst {m_text or 'run'}{where}")
    elif not done:
        status = Status.UNKNOWN
        reason = f"no run completed ({failed} failed): no evidence from the envelope"
    elif undecided or failed:
        status = Status.UNKNOWN
        parts = []
        if undecided:
            parts.append(f"{len(undecided)} of {of_n} undecided (unknown)")
        if failed:
            parts.append(f"{failed} run{'s' if failed != 1 else ''} failed (not evidence)")
        reason = ("not decided over the envelope: " + ", ".join(parts)
                  + f"; no counterexample found in the {len(done) - len(undecided)} decided "
                    "runs")
    else:
        status = Status.HOLDS
        smallest = (f"; smallest margin {margin:.4g}{where}" if margin is not None
                    else "; it held vacuously in every run (no margin)")
        reason = (f"no counterexample found in {of_n} ({how}){smallest}. Search evidence, "
                  "not a proof: points between the runs were not checked")
    return PropertySearch(name=name, expected=expected, status=status, reason=reason,
                          runs=len(done), guided_runs=guided, searched_runs=searched,
                          violations=len(bad), unknown_runs=len(undecided),
                          min_margin=margin, worst_point=point, replay=replay)


def envelope_case(automaton: Automaton, point: Mapping[str, float]) -> tuple[Case, Any]:
    """The case one envelope point runs: the base case with the point's inputs
    (``Envelope.inputs``), and the perturbed LAUV when it scales factors (else None)."""
    envelope = automaton.envelope
    inputs = envelope.inputs(point)
    base = select_cases(automaton, envelope.base_case)[0]
    return case_for_inputs(base, inputs.data, inputs.events, inputs.factors)


def replay_point(automaton: Automaton, point: Mapping[str, float]) -> CaseResult:
    """One envelope point simulated again in this process (the worst case's trajectory, the
    time and mode of its violation), with its own reach tube."""
    from hybridverify.check import tubes
    case, lauv = envelope_case(automaton, point)
    return run_case(automaton, case, tube=tubes.tube_for_case(automaton, case, cache=False),
                    lauv=lauv)


def _counterexample(result: CaseResult, name: str) -> dict[str, Any]:
    p = result.properties.get(name)
    out: dict[str, Any] = {"replayed_verdict": None if p is None else p.status,
                           "outcome": result.outcome}
    if p is not None and p.counterexample is not None:
        ce = p.counterexample.to_dict()
        out.update(time=ce["time"], mode=ce["mode"], values=ce["values"])
    return out


def _replay_worker(problem_ref: str, point: dict[str, float]) -> CaseResult:
    """:func:`replay_point` in a worker process (the problem loaded once per process)."""
    from hybridverify.check.run_task import load_once
    return replay_point(load_once(problem_ref), point)


def _replays(automaton: Automaton, problem_ref: str, pool: Any,
             points: Mapping[str, Mapping[str, float]]) -> dict[str, CaseResult]:
    """Each property's worst point simulated again, every distinct point once, in the pool's
    workers side by side (the same run as :func:`replay_point` here: the same function of
    the same inputs); a point whose worker fails is replayed here."""
    keyed: dict[str, Any] = {}
    for name, point in points.items():
        k = _key(point)
        if k not in keyed:
            keyed[k] = pool.submit(_replay_worker, problem_ref, dict(point))
    out: dict[str, CaseResult] = {}
    done: dict[str, CaseResult] = {}
    for name, point in points.items():
        k = _key(point)
        if k not in done:
            try:
                done[k] = keyed[k].result()
            except Exception:           # a dead worker, a cancelled future: replay it here
                done[k] = replay_point(automaton, point)
        out[name] = done[k]
    return out


def search_envelope(automaton: Automaton, problem_ref: str, *, runs: int | None = None,
                    seed: int = 0, executor: str = "local", jobs: int | None = None,
                    scheduler: str | None = None, progress: Progress | None = None,
                    timeout: float | None = 120.0, pool: Any = None,
                    replay_all: bool = False) -> EnvelopeResult:
    """Search the envelope of ``automaton`` with ``runs`` runs (default: the file's); see the
    module docstring.  ``executor`` is ``local`` or ``dask`` (``jobs`` workers, ``scheduler``
    for a running cluster), opened once for the whole search, or ``pool``, an executor
    already open (``search.executors.open_executor``) that the search uses and leaves open;
    ``timeout`` bounds one run (s).  The worst run of each violated property is simulated
    again in the executor, for its counterexample's time and mode; with ``replay_all`` the
    worst run of every property is (``worst_runs``: the report's worst cases, which would
    otherwise be replayed one after the other when the report is made).
    InputError when the automaton declares no envelope."""
    envelope = getattr(automaton, "envelope", None)
    if envelope is None:
        raise InputError("the automaton declares no [envelope] to search",
                         file=automaton.source, hint="add an [envelope] table, or run "
                                                     "check with --no-envelope")
    total = int(envelope.runs if runs is None else runs)
    if total < 1:
        raise InputError(f"--envelope-runs must be at least 1, got {total}")
    check_executor(executor, scheduler)
    t0 = time.perf_counter()
    base = select_cases(automaton, envelope.base_case)[0]
    expected = property_expectations(automaton, base)
    claimed = tuple(getattr(envelope, "properties", None) or expected)
    targets = [PropertyTarget(n, expected[n]) for n in expected if n in claimed]
    own = pool is None
    if own:
        pool = open_executor(executor, jobs, scheduler, PRELOAD)
    interrupted = False
    try:
        description = pool.describe()
        search = _Search(problem_ref, envelope, pool, timeout, progress)
        searched, note = _run_search(search, targets, total, seed)
        props = {t.name: _property_result(search, t, searched[t.name], problem_ref)
                 for t in targets}
        worst_runs = _replays(automaton, problem_ref, pool,
                              {n: p.worst_point for n, p in props.items()
                               if p.worst_point is not None
                               and (replay_all or p.status is Status.VIOLATED)})
    except KeyboardInterrupt:
        interrupted = True
        raise
    finally:
        if own:
            pool.close(cancel=interrupted)
    for name, p in props.items():
        if p.status is Status.VIOLATED and name in worst_runs:
            p.counterexample = _counterexample(worst_runs[name], name)
    errors = [{"point": r["point"], "outcome": r.get("outcome"), "error": r.get("error", "")}
              for r in search.done() if _failed(r)]
    dims_json = [{"name": d.name, "lo": float(d.lo), "hi": float(d.hi), "unit": d.unit}
                 for d in envelope.dims]
    sample_runs = sum(1 for r in search.done() if r["phase"] == SAMPLE)
    return EnvelopeResult(
        problem=automaton.name, base_case=envelope.base_case, claim=str(envelope.claim),
        not_claimed=[n for n in expected if n not in claimed],
        dims=dims_json, seed=int(seed), planned=total, budget_note=note,
        sample_runs=sample_runs,
        guided_runs=search.new_runs - sample_runs, errors=errors, properties=props,
        envelope=envelope.to_dict(), executor=description,
        wall_seconds=time.perf_counter() - t0,
        rows=[_map_row(r, targets) for r in search.done()], worst_runs=worst_runs)


def _run_search(search: _Search, targets: Sequence[PropertyTarget], total: int,
                seed: int) -> tuple[dict[str, int], str | None]:
    """Coverage, then falsification of each property; the guided runs each one spent, and
    why fewer runs than ``total`` were made (None when all were)."""
    envelope = search.envelope
    dims = len(envelope.dims)
    n_cover = total if dims == 0 or total < 2 else max(1, total // 2)
    points = ([envelope.point(u) for u in sobol(n_cover, dims, seed)] if dims
              else [envelope.point([])])
    search.run(points, SAMPLE, n_cover)

    def falsified(target: PropertyTarget) -> bool:
        return any(target.violated(r) for r in search.done())

    searched = {t.name: 0 for t in targets}
    left = total - search.new_runs
    for i, target in enumerate(targets):
        if left <= 0 or dims == 0:
            break
        open_ = [t for t in targets[i:] if not falsified(t)]
        if target not in open_:
            continue                          # already a counterexample: its share moves on
        spent = _falsify(search, target, _budget_split(left, len(open_))[0], seed + 1 + i)
        searched[target.name] = spent
        left -= spent
    left = total - search.new_runs
    if left > 0 and dims and not all(map(falsified, targets)):
        # the optimizer converged with budget left: the rest is more coverage, the Sobol'
        # sequence continued, so that the runs asked for are the runs made
        more = [envelope.point(u) for u in sobol(n_cover + left, dims, seed)[n_cover:]]
        search.run(more, SAMPLE, left)
    if search.new_runs >= total:
        return searched, None
    if dims == 0:
        return searched, "the envelope varies nothing: one run is all of it"
    if all(map(falsified, targets)):
        return searched, "every claimed property already had a counterexample"
    return searched, ("the optimizer converged and the continued coverage repeated points "
                      "already run")


def _map_row(row: Mapping[str, Any], targets: Sequence[PropertyTarget]) -> dict[str, Any]:
    """A run for the envelope's verdict map: its point, its start position (x, y of the
    case data when the run drives vehicles), its outcome and its properties judged against
    the base case's expectations, combined."""
    out: dict[str, Any] = {**dict(row["point"]), "phase": row.get("phase"),
                           "outcome": row.get("outcome")}
    pos = (row.get("inputs") or {}).get("data", {}).get("auv_position")
    if pos is not None:
        out["x"], out["y"] = float(pos[0]), float(pos[1])
    if _failed(row):
        out["verdict"] = Status.UNKNOWN
    else:
        out["verdict"] = combine(Status.UNKNOWN if _undecided(row, t.name)
                                 else Status.VIOLATED if t.violated(row) else Status.HOLDS
                                 for t in targets)
    for t in targets:
        out[f"v_{t.name}"], out[f"m_{t.name}"] = row.get(f"v_{t.name}"), row.get(f"m_{t.name}")
    return out
