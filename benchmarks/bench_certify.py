"""Certificate timings: issuing the regulation-layer claims and verifying the certificate.

Targets (issue #6): certifying one problem <= 15 s, verifying a certificate <= 5 s.
Prints one figure per line, ``name: value unit``.  Run: python benchmarks/bench_certify.py
"""

from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

from hybridverify.certificates.document import build_certificate, issue, write_certificate
from hybridverify.certificates.verify import verify
from hybridverify.control.autopilot import LAUVAutopilot


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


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
        report, t_verify = _timed(lambda: verify(path))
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


if __name__ == "__main__":
    main()
