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
          2. *Falsification*: the other half is split over the properties.  For each property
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
from hybridverify.check.run import run_case, select_cases, with_overrides
from hybridverify.check.results import CaseResult, clean_json
from hybridverify.errors import InputError
from hybridverify.verdicts import EVIDENCE_MEANING, Evidence, Status, Verdict, combine

__all__ = ["PropertySearch", "EnvelopeResult", "search_envelope", "envelope_case",
           "replay_point",
           "property_expectations", "point_text"]

Progress = Callable[[str], None]
BAD = 1e12            # the score of a run without a verdict (failed): never the worst case
VACUOUS = 1e6         # the score of a property that holds vacuously (no margin)
SAMPLE, GUIDED = "sample", "guided"


# -- what a run says about a property ----------------------------------------------------------

def property_expectations(automaton: Automaton, base: Case) -> dict[str, Status]:
    """Each property's expected verdict in the envelope's base case (the case's ``expect``,
    else the property's): the sign of its margin in the search."""
    overrides = dict(base.expect or {})
    return {p.name: Status(overrides.get(p.name, p.expect) or Status.HOLDS)
            for p in automaton.properties}


def _failed(row: Mapping[str, Any]) -> bool:
    from hybridverify.search.runner import ERROR_OUTCOMES
    return row.get("outcome") in ERROR_OUTCOMES


def _status(row: Mapping[str, Any], name: str) -> Status | None:
    v = row.get(f"v_{name}")
    return None if v in (None, "") else Status(v)


def score(row: Mapping[str, Any], name: str, expected: Status) -> float:
    """Lower is worse for property ``name``: its margin towards the expectation (minus the
    margin for a property expected to fail), 0 for an undecided run (as bad as the
    boundary), :data:`VACUOUS` for a vacuous hold, :data:`BAD` for a failed run."""
    if _failed(row):
        return BAD
    status = _status(row, name)
    if status is None or status is Status.UNKNOWN:
        return 0.0
    margin = row.get(f"m_{name}")
    if margin is None or (isinstance(margin, float) and not math.isfinite(margin)):
        return VACUOUS if status == expected else -1e-9
    return float(margin) if expected is not Status.VIOLATED else -float(margin)


def violates(row: Mapping[str, Any], name: str, expected: Status) -> bool:
    """Whether the run is a counterexample: a decided verdict other than the expected one."""
    if _failed(row):
        return False
    status = _status(row, name)
    return status is not None and status is not Status.UNKNOWN and status != expected


def point_text(point: Mapping[str, Any], limit: int = 8) -> str:
    """``x=3.49, y=-8.38, ...``: a point in words (the first ``limit`` inputs)."""
    items = list(point.items())
    text = ", ".join(f"{k}={float(v):.6g}" for k, v in items[:limit])
    return text + (", ..." if len(items) > limit else "")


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
    dims: list[dict[str, Any]]
    seed: int
    planned: int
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
            "dims": self.dims, "seed": self.seed, "planned_runs": self.planned,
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

    def __init__(self, automaton: Automaton, problem_ref: str, envelope: Any, *,
                 executor: str, jobs: int | None, scheduler: str | None,
                 timeout: float | None, progress: Progress | None) -> None:
        self.automaton = automaton
        self.problem_ref = problem_ref
        self.envelope = envelope
        self.executor, self.jobs, self.scheduler = executor, jobs, scheduler
        self.timeout = timeout
        self.progress = progress
        self.rows: dict[str, dict[str, Any]] = {}
        self.order: list[str] = []
        self.new_runs = 0
        self.failed = 0

    def _task(self, index: int, phase: str, point: Mapping[str, float]):
        from hybridverify.check.run_task import RunTask
        inputs = self.envelope.inputs(point)
        return RunTask(problem=self.problem_ref, case=self.envelope.base_case,
                       key=_key(point), index=index, phase=phase, data=dict(inputs.data),
                       factors=dict(inputs.factors), timeout=self.timeout,
                       events=tuple(inputs.events))

    def run(self, points: Sequence[Mapping[str, float]], phase: str, limit: int) -> int:
        """Simulate the points not yet run (at most ``limit`` new ones); how many ran."""
        from hybridverify.check.run_task import run_task
        from hybridverify.search.runner import run_tasks
        tasks, fresh = [], set()
        for point in points:
            key = _key(point)
            if key in self.rows or key in fresh or len(fresh) >= limit:
                continue
            fresh.add(key)
            tasks.append(self._task(len(self.order) + len(tasks), phase, point))
        if not tasks:
            return 0
        rows = run_tasks(run_task, tasks, executor=self.executor, jobs=self.jobs,
                         scheduler=self.scheduler, timeout=self.timeout)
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

    def scored(self, name: str, expected: Status) -> list[tuple[float, dict[str, Any]]]:
        """(score, row) of every completed run, worst first."""
        out = [(score(r, name, expected), r) for r in (self.rows[k] for k in self.order)
               if not _failed(r)]
        return sorted(out, key=lambda sr: sr[0])


