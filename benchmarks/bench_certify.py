"""Certificate timings: issuing the regulation-layer claims and verifying the certificate, and
problem 5 end to end with its reach-tube claims.

Targets (issue #6): certifying the regulation layer <= 15 s, verifying it <= 5 s; (issue 13):
`certify problem5` <= 20 s, `verify` of its certificate <= 10 s.  The tube cache
(HYBRIDVERIFY_CACHE) is warmed first, so `certify_problem5` is the pipeline with the tubes
loaded, as a second `certify` sees it; `reach_tubes_problem5` is the warm-up.
Prints one figure per line, ``name: value unit``.  Run: python benchmarks/bench_certify.py
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

from hybridverify.certificates.checker.claim_kinds import Context
from hybridverify.certificates.checker.tube_claims import check_tube
from hybridverify.certificates.document import (build_certificate, certificate_bytes, issue,
                                                write_certificate)
from hybridverify.certificates.verify import verify
from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.vehicles import LAUV


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def _cpu(fn):
    """(result, wall s, process CPU s): the CPU time is the figure to read on a loaded machine."""
    c0, t0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    ap = LAUVAutopilot()
    ap.steering, ap.diving   # designs are part of the control layer, not of certifying
    lmi, t_lmi = _timed(lambda: issue("lyapunov_lmi", autopilot=ap))
    sliding, t_sl = _timed(lambda: issue("sliding_condition", autopilot=ap))
    cross, t_ct = _timed(lambda: issue("crosstrack_sliding", autopilot=ap))
    match, t_mt = _timed(lambda: issue("matching", vehicle=ap.vehicle))
    doc, t_doc = _timed(lambda: build_certificate(lmi + sliding + cross + match,
                                                  vehicle=ap.vehicle))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "regulation.json"
        data = write_certificate(doc, path)
        report, t_verify, c_verify = _cpu(lambda: verify(path))
    print(f"certify_lyapunov_lmi: {t_lmi:.3f} s")
    print(f"certify_sliding_autopilot: {t_sl:.3f} s")
    print(f"certify_sliding_crosstrack: {t_ct:.3f} s")
    print(f"certify_matching: {t_mt:.3f} s")
    print(f"certify_total: {t_lmi + t_sl + t_ct + t_mt + t_doc:.3f} s")
    print(f"verify: {t_verify:.3f} s")
    print(f"verify_ok: {int(report.ok)} bool")
    print(f"certificate_size: {len(data)} bytes")
    claims = {c["id"]: c for c in json.loads(data)["claims"]}
    for cid, c in sorted(claims.items()):
        if c["kind"] == "lyapunov_lmi" and c["data"]["alpha"] is not None:
            print(f"alpha_{cid.split('.', 1)[1]}: {c['data']['alpha']:.4f} 1/s")
        if c["kind"] in ("sliding_condition", "crosstrack_sliding"):
            print(f"cells_{cid.split('.', 1)[1]}: {len(c['data']['cells']['status'])} cells")


def problem5() -> None:
    """`certify problem5` and `verify` of its certificate, with the tube claims apart."""
    from hybridverify.check.pipeline import check_problem
    from hybridverify.check.run import load_problem, select_cases
    from hybridverify.check import tubes as check_tubes

    automaton = load_problem("problem5")
    _, t_reach = _timed(lambda: [check_tubes.tube_for_case(automaton, c)
                                 for c in select_cases(automaton, None)])
    check_tubes._MEMORY.clear()   # certify loads them from the disk cache, as the CLI does
    result, t_cert, c_cert = _cpu(lambda: check_problem("problem5", jobs=1))
    _, t_issue, c_issue = _cpu(lambda: issue("reach_tube", tubes=result.tubes))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "problem5.json"
        doc = result.certificate_for(Path(d))
        data = certificate_bytes(doc)
        path.write_bytes(data)
        report, t_verify, c_verify = _cpu(lambda: verify(path))
        tubes = [c for c in doc["claims"] if c["kind"] == "reach_tube"]
        ctx = Context(LAUV(), 0, "bench", doc["inputs"], (Path(d), Path.cwd()))
        _, t_tubes, c_tubes = _cpu(lambda: [check_tube(c["data"], ctx) for c in tubes])
    shipped = Path(__file__).resolve().parents[1] / "hybridverify/data/certificates/problem5.json"
    cells = sum(len(g["cells"]) // 4 for c in tubes for g in c["data"]["slices"]["cells"])
    print(f"reach_tubes_problem5: {t_reach:.3f} s")
    print(f"certify_problem5: {t_cert:.3f} s")
    print(f"certify_problem5_cpu: {c_cert:.3f} s")
    print(f"certify_problem5_step_certify: {result.timings['certify']:.3f} s")
    print(f"certify_problem5_tube_claims: {t_issue:.3f} s")
    print(f"certify_problem5_tube_claims_cpu: {c_issue:.3f} s")
    print(f"verify_problem5: {t_verify:.3f} s")
    print(f"verify_problem5_cpu: {c_verify:.3f} s")
    print(f"verify_problem5_tube_claims: {t_tubes:.3f} s")
    print(f"verify_problem5_tube_claims_cpu: {c_tubes:.3f} s")
    print(f"verify_problem5_ok: {int(report.ok)} bool")
    print(f"problem5_tube_claims: {len(tubes)} claims")
    print(f"problem5_tube_cells: {cells} cells")
    print(f"problem5_certificate_size: {len(data)} bytes")
    if shipped.is_file():
        print(f"problem5_certificate_size_committed: {shipped.stat().st_size} bytes")


if __name__ == "__main__":
    main()
    problem5()
