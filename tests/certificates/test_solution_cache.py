"""The LMI solution cache (certificates/solution_cache.py): keyed, never trusted.

A cached solution gives the same claims and the same certificate bytes as a fresh solve; a
changed input changes the key; a forged entry (one the eigenvalue check refuses, or one only
the independent checker refuses) is rejected, solved again and rewritten.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from hybridverify.certificates import lyapunov, solution_cache
from hybridverify.certificates.document import (build_certificate, canonical_bytes, issue,
                                                rejected_claims)
from hybridverify.certificates.polytopes import Vertex
from hybridverify.control.autopilot import LAUVAutopilot


@pytest.fixture(scope="module")
def autopilot():
    return LAUVAutopilot()


@pytest.fixture(scope="module")
def fresh(autopilot):
    """The Lyapunov claims solved without the cache."""
    return issue("lyapunov_lmi", autopilot=autopilot)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("HYBRIDVERIFY_CACHE", str(tmp_path))
    return tmp_path / "certificates"


def _entries(cache_dir) -> list:
    return sorted(cache_dir.glob("lmi-*.json"))


def _dicts(claims) -> list[dict]:
    return [c.to_dict() for c in claims]


def test_cached_solutions_give_the_fresh_claims_and_certificate(cache, autopilot, fresh):
    stored = issue("lyapunov_lmi", autopilot=autopilot, cache=True)
    assert len(_entries(cache)) == len(fresh) == 8
    results = lyapunov.certify_autopilot(autopilot, cache=True)
    assert all(r.result.from_cache for r in results)
    loaded = issue("lyapunov_lmi", autopilot=autopilot, cache=True)
    assert _dicts(stored) == _dicts(fresh) == _dicts(loaded)
    assert canonical_bytes(build_certificate(loaded)) == canonical_bytes(build_certificate(fresh))


def test_a_changed_input_changes_the_key():
    A = [np.diag([-1.0, -3.0])]
    base = solution_cache.solution_key(A, min_alpha=0.0, rel_tol=1e-3, max_iter=30, margin=1e-7)
    assert base == solution_cache.solution_key([np.diag([-1.0, -3.0])], min_alpha=0.0,
                                               rel_tol=1e-3, max_iter=30, margin=1e-7)
    others = [
        solution_cache.solution_key([np.diag([-1.0, -3.0 + 1e-12])], min_alpha=0.0,
                                    rel_tol=1e-3, max_iter=30, margin=1e-7),
        solution_cache.solution_key(A + A, min_alpha=0.0, rel_tol=1e-3, max_iter=30,
                                    margin=1e-7),
        solution_cache.solution_key(A, min_alpha=0.1, rel_tol=1e-3, max_iter=30, margin=1e-7),
        solution_cache.solution_key(A, min_alpha=0.0, rel_tol=1e-4, max_iter=30, margin=1e-7),
        solution_cache.solution_key(A, min_alpha=0.0, rel_tol=1e-3, max_iter=31, margin=1e-7),
        solution_cache.solution_key(A, min_alpha=0.0, rel_tol=1e-3, max_iter=30, margin=1e-6),
    ]
    assert len({base, *others}) == len(others) + 1


def test_an_entry_under_another_key_is_not_used(cache):
    A = [Vertex(np.diag([-1.0, -3.0]), {}, True)]
    first = lyapunov.max_decay_rate(A, cache=True)
    assert not first.from_cache and first.cache_key
    (path,) = _entries(cache)
    other = cache / "lmi-0000.json"
    other.write_text(path.read_text())            # copied under another name: digest differs
    assert solution_cache.load("0000", 2) is None
    again = lyapunov.max_decay_rate(A, cache=True)
    assert again.from_cache and again.alpha == first.alpha
    assert np.array_equal(again.P, first.P)


def _forge(path, **changes) -> None:
    doc = json.loads(path.read_text())
    doc.update(changes)
    path.write_text(json.dumps(doc))


def test_a_forged_solution_is_rejected_and_solved_again(cache, autopilot, fresh):
    issue("lyapunov_lmi", autopilot=autopilot, cache=True)
    entries = _entries(cache)
    for path in entries:                          # a rate its P does not certify
        _forge(path, alpha=json.loads(path.read_text())["alpha"] * 1.5)
    results = lyapunov.certify_autopilot(autopilot, cache=True)
    assert not any(r.result.from_cache for r in results)
    assert [r.result.alpha for r in results] == [c.data["alpha"] for c in fresh]
    # and the entries were rewritten with the solver's answer
    for r in results:
        assert solution_cache.load(r.result.cache_key, r.result.P.shape[0]).alpha == r.result.alpha
    assert _dicts(issue("lyapunov_lmi", autopilot=autopilot, cache=True)) == _dicts(fresh)


def test_a_forgery_only_the_independent_checker_sees_is_rejected(cache, autopilot, fresh,
                                                                 monkeypatch):
    """The issuer's own eigenvalue check is made to accept one forged P; the claim built on it
    must still fail the independent checker, and be solved again."""
    issue("lyapunov_lmi", autopilot=autopilot, cache=True)
    path = _entries(cache)[0]
    doc = json.loads(path.read_text())
    forged_P = (np.array(doc["P"]) * -1.0)        # not positive definite
    _forge(path, P=forged_P.tolist())
    real = lyapunov.check_lyapunov

    def fooled(P, vertices, alpha):
        out = real(P, vertices, alpha)
        if np.array_equal(np.asarray(P, dtype=float), forged_P):
            return lyapunov.LMICheck(True, out.min_eig_P, out.max_eig_lmi)
        return out

    monkeypatch.setattr(lyapunov, "check_lyapunov", fooled)
    forged = [r for r in lyapunov.certify_autopilot(autopilot, cache=True)
              if r.result.P is not None and np.array_equal(r.result.P, forged_P)]
    assert len(forged) == 1                       # the forgery got past the issuer's check
    claims = issue("lyapunov_lmi", autopilot=autopilot, cache=True)
    assert _dicts(claims) == _dicts(fresh)        # ... but not into a claim
    rewritten = np.array(json.loads(path.read_text())["P"])    # solved again and stored
    assert not np.array_equal(rewritten, forged_P)


def test_rejected_claims_names_a_tampered_claim(autopilot, fresh):
    assert rejected_claims(fresh, autopilot.vehicle) == []
    c = fresh[1]
    data = dict(c.data, alpha=c.data["alpha"] * 3.0)
    tampered = type(c)(c.id, c.kind, data, c.verdict)
    assert rejected_claims([fresh[0], tampered], autopilot.vehicle) == [c.id]


#: The review's polytope: its convex hull holds a matrix of spectral abscissa +4, so no common
#: Lyapunov function at any decay rate exists.
_NO_LYAPUNOV = [-np.eye(2), np.array([[-1.0, 10.0], [0.0, -1.0]]),
                np.array([[-1.0, 0.0], [10.0, -1.0]])]


def test_an_overflowing_P_fails_both_eigenvalue_checks():
    """P = 1e307 I makes A^T P + P A overflow: NaN eigenvalues must fail, not be skipped by
    max (both the issuer's check and the independent checker passed it; review of issue 12)."""
    from hybridverify.certificates.checker import lmi_claims
    huge = 1e307 * np.eye(2)
    assert not lyapunov.check_lyapunov(np.eye(2), _NO_LYAPUNOV, 0.5).ok     # the honest P
    assert not lyapunov.check_lyapunov(huge, _NO_LYAPUNOV, 0.5).ok
    _, worst, safe = lmi_claims._lmi_eigs(huge, _NO_LYAPUNOV, 0.5)
    assert not safe <= 0.0 and not worst <= 0.0
    assert lyapunov.EIG_SLACK == lmi_claims.EIG_SLACK
    # a P that does certify still passes both
    stable = [np.diag([-1.0, -3.0])]
    assert lyapunov.check_lyapunov(np.eye(2), stable, 0.5).ok
    assert lmi_claims._lmi_eigs(np.eye(2), stable, 0.5)[2] <= 0.0


def test_an_overflowing_cached_P_with_a_false_rate_is_solved_again(cache):
    A = [Vertex(np.diag([-1.0, -3.0]), {}, True), Vertex(np.array([[-1.0, 2.0], [0.0, -3.0]]), {}, True)]
    first = lyapunov.max_decay_rate(A, cache=True)
    (path,) = _entries(cache)
    doc = json.loads(path.read_text())
    P = np.array(doc["P"])
    _forge(path, alpha=doc["alpha"] * 1.01, P=(P / np.abs(P).max() * 1e307).tolist())
    again = lyapunov.max_decay_rate(A, cache=True)
    assert not again.from_cache and again.alpha == first.alpha


@pytest.mark.parametrize("text", ['{"format": 1, "digest": "KEY", "alpha": 0.5, '
                                  '"P": [[1' + "0" * 400 + ', 0], [0, 1]], "iterations": 3}',
                                  "[" * 100000 + "]" * 100000])
def test_a_corrupt_entry_falls_back_to_solving(cache, text):
    A = [Vertex(np.diag([-1.0, -3.0]), {}, True)]
    first = lyapunov.max_decay_rate(A, cache=True)
    (path,) = _entries(cache)
    key = first.cache_key
    path.write_text(text.replace('"KEY"', json.dumps(key)).replace(
        '"format": 1', f'"format": {json.dumps(solution_cache.FORMAT)}'))
    assert solution_cache.load(key, 2) is None
    again = lyapunov.max_decay_rate(A, cache=True)
    assert not again.from_cache and again.alpha == first.alpha
