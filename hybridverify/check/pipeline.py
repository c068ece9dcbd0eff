"""The pipeline behind `hybridverify check`: validate -> reach -> simulate -> certify -> verdicts.

1. Load the automaton and run its static checks (the loader refuses bad files).
2. Compute (or load from the cache) the reach tube of every case that needs one.
3. Simulate every case, in parallel over ``jobs`` processes, and judge its properties.
3a. With ``envelope=True``, search the problem's declared envelope
   (:func:`hybridverify.check.envelope_search.search_envelope`, docs/check.md): coverage
   runs, then falsification of every property; a counterexample anywhere makes the property
   violated.  No counterexample is search evidence, not a proof.
4. Issue the certificate: the regulation layer's claims (Lyapunov LMIs, sliding and
   cross-track sliding conditions, matching) and Theorem 6 on every docked trace that went
   through the reach tube.
5. Combine: a problem holds when every case property holds (or fails as expected), every
   envelope property has no counterexample and no undecided run, and every gating
   certificate property holds.  ``unknown`` is never rounded up.

With the envelope searched, its executor is opened first and shared: a worker issues the
regulation claims (the LMI solutions from their cache when it holds them, re-checked) while
the tubes are computed here, then the cases run in the workers, then the search; the other
claims are issued in a thread of this process meanwhile.  The results are the same functions of the same
inputs, gathered in the same order, so the overlap changes no verdict, number or byte
(docs/check.md, "Phases and what overlaps").

The matching condition (2.92) is recorded, not gating: it is a structural fact about where the
current enters (through the kinematics, so it is unmatched in the cross-track error and the
depth), and the safety argument here does not rest on it; the reach tube bounds the current's
effect directly.  The thesis assumes it holds (sections 4.9.1, 4.10.1); it does not.
"""

from __future__ import annotations

import os
import platform
import sys
import time
from collections.abc import Callable
import threading
from concurrent.futures import CancelledError, Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Any

from hybridverify import __version__
from hybridverify.automata.model import Automaton
from hybridverify.check.envelope_search import search_envelope
from hybridverify.check.tube_bridge_bounds import attainability_series
from hybridverify.check.problem_result import CertificateProperty, CheckResult
from hybridverify.check.results import CaseResult
from hybridverify.check.run import load_problem, run_case, select_cases, uses_vehicles
from hybridverify.check.run_task import PRELOAD, warm
from hybridverify.check.tubes import needs_tube, spec_for_case, tube_for_case
from hybridverify.data_files import resolve_data_file
from hybridverify.search.executors import check_executor, open_executor
from hybridverify.tube_view import TubeView

Progress = Callable[[str], None]
_REGULATION: dict[str, Any] = {}
_REGULATION_LOCK = threading.Lock()


def _quiet(_: str) -> None:
    pass


def _run_worker(path: str, case_key: str) -> CaseResult:
    """One case in a worker process (the tube comes from the disk cache)."""
    automaton = load_problem(path)
    case = select_cases(automaton, case_key)[0]
    return run_case(automaton, case, tube=tube_for_case(automaton, case))


def submit_cases(pool: Any, automaton, cases) -> list[Future]:
    """The cases submitted to an open executor (``search.executors``), one future each: they
    run while the parent goes on (docs/check.md, "Phases and what overlaps")."""
    return [pool.submit(_run_worker, automaton.source, str(c.key)) for c in cases]


def collect_cases(futures: list[Future], automaton, cases, tubes: dict[str, TubeView],
                  progress: Progress) -> list[CaseResult]:
    """The case results in case order.  A case whose worker died (a broken pool) runs
    again here, so the results are the cases' whatever happened to the pool."""
    results = []
    for c, f in zip(cases, futures):
        try:
            results.append(f.result())
        except (BrokenProcessPool, CancelledError):
            results.append(run_case(automaton, c, tube=tubes.get(str(c.key))))
        progress(f"case {str(c.key)}: {results[-1].outcome}")
    return results


def run_cases(automaton, cases, tubes: dict[str, TubeView], jobs: int,
              progress: Progress) -> list[CaseResult]:
    """Simulate the cases, over ``jobs`` processes when more than one."""
    if jobs > 1 and len(cases) > 1:
        with ProcessPoolExecutor(max_workers=min(jobs, len(cases))) as pool:
            futures = [pool.submit(_run_worker, automaton.source, str(c.key)) for c in cases]
            results = []
            for c, f in zip(cases, futures):
                results.append(f.result())
                progress(f"case {str(c.key)}: {results[-1].outcome}")
            return results
    results = []
    for c in cases:
        results.append(run_case(automaton, c, tube=tubes.get(str(c.key))))
        progress(f"case {str(c.key)}: {results[-1].outcome}")
    return results