def _budget_split(total: int, parts: int) -> list[int]:
    base, extra = divmod(max(0, total), max(1, parts))
    return [base + (1 if i < extra else 0) for i in range(parts)]


def _falsify(search: _Search, name: str, expected: Status, budget: int, seed: int) -> int:
    """Differential evolution on property ``name``'s margin; the guided runs it spent."""
    from hybridverify.search.falsify import minimise, population_size
    from hybridverify.search.sampling import sobol
    dims = len(search.envelope.dims)
    if budget <= 0 or dims == 0:
        return 0
    pop = population_size(budget, dims)
    worst = [r["point"] for _, r in search.scored(name, expected)[:pop]]
    seeds = [_unit_of(search.envelope, p) for p in worst]
    if len(seeds) < pop:                       # fresh points fill the first population
        seeds += list(sobol(pop - len(seeds), dims, seed + 7919))
    seeds_arr = np.clip(np.array(seeds, dtype=float).reshape(pop, dims), 0.0, 1.0)

    def evaluate(units: Sequence[np.ndarray], limit: int) -> tuple[list[float], int]:
        points = [search.envelope.point(np.asarray(u, dtype=float)) for u in units]
        new = search.run(points, f"{GUIDED}:{name}", limit)
        scores = []
        for p in points:
            row = search.rows.get(_key(p))
            scores.append(BAD if row is None else score(row, name, expected))
        return scores, new

    result = minimise(evaluate, seeds_arr, dims, budget, seed)
    return int(result.new_runs)


def _unit_of(envelope: Any, point: Mapping[str, float]) -> np.ndarray:
    """The unit-cube coordinates of a point of the envelope (the inverse of ``point``)."""
    out = []
    for d in envelope.dims:
        span = float(d.hi) - float(d.lo)
        v = float(point.get(d.name, d.lo))
        out.append(0.0 if span <= 0 else (v - float(d.lo)) / span)
    return np.clip(np.array(out, dtype=float), 0.0, 1.0)


def _property_result(search: _Search, name: str, expected: Status, searched: int,
                     problem: str) -> PropertySearch:
    rows = [search.rows[k] for k in search.order]
    done = [r for r in rows if not _failed(r)]
    guided = sum(1 for r in done if str(r.get("phase", "")).startswith(GUIDED))
    failed = len(rows) - len(done)
    undecided = [r for r in done if _status(r, name) in (None, Status.UNKNOWN)]
    bad = [r for r in done if violates(r, name, expected)]
    numeric = [(score(r, name, expected), r) for r in done
               if _status(r, name) not in (None, Status.UNKNOWN)
               and r.get(f"m_{name}") is not None]
    numeric.sort(key=lambda sr: sr[0])
    pick = min(((score(r, name, expected), r) for r in bad), key=lambda sr: sr[0]) \
        if bad else (numeric[0] if numeric else None)
    margin = None if pick is None or pick[1].get(f"m_{name}") is None else pick[0]
    point = None if pick is None else dict(pick[1]["point"])
    replay = None if point is None else search.envelope.replay(problem, point)
    of_n = f"{len(done)} run{'s' if len(done) != 1 else ''}"
    how = f"{guided} optimizer-guided"
    where = "" if point is None else f" at {point_text(point)}"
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
    case = with_overrides(base, dict(inputs.data), list(inputs.events) or None)
    lauv = None
    if inputs.factors:
        from hybridverify.vehicles import LAUV
        lauv = LAUV().scaled(dict(inputs.factors))
    return case, lauv


def replay_point(automaton: Automaton, point: Mapping[str, float]) -> CaseResult:
    """One envelope point simulated again in this process (the worst case's trajectory, the
    time and mode of its violation), with its own reach tube."""
    from hybridverify.check import tubes
    case, lauv = envelope_case(automaton, point)
    return run_case(automaton, case, tube=tubes.tube_for_case(automaton, case), lauv=lauv)


