"""The overlapped `check` (docs/check.md, "Phases and what overlaps") gives today's results.

With two workers the cases run in the envelope search's pool and the certificate's claims in
a thread meanwhile; with one, the cases run in this process.  Both must give the same case
results, the same certificate bytes and the same envelope object, in the same order.
"""

from __future__ import annotations

import json

import pytest

from hybridverify.certificates.document import certificate_bytes
from hybridverify.check.pipeline import TIMING_ORDER, check_problem

DROP = {"timings", "wall_seconds", "wall_time", "cpu_time", "executor"}


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items() if k not in DROP}
    if isinstance(x, list):
        return [_clean(v) for v in x]
    return x


@pytest.fixture(scope="module")
def checks(tmp_path_factory):
    out = {}
    for jobs in (1, 2):
        out[jobs] = check_problem("problem1", jobs=jobs, envelope=True, envelope_runs=4,
                                  replay_worst=True)
    return out


def test_overlapped_and_sequential_checks_agree(checks):
    one, two = checks[1], checks[2]
    assert json.dumps(_clean(one.to_json()), sort_keys=True) == \
        json.dumps(_clean(two.to_json()), sort_keys=True)
    assert [c.case for c in two.cases] == [c.case for c in one.cases]
    assert certificate_bytes(one.certificate_document) == \
        certificate_bytes(two.certificate_document)


def test_every_worst_run_is_replayed_for_the_report(checks):
    env = checks[2].envelope
    assert set(env.worst_runs) == {n for n, p in env.properties.items()
                                   if p.worst_point is not None}
    for name, run in env.worst_runs.items():
        assert run.status == checks[1].envelope.worst_runs[name].status


def test_timings_keep_their_order(checks):
    for result in checks.values():
        assert list(result.timings) == [k for k in TIMING_ORDER if k in result.timings]
        assert "certify" in result.timings and "simulate" in result.timings
