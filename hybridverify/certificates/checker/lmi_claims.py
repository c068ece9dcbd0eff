"""Checker of ``lyapunov_lmi`` claims: numpy eigenvalues on vertex matrices it rebuilds itself.

1. the stored gains must be a sliding-mode design (2.84)-(2.85) for the vehicle's model;
2. the vertex matrices are rebuilt from the vehicle parameters (never taken from the file):
   * ``nominal``/``sliding_reduced``: A_s = V^T (A - B K) V with the stored orthonormal V
     (checked: V^T V = I, V^T k = 0);
   * ``nominal``/``closed_loop_sector``: A - B (K + gamma k^T), gamma in {gamma_lo, gamma_hi},
     gamma_hi = eta / (phi k^T B_0), gamma_lo = tanh(1) gamma_hi;
   * ``derivatives``: entry intervals a0 +/- sum_d |A(d at 1 + r) - a0| (the model is affine in
     each derivative, which is checked at a random point), all corners of the box of varying
     entries (row-major A, then B; bit j = upper end of entry j), times the two gammas;
   * ``speed``: polygon vertices (t_0, t_0^2), ((t_i + t_i+1)/2, t_i t_i+1), (t_N, t_N^2) of
     the stored knots, A(U) and B = mu B(1) (checked: B(U) = U^2 B(1), A affine in U);
   and must equal the stored ones;
3. P symmetric, eig(P) > 0, eig(A^T P + P A + 2 alpha P) <= 0 on every rebuilt vertex;
   the stored eigenvalue summaries and the upper bound on alpha must match the recomputation.
"""

from __future__ import annotations

import math

import numpy as np

from hybridverify.certificates.checker.models import design_problems, mat, matrices, vec
from hybridverify.certificates.checker.claim_kinds import Context, as_float, register_checker
from hybridverify.certificates.checker.report import Derived
from hybridverify.vehicles.lauv import LAUV


def _closed(A, B, K, k, g):
    return A - B.reshape(-1, 1) @ (K + g * k).reshape(1, -1)


def _gammas(lauv: LAUV, sub: str, gains: dict, U0: float) -> tuple[float, float]:
    _, B0 = matrices(lauv, sub, U0)
    kb = float(np.asarray(gains["k"], dtype=float) @ B0.ravel())
    g = float(gains["eta"]) / (float(gains["phi"]) * kb)
    return math.tanh(1.0) * g, g