def _counterexample(result: CaseResult, name: str) -> dict[str, Any]:
    p = result.properties.get(name)
    out: dict[str, Any] = {"replayed_verdict": None if p is None else p.status,
                           "outcome": result.outcome}
    if p is not None and p.counterexample is not None:
        ce = p.counterexample.to_dict()
        out.update(time=ce["time"], mode=ce["mode"], values=ce["values"])
    return out


def search_envelope(automaton: Automaton, problem_ref: str, *, runs: int | None = None,
                    seed: int = 0, executor: str = "local", jobs: int | None = None,
                    scheduler: str | None = None, progress: Progress | None = None,
                    timeout: float | None = 120.0) -> EnvelopeResult:
    """Search the envelope of ``automaton`` with ``runs`` runs (default: the file's); see the
    module docstring.  InputError when the automaton declares no envelope."""
    from hybridverify.search.sampling import sobol
    envelope = getattr(automaton, "envelope", None)
    if envelope is None:
        raise InputError("the automaton declares no [envelope] to search",
                         file=automaton.source, hint="add an [envelope] table, or run "
                                                     "check with --no-envelope")
    t0 = time.perf_counter()
    total = int(envelope.runs if runs is None else runs)
    if total < 1:
        raise InputError(f"--envelope-runs must be at least 1, got {total}")
    base = select_cases(automaton, envelope.base_case)[0]
    expected = property_expectations(automaton, base)
    search = _Search(automaton, problem_ref, envelope, executor=executor, jobs=jobs,
                     scheduler=scheduler, timeout=timeout, progress=progress)
    dims = len(envelope.dims)
    n_cover = total if dims == 0 or total < 2 else max(1, total // 2)
    points = [envelope.point(u) for u in sobol(n_cover, max(dims, 1), seed)] if dims \
        else [envelope.point([])]
    search.run(points, SAMPLE, n_cover)
    sample_runs = search.new_runs
    names = list(expected)
    searched = {n: 0 for n in names}
    left = total - search.new_runs
    for i, name in enumerate(names):
        if left <= 0 or dims == 0:
            break
        if any(violates(r, name, expected[name]) for r in search.rows.values()):
            continue                          # already a counterexample: its share moves on
        todo = [n for n in names[i:] if not any(violates(r, n, expected[n])
                                                 for r in search.rows.values())]
        share = _budget_split(left, len(todo))[0]
        spent = _falsify(search, name, expected[name], share, seed + 1 + i)
        searched[name] = spent
        left -= spent
    problem = problem_ref
    props = {n: _property_result(search, n, expected[n], searched[n], problem) for n in names}
    worst_runs: dict[str, CaseResult] = {}
    for name, p in props.items():
        if p.status is Status.VIOLATED and p.worst_point is not None:
            replayed = replay_point(automaton, p.worst_point)
            worst_runs[name] = replayed
            p.counterexample = _counterexample(replayed, name)
    errors = [{"point": r["point"], "outcome": r.get("outcome"), "error": r.get("error", "")}
              for r in (search.rows[k] for k in search.order) if _failed(r)]
    dims_json = [{"name": d.name, "lo": float(d.lo), "hi": float(d.hi), "unit": d.unit}
                 for d in envelope.dims]
    return EnvelopeResult(
        problem=automaton.name, base_case=envelope.base_case, claim=str(envelope.claim),
        dims=dims_json, seed=int(seed), planned=total, sample_runs=sample_runs,
        guided_runs=search.new_runs - sample_runs, errors=errors, properties=props,
        envelope=envelope.to_dict(), executor=_describe(executor, jobs, scheduler),
        wall_seconds=time.perf_counter() - t0,
        rows=[_map_row(search.rows[k], expected) for k in search.order],
        worst_runs=worst_runs)


def _describe(executor: str, jobs: int | None, scheduler: str | None) -> str:
    where = f" ({scheduler})" if scheduler else ""
    return f"{executor}{where}, {jobs or 'all'} workers"


def _map_row(row: Mapping[str, Any], expected: Mapping[str, Status]) -> dict[str, Any]:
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
        statuses = []
        for name, exp in expected.items():
            s = _status(row, name)
            statuses.append(Status.UNKNOWN if s in (None, Status.UNKNOWN)
                            else Status.HOLDS if s == exp else Status.VIOLATED)
        out["verdict"] = combine(statuses)
    for name in expected:
        out[f"v_{name}"], out[f"m_{name}"] = row.get(f"v_{name}"), row.get(f"m_{name}")
    return out