def regulation_claims() -> list:
    """The regulation layer's claims (the same for every problem: computed once per process;
    the LMI solutions come from the on-disk solution cache when it holds them, each claim
    built on one re-checked by the independent checker: ``certificates/solution_cache.py``)."""
    with _REGULATION_LOCK:
        if "claims" not in _REGULATION:
            from hybridverify.certificates.document import issue
            from hybridverify.control.autopilot import LAUVAutopilot
            ap = LAUVAutopilot()
            _REGULATION["claims"] = (
                issue("lyapunov_lmi", autopilot=ap, cache=True)
                + issue("sliding_condition", autopilot=ap)
                + issue("crosstrack_sliding", autopilot=ap)
                + issue("matching", vehicle=ap.vehicle, U0=ap.gains.design_speed))
        return list(_REGULATION["claims"])


def _regulation_worker() -> list:
    """:func:`regulation_claims` in a worker process (picklable plain claims)."""
    return regulation_claims()


def adopt_regulation_claims(future: Future) -> None:
    """Take the regulation claims a worker issued (:func:`_regulation_worker`) as this
    process's; issue them here when the worker failed.  The same claims either way: the
    same function of the same inputs."""
    try:
        claims = future.result()
    except Exception:                   # a dead worker, a cancelled future: issue them here
        claims = None
    with _REGULATION_LOCK:
        if claims is not None and "claims" not in _REGULATION:
            _REGULATION["claims"] = list(claims)
    regulation_claims()


def problem_claims(automaton, cases: list[CaseResult],
                   tubes: dict[str, TubeView]) -> tuple[list, dict]:
    """The claims of a problem's certificate and the properties they support."""
    from hybridverify.certificates.document import issue
    claims = regulation_claims()
    properties: dict[str, list[str]] = {}
    for c in claims:
        properties.setdefault(f"regulation.{c.kind}", []).append(c.id)
    from hybridverify.certificates.tube_claims import tube_claim_id   # registers "reach_tube"
    claims += issue("reach_tube", tubes=tubes)
    for key, tube in tubes.items():
        if tube is not None:
            properties[f"tube.case{key}"] = [tube_claim_id(tube)]
    from hybridverify.check.trace_claims import trace_claim
    for res in cases:
        key = str(res.case)
        claims.append(trace_claim(res))
        properties[f"case{key}"] = [f"trace.case{key}"]
        series = attainability_series(res, tubes.get(key))
        if series is None:
            continue
        cid = f"attainability.case{key}"
        claims += issue("attainability", name=cid, **series)
        properties[f"attainability.case{key}"] = [cid]
    return claims, properties


def certificate_document(automaton, claims: list, properties: dict,
                         directory: str | Path) -> dict:
    """The certificate document, with input paths relative to the directory it will live in
    (so that `verify` finds the inputs again).  Deterministic for the same inputs."""
    from hybridverify.certificates.document import build_certificate
    from hybridverify.reach.reach_spec import load_spec
    spec_path = load_spec(automaton.reach_spec).source if automaton.reach_spec else None
    return build_certificate(claims, properties=properties, automaton=automaton.source,
                             reach_spec=spec_path, relative_to=Path(directory))


@dataclass(frozen=True, eq=False)
class ProblemCertificateIssuer:
    """Issues one checked problem's certificate for a directory (a ``CertificateIssuer``).

    Holds the claims computed by the check, so that re-issuing for another directory (`certify
    -o`, the report's certificate.json) only rewrites the relative input paths.
    """

    automaton: Automaton
    claims: list
    properties: dict[str, list[str]]

    def __call__(self, directory: str | Path) -> dict:
        return certificate_document(self.automaton, self.claims, self.properties, directory)


INFORMATIONAL = ("regulation.matching",)
#: the phases of ``CheckResult.timings``, in the order they were first written (the certificate
#: and the cases now overlap the envelope search, so they finish in another order)
TIMING_ORDER = ("validate", "reach", "simulate", "envelope", "certify", "total")


def certificate_summary(doc: dict) -> tuple[list[CertificateProperty], dict]:
    """Gating problem-level properties and a compact summary (for the report)."""
    props = []
    for name, p in sorted(doc["properties"].items()):
        if name in INFORMATIONAL:
            continue
        v = p["verdict"]
        props.append(CertificateProperty(name, v["status"], v.get("margin"), v.get("reason", ""),
                                         list(p["claims"])))
    summary: dict[str, Any] = {"sha256": doc["sha256"], "claims": [],
                               "informational": {n: doc["properties"][n]["verdict"]
                                                 for n in INFORMATIONAL
                                                 if n in doc["properties"]}}
    for c in doc["claims"]:
        d = c["data"]
        row = {"id": c["id"], "kind": c["kind"], "verdict": c["verdict"]["status"],
               "margin": c["verdict"].get("margin"), "reason": c["verdict"].get("reason", "")}
        for key in ("alpha", "box", "rate", "fraction", "min_margin", "matched"):
            if key in d and not isinstance(d[key], (list, dict)) or key == "box" and key in d:
                row[key] = d[key]
        if c["kind"] == "attainability":
            row["series"] = {"t": d["t"], "margin": [min(a, b) - abs(e) for e, a, b in
                                                     zip(d["eps"], d["w1"], d["w2"])]}
        summary["claims"].append(row)
    return props, summary