def rebuild_vertices(data: dict, lauv: LAUV, U0: float, seed: int) -> tuple[list, list[str]]:
    """The vertex matrices this claim must hold on, rebuilt from the vehicle; and problems."""
    sub = data["subsystem"]
    gains = data["gains"]
    unc = data["uncertainty"]
    K = np.asarray(gains["K"], dtype=float)
    k = np.asarray(gains["k"], dtype=float)
    problems: list[str] = []
    kind = unc["type"]
    if data["dynamics"] == "sliding_reduced":
        if kind != "nominal":
            raise ValueError("reduced sliding dynamics are only defined at nominal parameters")
        A, B = matrices(lauv, sub, float(unc["U0"]))
        n = A.shape[0]
        V = mat(data["basis"], (n, n - 1), "basis")
        if np.abs(V.T @ V - np.eye(n - 1)).max() > 1e-12 or np.abs(V.T @ k).max() > 1e-12:
            problems.append("basis is not an orthonormal basis of the surface k^T x = 0")
        return [V.T @ (A - B @ K.reshape(1, -1)) @ V], problems
    if data["dynamics"] != "closed_loop_sector":
        raise ValueError(f"unknown dynamics {data['dynamics']!r}")
    g_lo, g_hi = _gammas(lauv, sub, gains, U0)
    if kind == "nominal":
        A, B = matrices(lauv, sub, float(unc["U0"]))
        return [_closed(A, B, K, k, g) for g in (g_lo, g_hi)], problems
    if kind == "derivatives":
        U = float(unc["U0"])
        r = as_float(unc["relative"], "relative")
        if not 0 < r < 1:
            raise ValueError("relative perturbation must be in (0, 1)")
        names = [str(n) for n in unc["names"]]
        A0, B0 = matrices(lauv, sub, U)
        e0 = np.concatenate([A0.ravel(), B0.ravel()])
        coef = {}
        for n in names:
            A1, B1 = matrices(lauv.scaled({n: 1.0 + r}), sub, U)
            coef[n] = np.concatenate([A1.ravel(), B1.ravel()]) - e0
        spread = np.sum([np.abs(c) for c in coef.values()], axis=0) if names else 0 * e0
        # structural premise: the entries are affine in the derivatives (M does not depend
        # on them); test it at one random point of the box
        rng = np.random.default_rng(seed)
        f = {n: float(1.0 + r * rng.uniform(-1, 1)) for n in names}
        A2, B2 = matrices(lauv.scaled(f), sub, U)
        pred = e0 + sum(coef[n] * (f[n] - 1.0) / r for n in names)
        got = np.concatenate([A2.ravel(), B2.ravel()])
        if np.abs(got - pred).max() > 1e-9 * (1.0 + np.abs(e0).max()):
            problems.append("the subsystem matrices are not affine in the derivatives")
        varying = [i for i in range(e0.size) if spread[i] > 0]
        na = A0.size
        out = []
        for g in (g_lo, g_hi):
            for bits in range(2 ** len(varying)):
                e = e0 - spread
                for j, i in enumerate(varying):
                    if (bits >> j) & 1:
                        e[i] = e0[i] + spread[i]
                fixed = [i for i in range(e0.size) if i not in varying]
                e[fixed] = e0[fixed]
                out.append(_closed(e[:na].reshape(A0.shape), e[na:].reshape(B0.shape), K, k,
                                   g))
        return out, problems
    if kind == "speed":
        lo, hi = (as_float(x, "speed range") for x in unc["range"])
        t = vec(unc["knots"], None, "knots")
        if not (0 < lo < hi) or t[0] != lo or t[-1] != hi or np.any(np.diff(t) <= 0):
            raise ValueError("speed knots must increase from the range's low end to its high")
        _, B1 = matrices(lauv, sub, 1.0)
        for U in t:
            AU, BU = matrices(lauv, sub, float(U))
            if np.abs(BU - U * U * B1).max() > 1e-12 * (1.0 + np.abs(B1).max() * U * U):
                problems.append("B is not proportional to U^2")
                break
        Alo, _ = matrices(lauv, sub, lo)
        Ahi, _ = matrices(lauv, sub, hi)
        Amid, _ = matrices(lauv, sub, 0.5 * (lo + hi))
        if np.abs(Amid - 0.5 * (Alo + Ahi)).max() > 1e-9 * (1.0 + np.abs(Ahi).max()):
            problems.append("A is not affine in U")
        poly = [(t[0], t[0] * t[0])]
        poly += [(0.5 * (a + b), a * b) for a, b in zip(t[:-1], t[1:])]
        poly.append((t[-1], t[-1] * t[-1]))
        out = []
        for g in (g_lo, g_hi):
            for U, mu in poly:
                A, _ = matrices(lauv, sub, float(U))
                out.append(_closed(A, mu * B1, K, k, g))
        return out, problems
    raise ValueError(f"unknown uncertainty type {kind!r}")


#: Slack of the float eigenvalue check, relative to ||L||_F: eigvalsh is backward stable, so its
#: eigenvalues are within a small multiple of n eps ||L|| of the exact ones, and the forming of
#: L adds a few roundings more; a vertex counts as negative semidefinite only when its largest
#: computed eigenvalue is below minus this slack times ||L||_F.
EIG_SLACK = 64.0 * np.finfo(float).eps


def _lmi_eigs(P: np.ndarray, verts: list, alpha: float) -> tuple[float, float, float]:
    """(min eig P, max over the vertices of max eig L, the same plus the float slack
    EIG_SLACK n ||L||_F), L = A^T P + P A + 2 alpha P.  A non-finite P, L or eigenvalue gives
    +inf (not NaN, which ``max`` would skip: a P scaled until L overflows must fail, not drop
    its vertices)."""
    inf = float("inf")
    if not np.all(np.isfinite(P)):
        return float("nan"), inf, inf
    eig_p = np.linalg.eigvalsh(P)
    min_p = float(eig_p.min()) if np.all(np.isfinite(eig_p)) else float("nan")
    worst = safe = -np.inf
    n = P.shape[0]
    for A in verts:
        L = A.T @ P + P @ A + 2.0 * alpha * P
        L = 0.5 * (L + L.T)
        if not np.all(np.isfinite(L)):
            return min_p, inf, inf
        eig = np.linalg.eigvalsh(L)
        if not np.all(np.isfinite(eig)):
            return min_p, inf, inf
        worst = max(worst, float(eig.max()))
        safe = max(safe, float(eig.max()) + EIG_SLACK * n * float(np.linalg.norm(L)))
    return min_p, worst, safe


