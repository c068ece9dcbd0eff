"""Checker of ``attainability`` claims, Theorem 6 (5.48): the margins recomputed from the stored
series, m(t) = min(w1, w2) - |eps| on the samples in the window, and the verdict re-derived
(violated if some m <= 0; holds if all m > 0 and, given a bound L on |dm/dt|, also the
inter-sample envelope min (m_k + m_k+1 - L dt_k)/2 and the window ends; else unknown)."""

from __future__ import annotations

import numpy as np

from hybridverify.certificates.checker.models import vec
from hybridverify.certificates.checker.claim_kinds import Context, as_float, register_checker
from hybridverify.certificates.checker.report import Derived


def check_attainability(data: dict, ctx: Context) -> Derived:
    t = vec(data["t"], None, "t")
    n = t.size
    eps, w1, w2 = (vec(data[k], n, k) for k in ("eps", "w1", "w2"))
    if n == 0 or np.any(np.diff(t) <= 0):
        raise ValueError("t must be non-empty and strictly increasing")
    lo, hi = (as_float(x, "window") for x in data["window"])
    rb = data.get("rate_bound")
    rb = None if rb is None else as_float(rb, "rate_bound")
    sel = (t >= lo) & (t <= hi)
    ts = t[sel]
    m = np.minimum(w1[sel], w2[sel]) - np.abs(eps[sel])
    problems = []
    stored_min = data.get("min_margin")
    if ts.size == 0:
        if stored_min is not None:
            problems.append("a minimum margin is stored for an empty window")
        return Derived("unknown", None, tuple(problems))
    mmin = float(m.min())
    if stored_min is None or abs(mmin - as_float(stored_min, "min_margin")) > 1e-12 * (
            1.0 + abs(mmin)):
        problems.append("stored minimum margin differs from the recomputed one")
    if mmin <= 0.0:
        return Derived("violated", mmin, tuple(problems))
    if rb is None:
        return Derived("holds", mmin, tuple(problems))
    if ts.size == 1:
        inter = float(m[0]) if lo == hi else -np.inf
    else:
        inter = float(np.min(0.5 * (m[:-1] + m[1:] - rb * np.diff(ts))))
    inter = min(inter, float(min(m[0], m[-1]) - rb * max(ts[0] - lo, hi - ts[-1])))
    if inter > 0.0:
        return Derived("holds", inter, tuple(problems))
    return Derived("unknown", None, tuple(problems))


register_checker("attainability", check_attainability)