def versions() -> dict[str, str]:
    out = {"hybridverify": __version__, "python": platform.python_version()}
    for dist in ("numpy", "scipy", "casadi", "cvxpy", "clarabel", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def problem_ref(target: str | Path) -> str:
    """What the envelope's runs load: the built-in name, or the absolute path of the file
    (worker processes and replay commands find it from any directory)."""
    found = resolve_data_file(target, "automaton")
    return found.builtin or str(found.path.resolve())


def check_problem(target: str | Path, *, case: str | int | None = None, jobs: int = 1,
                  certify: bool = True, progress: Progress | None = None,
                  command: str | None = None, envelope: bool = False,
                  envelope_runs: int | None = None, seed: int = 0, executor: str = "local",
                  scheduler: str | None = None, replay_worst: bool = False) -> CheckResult:
    """Run the whole pipeline on one problem; see the module docstring.

    ``replay_worst``: simulate every envelope property's worst run again in the search's
    workers (the report shows them; `check` asks for it when it writes one), not only the
    violated ones'.

    ``envelope``: search the file's ``[envelope]`` after the cases, with ``envelope_runs``
    runs (None: the file's ``runs``) from ``seed``, on ``executor`` (``local`` or ``dask``,
    over ``jobs`` workers, ``scheduler`` for a running Dask cluster).  A file without an
    envelope is checked on its cases; ``result.envelope_note`` says so.
    """
    say = progress or _quiet
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    automaton = load_problem(target)
    cases = select_cases(automaton, case)
    timings["validate"] = time.perf_counter() - t0
    say(f"{automaton.name}: {len(cases)} case(s) validated")
    jobs = max(1, int(jobs))
    searching = envelope and getattr(automaton, "envelope", None) is not None
    pool = None
    if searching:
        check_executor(executor, scheduler)
        # opened now, so that its workers import the simulation stack while the tubes are
        # computed here; the cases and the search then share it (docs/check.md, "Phases")
        pool = open_executor(executor, jobs, scheduler, PRELOAD)
    try:
        return _check_problem(target, automaton, cases, timings, t0, say, pool, jobs=jobs,
                              certify=certify, command=command, envelope=envelope,
                              envelope_runs=envelope_runs, seed=seed, executor=executor,
                              scheduler=scheduler, replay_worst=replay_worst)
    except BaseException:
        if pool is not None:
            pool.close(cancel=True)
            pool = None
        raise
    finally:
        if pool is not None:
            pool.close()


def _tubes(automaton, cases, say: Progress) -> tuple[dict[str, TubeView], dict[str, Any]]:
    """The reach tube of every case that needs one, and the summary the result keeps."""
    tubes: dict[str, TubeView] = {}
    reach: dict[str, Any] = {}
    if uses_vehicles(automaton) and needs_tube(automaton):
        for c in cases:
            tube = tube_for_case(automaton, c)
            tubes[str(c.key)] = tube
            s = tube.summary()
            reach[str(c.key)] = {k: s.get(k) for k in ("name", "semantics", "horizon",
                                                         "cone_heading_deg",
                                                         "certified_cone_heading_deg")}
            reach[str(c.key)]["current_nominal"] = s["model"]["current_nominal"]
            reach[str(c.key)]["current_bound"] = s["model"]["current_bound"]
            reach[str(c.key)]["surge"] = s["model"]["surge"]
            reach[str(c.key)]["spec_digest"] = spec_for_case(automaton, c).digest()
        say(f"reach tubes ready ({len(set(r['spec_digest'] for r in reach.values()))} distinct)")
    return tubes, reach


class _Background:
    """One function run in a thread of this process, its result or exception kept for
    :meth:`result` (the certificate's claims, while the envelope search drives the pool)."""

    def __init__(self, fn: Callable[[], Any]) -> None:
        self._fn = fn
        self._out: Any = None
        self._exc: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="hybridverify-certify",
                                        daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._out = self._fn()
        except BaseException as exc:     # re-raised in the caller's thread by result()
            self._exc = exc

    def result(self) -> Any:
        self._thread.join()
        if self._exc is not None:
            raise self._exc
        return self._out


def _check_problem(target, automaton, cases, timings: dict[str, float], t0: float,
                   say: Progress, pool, *, jobs: int, certify: bool, command: str | None,
                   envelope: bool, envelope_runs: int | None, seed: int, executor: str,
                   scheduler: str | None, replay_worst: bool) -> CheckResult:
    """The phases after validation; ``pool``, when open, runs the cases and the envelope
    search, and the certificate's claims are issued in a thread meanwhile."""
    issuing = certify and uses_vehicles(automaton)
    tubes_ready = threading.Event()
    tubes: dict[str, TubeView] = {}
    futures: list[Future] | None = None
    results: list[CaseResult] = []
    gather_lock = threading.Lock()
    t2 = 0.0

    def gathered() -> list[CaseResult]:
        with gather_lock:            # the certificate's thread and this one both ask
            if futures is not None and not results:
                results.extend(collect_cases(futures, automaton, cases, tubes, say))
                timings["simulate"] = time.perf_counter() - t2
        return results

    def start_workers() -> Future | None:
        """The first tasks (from a thread: starting a local pool's workers waits for their
        server to import the simulation stack).  The regulation claims need neither the
        tubes nor the cases: the first worker issues them while the tubes are computed
        here, the others start."""
        regulation = pool.submit(_regulation_worker) if issuing else None
        for _ in range(pool.jobs - (regulation is not None)):
            pool.submit(warm)
        return regulation

    def claims() -> tuple[list, dict]:
        t3 = time.perf_counter()
        regulation = start_workers() if pool is not None else None
        say("certifying (LMIs, sliding conditions, matching, attainability)")
        if regulation is not None:
            adopt_regulation_claims(regulation)
        tubes_ready.wait()
        out = problem_claims(automaton, gathered(), tubes)
        timings["certify"] = time.perf_counter() - t3
        return out

    # with a pool, the rest of the certificate's claims are issued in a thread, while the
    # envelope search runs
    background = _Background(claims) if issuing and pool is not None else None
    if pool is not None and background is None:
        threading.Thread(target=start_workers, name="hybridverify-start", daemon=True).start()
    try:
        t1 = time.perf_counter()
        found, reach = _tubes(automaton, cases, say)
        tubes.update(found)
        timings["reach"] = time.perf_counter() - t1

        t2 = time.perf_counter()
        if pool is not None and jobs > 1 and len(cases) > 1:
            futures = submit_cases(pool, automaton, cases)
        else:
            results.extend(run_cases(automaton, cases, tubes, jobs, say))
            timings["simulate"] = time.perf_counter() - t2
    finally:
        tubes_ready.set()               # (an error here: the thread is not waited for)

    searched, note = None, "not searched (envelope search off)"
    if envelope and getattr(automaton, "envelope", None) is None:
        note = "not searched: the file declares no [envelope]"
    elif envelope:
        t_env = time.perf_counter()
        runs = automaton.envelope.runs if envelope_runs is None else envelope_runs
        say(f"envelope search: {runs} runs (seed {seed})")
        searched = search_envelope(automaton, problem_ref(target), runs=runs, seed=seed,
                                   executor=executor, jobs=jobs, scheduler=scheduler,
                                   progress=say, pool=pool, replay_all=replay_worst)
        note = None
        timings["envelope"] = time.perf_counter() - t_env
    results = gathered()

    cert_props: list[CertificateProperty] = []
    summary: dict[str, Any] = {}
    doc = None
    issuer = None
    if issuing:
        if background is not None:
            claim_list, cprops = background.result()
        else:
            claim_list, cprops = claims()
        t4 = time.perf_counter()
        issuer = ProblemCertificateIssuer(automaton, claim_list, cprops)
        doc = issuer(Path(automaton.source).parent)
        cert_props, summary = certificate_summary(doc)
        timings["certify"] = timings.get("certify", 0.0) + time.perf_counter() - t4
    else:
        timings["certify"] = 0.0
    timings["total"] = time.perf_counter() - t0
    timings = {k: timings[k] for k in TIMING_ORDER if k in timings}

    from hybridverify.certificates.document import file_input
    hashes = {"automaton": file_input(automaton.source)["sha256"]}
    if doc is not None:
        hashes["vehicle"] = doc["inputs"]["vehicle"]["sha256"]
        if doc["inputs"]["reach_spec"]:
            hashes["reach_spec"] = doc["inputs"]["reach_spec"]["sha256"]
        hashes["certificate"] = doc["sha256"]
    result = CheckResult(
        problem=automaton.name, file=str(automaton.source), description=automaton.description,
        cases=results, certificate_properties=cert_props, certificate_path=None,
        certificate_summary=summary, reach=reach,
        findings=[str(f) for f in getattr(automaton, "findings", ())], hashes=hashes,
        timings=timings, command=command or " ".join(["hybridverify", *sys.argv[1:]]),
        versions=versions(), automaton=automaton, tubes=tubes,
        certificate_document=doc, certificate_issuer=issuer, envelope=searched,
        envelope_note=note)
    return result


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))