def _close(a: float, b: float, rtol: float = 1e-8, atol: float = 1e-10) -> bool:
    return abs(a - b) <= atol + rtol * max(abs(a), abs(b))


def check_lyapunov(data: dict, ctx: Context) -> Derived:
    lauv = ctx.vehicle
    problems: list[str] = []
    sub = data["subsystem"]
    gains = data["gains"]
    design_speed = as_float(data["design_speed"], "design_speed")
    problems += design_problems(lauv, sub, gains, design_speed)
    verts, more = rebuild_vertices(data, lauv, design_speed, ctx.seed)
    problems += more
    stored = data["vertices"]
    if len(stored) != len(verts):
        problems.append(f"{len(stored)} stored vertices, {len(verts)} rebuilt")
    else:
        for i, (S, A) in enumerate(zip(stored, verts)):
            S = mat(S, A.shape, "vertex")
            if np.abs(S - A).max() > 1e-9 * (1.0 + np.abs(A).max()):
                problems.append(f"stored vertex {i} differs from the one rebuilt from the "
                                "vehicle parameters")
                break
    upper = min(-float(np.max(np.linalg.eigvals(A).real)) for A in verts)
    if not _close(upper, as_float(data["alpha_upper"], "alpha_upper")):
        problems.append("stored alpha_upper differs from the recomputed spectral bound")
    min_alpha = as_float(data.get("min_alpha", 0.0), "min_alpha")
    ce = data.get("counterexample")
    if ce is not None:
        label = ce["label"]
        A = _counterexample_matrix(label, data, lauv, design_speed)
        sa = float(np.max(np.linalg.eigvals(A).real))
        if not sa >= 0.0:
            problems.append("the counterexample matrix is stable")
        if not _close(sa, as_float(ce["spectral_abscissa"], "spectral_abscissa")):
            problems.append("stored spectral abscissa of the counterexample differs")
        return Derived("violated", -sa, tuple(problems))
    if data["P"] is None:
        if data["alpha"] is not None:
            problems.append("alpha without P")
        return Derived("unknown", None, tuple(problems))
    n = verts[0].shape[0]
    P = mat(data["P"], (n, n), "P")
    alpha = as_float(data["alpha"], "alpha")
    if not np.array_equal(P, P.T):
        problems.append("P is not symmetric")
    min_p, worst, safe = _lmi_eigs(P, verts, alpha)
    if not min_p > 0.0:
        problems.append(f"P is not positive definite (min eigenvalue {min_p:.3g})")
    if not safe <= 0.0:
        problems.append(f"A^T P + P A + 2 alpha P has eigenvalue {worst:.3g}, not below minus "
                        "its float slack (or a non-finite entry)")
    if not alpha <= upper:             # also a NaN bound (never skipped)
        problems.append("alpha exceeds the spectral bound")
    for key, val in (("min_eig_P", min_p), ("max_eig_lmi", worst)):
        if not _close(val, as_float(data[key], key)):
            problems.append(f"stored {key} differs from the recomputed eigenvalue")
    if not alpha > min_alpha:
        return Derived("unknown", None, tuple(problems))
    return Derived("holds", alpha - min_alpha, tuple(problems))


def _counterexample_matrix(label: dict, data: dict, lauv: LAUV, design_speed: float):
    sub = data["subsystem"]
    gains = data["gains"]
    K = np.asarray(gains["K"], dtype=float)
    k = np.asarray(gains["k"], dtype=float)
    _, g_hi = _gammas(lauv, sub, gains, design_speed)
    if "factors" in label:
        v = lauv.scaled({str(n): float(f) for n, f in label["factors"].items()})
        A, B = matrices(v, sub, float(label["U0"]))
    elif "U" in label and "mu" not in label:
        A, B = matrices(lauv, sub, float(label["U"]))
    elif label.get("reduced"):
        A, B = matrices(lauv, sub, float(data["uncertainty"]["U0"]))
        V = mat(data["basis"])
        return V.T @ (A - B @ K.reshape(1, -1)) @ V
    elif "mu" in label and float(label["mu"]) == float(label["U"]) ** 2:
        A, B = matrices(lauv, sub, float(label["U"]))
    else:
        A, B = matrices(lauv, sub, float(data["uncertainty"].get("U0", design_speed)))
    if label.get("gamma") != "hi":
        raise ValueError("a counterexample must be a linearization (upper sector gain)")
    return _closed(A, B, K, k, g_hi)


register_checker("lyapunov_lmi", check_lyapunov)
