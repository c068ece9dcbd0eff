"""Trace claims: what each case's closed-loop run gave, re-checked by re-simulation.

The issuer stores a case's summary (outcome, mode sequence, docking metrics, every property's
verdict and margin).  The checker, registered under the claim kind ``trace``, loads the
automaton the certificate names (its hash is checked separately), runs the case again and
compares.  This checker reuses the simulation stack: it proves that the stored numbers are
what this code computes from these inputs, not that the simulator is right.
"""

from __future__ import annotations

import math
from pathlib import Path

from hybridverify.certificates.document import Claim
from hybridverify.certificates.checker import Derived, register_checker
from hybridverify.check.results import CaseResult, clean_json
from hybridverify.verdicts import Status, Verdict

RTOL = 1e-6
ATOL = 1e-9
# The trusted checker speaks plain words (docs/certificates.md, "Verify"): a Derived gets
# ``Status.X.value``, not the enum member.
UNKNOWN = Status.UNKNOWN.value
NUMBERS = ("dock_time", "final_distance", "offset_y", "offset_z",
           "min_dist_rov_before_final_approach", "duration")


def trace_summary(result: CaseResult) -> dict:
    data = {"case": str(result.case), "outcome": result.outcome, "modes": list(result.modes),
            "properties": {n: [p.status.value, p.margin] for n, p in result.properties.items()}}
    for key in NUMBERS:
        data[key] = getattr(result, key)
    return clean_json(data)


def trace_claim(result: CaseResult) -> Claim:
    """The claim for one case: holds when the case's verdict holds."""
    status = result.status
    margin = result.worst_margin
    reason = (f"case {result.case}: {result.outcome} (expected {result.expected_outcome}), "
              f"{len(result.properties)} properties judged on the trace")
    return Claim(f"trace.case{result.case}", "trace", trace_summary(result),
                 Verdict(status, margin, reason, {}))


def _close(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(float(a), float(b), rel_tol=RTOL, abs_tol=ATOL)


def check_trace(data: dict, ctx) -> Derived:
    """Re-run the case and compare every stored number (checker of kind ``trace``)."""
    from hybridverify.check.run import load_problem, run_case, select_cases
    from hybridverify.check.tubes import tube_for_case
    from hybridverify.certificates.checker.input_files import find_input, hashed_bytes
    item = (ctx.inputs or {}).get("automaton")
    hashed, why = hashed_bytes(item, ctx.base_dirs)   # only the hashed file is re-simulated
    if hashed is None:
        return Derived(UNKNOWN, None, (f"the automaton file of the certificate: {why}",))
    path = find_input(item, ctx.base_dirs)
    from hybridverify.errors import InputError
    try:
        automaton = load_problem(path)
        case = select_cases(automaton, data["case"])[0]
        result = run_case(automaton, case, tube=tube_for_case(automaton, case))
    except InputError as exc:   # an input changed since issuing: the claim fails, not the file
        return Derived(UNKNOWN, None, (f"cannot re-simulate: {exc.one_line()}",))
    fresh = trace_summary(result)
    problems = []
    for key in ("outcome", "modes"):
        if fresh[key] != data[key]:
            problems.append(f"{key}: stored {data[key]!r}, re-simulated {fresh[key]!r}")
    for key in NUMBERS:
        if not _close(fresh[key], data[key]):
            problems.append(f"{key}: stored {data[key]!r}, re-simulated {fresh[key]!r}")
    if set(fresh["properties"]) != set(data["properties"]):
        problems.append("the set of properties differs")
    else:
        for name, (verdict, margin) in data["properties"].items():
            v2, m2 = fresh["properties"][name]
            if v2 != verdict or not _close(m2, margin):
                problems.append(f"property {name}: stored {verdict} {margin}, "
                                f"re-simulated {v2} {m2}")
    return Derived(result.status.value, result.worst_margin, tuple(problems))


register_checker("trace", check_trace)


def verify_certificate(path: str | Path, input_dirs: tuple[str | Path, ...] = ()):
    """`verify` with every checker registered, the re-simulating `trace` checker included."""
    from hybridverify.certificates.verify import verify
    return verify(path, input_dirs)
