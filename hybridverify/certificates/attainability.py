"""Attainability, Theorem 6 (5.48): the tracking error stays strictly inside the bridge bounds.

    |eps(t)| < w_i(t),   i = 1, 2,   for all t0 < t < t_dock                             (5.48)

eps(t) is the tracking error of the low-level controllers (from a closed-loop trace) and
w_1(t), w_2(t) are the boundaries of the backward reach set (from the reach layer) on the
same time samples.  The margin at each sample is m(t) = min_i w_i(t) - |eps(t)|.

Verdict, on the samples in the final-approach window (t0, t_dock):

* ``violated`` if some sample has m <= 0 (|eps| reaches a boundary), with that time;
* ``holds`` if every sample has m > 0 *and* either no ``rate_bound`` is given (the claim is
  then about the sampled trace, which the reason says) or, with L >= |dm/dt| given, the
  inter-sample bound min_k (m_k + m_k+1 - L dt_k) / 2 (the lowest point of the Lipschitz
  envelope between two samples) is positive, so (5.48) holds in continuous time too;
* ``unknown`` if the samples are positive but the inter-sample bound is not, or the window
  holds no samples.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from hybridverify.errors import InputError
from hybridverify.verdicts import Status, Verdict


@dataclass(frozen=True)
class AttainabilityResult:
    """Margin series over the window and the verdict."""

    verdict: Verdict
    t: np.ndarray
    margin: np.ndarray

    def claim_data(self, eps: np.ndarray, w1: np.ndarray, w2: np.ndarray,
                   window: tuple[float, float], rate_bound: float | None) -> dict:
        return {"t": self.t.tolist(), "eps": eps.tolist(), "w1": w1.tolist(),
                "w2": w2.tolist(), "window": list(window), "rate_bound": rate_bound,
                "margin": self.margin.tolist(),
                "min_margin": float(self.margin.min()) if self.margin.size else None}


def _series(name: str, x: Sequence[float], n: int | None = None) -> np.ndarray:
    a = np.asarray(x, dtype=float).ravel()
    if a.size == 0:
        raise InputError(f"{name} must not be empty")
    if n is not None and a.size != n:
        raise InputError(f"{name} has {a.size} samples, expected {n}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite")
    return a


def attainability_margin(t: Sequence[float], eps: Sequence[float], w1: Sequence[float],
                         w2: Sequence[float], *, t0: float | None = None,
                         t_dock: float | None = None,
                         rate_bound: float | None = None) -> AttainabilityResult:
    """Check (5.48) on time series; the window defaults to the whole trace."""
    t = _series("t", t)
    n = t.size
    eps, w1, w2 = _series("eps", eps, n), _series("w1", w1, n), _series("w2", w2, n)
    if np.any(np.diff(t) <= 0):
        raise InputError("t must be strictly increasing")
    lo = t[0] if t0 is None else float(t0)
    hi = t[-1] if t_dock is None else float(t_dock)
    if not lo <= hi:
        raise InputError(f"window start {lo} is after its end {hi}")
    if rate_bound is not None and not (np.isfinite(rate_bound) and rate_bound >= 0):
        raise InputError("rate_bound must be finite and non-negative")
    # (5.48) is over the open interval t0 < t < t_dock; samples on the ends are included,
    # which only makes the check stricter
    sel = (t >= lo) & (t <= hi)
    ts, m = t[sel], np.minimum(w1[sel], w2[sel]) - np.abs(eps[sel])
    details: dict = {"window": [lo, hi], "samples": int(ts.size)}
    if ts.size == 0:
        return AttainabilityResult(Verdict(Status.UNKNOWN, None, "no samples inside the final "
                                           "approach window", details), ts, m)
    k = int(np.argmin(m))
    details.update(min_margin=float(m[k]), t_min=float(ts[k]))
    if m[k] <= 0.0:
        return AttainabilityResult(Verdict(
            Status.VIOLATED, float(m[k]), f"|eps| reaches the bridge boundary at t = {ts[k]:.4g} s "
            f"(margin {m[k]:.4g}): (5.48) fails", details), ts, m)
    if rate_bound is None:
        return AttainabilityResult(Verdict(
            Status.HOLDS, float(m[k]), f"|eps| < w_i at all {ts.size} samples of the window "
            f"(min margin {m[k]:.4g} at t = {ts[k]:.4g} s); between samples not bounded",
            {**details, "sampled_only": True}), ts, m)
    if ts.size == 1:
        inter = float(m[0]) if lo == hi else -np.inf
    else:
        dt = np.diff(ts)
        inter = float(np.min(0.5 * (m[:-1] + m[1:] - rate_bound * dt)))
    # the window edges beyond the first/last sample
    edge = max(ts[0] - lo, hi - ts[-1])
    inter = min(inter, float(min(m[0], m[-1]) - rate_bound * edge))
    details.update(inter_sample_margin=inter, rate_bound=float(rate_bound))
    if inter > 0.0:
        return AttainabilityResult(Verdict(
            Status.HOLDS, inter, f"(5.48) holds on the whole window: min sample margin "
            f"{m[k]:.4g}, inter-sample margin {inter:.4g} with |dm/dt| <= {rate_bound:g}",
            details), ts, m)
    return AttainabilityResult(Verdict(
        Status.UNKNOWN, None, f"all samples are inside (min margin {m[k]:.4g}) but the "
        f"inter-sample bound {inter:.4g} with |dm/dt| <= {rate_bound:g} is not positive",
        details), ts, m)
