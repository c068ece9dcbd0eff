"""Checker of ``reach_tube`` claims: every certified cell re-derived, the strategy re-derived.

A claim (docs/certificates.md, "reach_tube") states a tube's spec (with its sha256), the model
numbers, the strategy (poles, gains, heading limit, cos clip, candidates), the time step and
horizon, the bounded disturbance terms per channel, and cells of the stored slices, each
"inside with margin >= m for every state of the cell at time tau" under one named candidate.
The claim holds when (1-3 in tube_consistency.py)
1. the spec's hash is right and it is the hashed reach-spec file of the certificate plus the
   format's defaults, key by key, within the format's ranges (tube_spec.py, the checker's own
   copy; the case's current, surges are the scenario's, range-checked here and tied to each
   case that uses the claim by checker/tube_cases.py); its statement
   (assumptions, sources, family) is the checker's own text of its terms (tube_statement.py);
2. every model and strategy number is the one the spec and the vehicle give: (a, c, b) of
   (5.8) from the vehicle parameters, the rudder limit, the gains from the poles, the
   candidates from the transfer times; every disturbance entry (current, mismatch y and yaw,
   hold) is the one the spec's tables give, on its channel, and the sample time is the hold
   period (tube_consistency.expected_disturbances; the envelope uses the checker's own);
3. in arb, 0 < heading limit < pi/2, |slice psi| < heading limit, and the cos clip (the
   checker's own 1e-3; the document's must equal it) never acts on a valid box
   (cos(heading limit) >= clip); the rudder limit is in (0, the vehicle's fin limit];
4. for every cell, the checker's own margin (tube_cells.py, arb; with a hold the rudder step
   Delta checked on every box, tube_hold.py) is >= the claimed margin;
5. the cone axis of the t = -T cells is the stated one (the optimizer's cone heading is
   evidence and is not checked).
Derived margin: the least claimed cell margin; status ``holds`` when all of it checks,
``unknown`` otherwise (with what failed).
"""

from __future__ import annotations

import math

from flint import arb, arb_mat

from hybridverify.certificates.checker.arb_interval import Iv
from hybridverify.certificates.checker.canonical import canonical, sha256
from hybridverify.certificates.checker.chain_envelope import (companion, disturbance_envelope,
                                                              feedback_maps, transfer_maps)
from hybridverify.certificates.checker.claim_kinds import Context, as_float, register_checker
from hybridverify.certificates.checker.report import Derived
from hybridverify.certificates.checker.tube_cells import (ChainLaw, Profile, budget_node,
                                                          cell_scores, lateral_track,
                                                          select_margin, step_ball)
from hybridverify.certificates.checker.tube_statement import statement_problems
from hybridverify.certificates.checker.tube_consistency import (checked_law, close,
                                                                spec_file_problems,
                                                                transfer_steps)

def _law_direction(gains: list[float], order: int, a: float) -> list[arb]:
    w = [arb(-g) for g in gains]
    if order == 3:
        w[2] = w[2] - arb(a)
    return w


CELL_FIELDS = ["x_index", "y_index", "candidate", "margin_units"]


def cell_rows(flat: list) -> list[tuple[int, int, int, int]]:
    """The cells of a slice, stored flat (four integers a cell, CELL_FIELDS)."""
    if len(flat) % 4 or not all(isinstance(v, int) and not isinstance(v, bool) for v in flat):
        raise ValueError("a slice's cells are integers, four a cell")
    return [tuple(flat[k:k + 4]) for k in range(0, len(flat), 4)]


def cells_axis_heading(xs: list[float], ys: list[float], cells: list) -> float | None:
    """The cone axis of a set of cells (flat, CELL_FIELDS): the least-squares line y = m x
    through the dock over the columns' mean cell-centre y (weights: cells per column), x < 0;
    atan(m)."""
    cols: dict[int, list[float]] = {}
    for i, j, *_ in cell_rows(cells):
        cols.setdefault(int(i), []).append(0.5 * (ys[j] + ys[j + 1]))
    num = den = 0.0
    used = 0
    for i in sorted(cols):
        x = 0.5 * (xs[i] + xs[i + 1])
        if x >= 0:
            continue
        w = float(len(cols[i]))
        ymid = sum(cols[i]) / w
        num += w * x * ymid
        den += w * x * x
        used += 1
    if used < 2 or den == 0:
        return None
    return math.atan(num / den)


def evaluate_cells(data: dict, law: ChainLaw, gains: list[float], channels: list,
                   entries: list[tuple[float, int, int, int]]) -> list[arb]:
    """The checker's own margin (a lower bound, exact arb) of each cell (tau, i, jy, cand)."""
    n, step = law.order, law.step
    A = companion(gains)
    held = law.hold_period is not None
    wdir = _law_direction(gains, n, law.a)
    rows = [[arb(1) if k == i else arb(0) for k in range(n)] for i in range(n)] + [wdir]
    if held:   # the rate form w A (the hold's rudder-rate bound, tube_hold.py)
        wA = arb_mat([wdir]) * A
        rows.append([wA[0, k] for k in range(n)])
    D = arb_mat(rows)
    # per-channel input bounds W_k = sum over the inputs of |G_k| b (the rate bound's w_k)
    W = [arb(0)] * n
    for G, bnd in channels:
        W = [(W[k] + abs(arb(G[k])) * arb(bnd)).upper() for k in range(n)]
    sl = data["slices"]
    xs = [as_float(x, "xs") for x in sl["xs"]]
    ys = [as_float(y, "ys") for y in sl["ys"]]
    if any(b <= a for a, b in zip(xs, xs[1:])) or any(b <= a for a, b in zip(ys, ys[1:])):
        raise ValueError("slice axes must be increasing")
    cands = data["strategy"]["candidates"]
    semantics = data["time"]["semantics"]
    need: dict[tuple[int, int], int] = {}   # (candidate, y row) -> nodes needed
    for tau, i, jy, cand in entries:
        if not (0 <= i < len(xs) - 1 and 0 <= jy < len(ys) - 1 and 0 <= cand < len(cands)):
            raise ValueError(f"cell ({i}, {jy}, {cand}) is out of range")
        node = budget_node(max(tau, 0.0), step, law.count, semantics)
        j = law.count if node is None else node[0]
        need[(cand, jy)] = max(need.get((cand, jy), 0), min(j + 1, law.count))
    h = step_ball(step)    # every map holds for each grid step in the ball (tube_cells.py)
    delta = disturbance_envelope(A, D, channels, h, law.count)
    maps = {}
    for cand in sorted({c for c, _ in need}):
        name = cands[cand]
        if name == "feedback":
            maps[cand] = feedback_maps(A, D, h, law.count)
        else:   # the flown reference ends at k h (tube.py), k from the spec, not the name
            steps = transfer_steps(data["spec"]["options"]["transfer_times"], step)
            if cand > len(steps):
                raise ValueError(f"candidate {name!r} is not one of the spec's transfer times")
            kf = steps[cand - 1]
            maps[cand] = transfer_maps(n, law.a if n == 3 else 0.0, arb(kf) * h, h,
                                       law.count, kf, rate=held)
    profiles = {cand: Profile(law, m) for cand, m in maps.items()}
    tracks = {key: lateral_track(law, profiles[key[0]], delta, ys[key[1]], ys[key[1] + 1],
                                 nodes, W, gains) for key, nodes in need.items()}
    scores: dict[tuple[int, int, int], object] = {}
    out = []
    for tau, i, jy, cand in entries:
        key = (cand, i, jy)
        if key not in scores:
            scores[key] = cell_scores(law, tracks[(cand, jy)], Iv.of(xs[i], xs[i + 1]),
                                      Iv.of(ys[jy], ys[jy + 1]), need[(cand, jy)])
        out.append(select_margin(scores[key], tau, semantics, law))
    return out


def derive_cell_margins(data: dict, vehicle, entries: list[tuple[float, int, int, int]]
                        ) -> list[float]:
    """The checker's margins of cells as floats rounded down (for the issuer, which claims
    no more than this; docs/certificates.md, "reach_tube")."""
    law, gains, channels = checked_law(data, Context(vehicle, 0, "issuer"), [])
    return [float(m.lower().mid()) if m > -1e299 else -math.inf
            for m in evaluate_cells(data, law, gains, channels, entries)]


def check_tube(data: dict, ctx: Context) -> Derived:
    problems: list[str] = []
    spec = data["spec"]
    if sha256(canonical(spec)) != data["spec_sha256"]:
        problems.append("spec_sha256 is not the hash of the stated spec")
    problems += spec_file_problems(spec, ctx)
    problems += statement_problems(data)
    law, gains, channels = checked_law(data, ctx, problems)
    sl = data["slices"]
    if sl["cell_fields"] != CELL_FIELDS:
        raise ValueError(f"cell_fields must be {CELL_FIELDS}")
    xs = [as_float(x, "xs") for x in sl["xs"]]
    ys = [as_float(y, "ys") for y in sl["ys"]]
    unit = as_float(sl["margin_unit"], "margin unit")
    if not unit > 0:
        raise ValueError("margin unit must be positive")
    entries = []
    for group in sl["cells"]:
        tau = -as_float(group["t"], "slice time")
        for i, jy, cand, mu in cell_rows(group["cells"]):
            if not mu >= 1:
                raise ValueError(f"cell ({i}, {jy}): the claimed margin must be >= 1 unit")
            entries.append((tau, i, jy, cand, mu))
    if not entries:
        return Derived("unknown", None, tuple(problems))   # nothing claimed, nothing to check
    owns = evaluate_cells(data, law, gains, channels, [e[:4] for e in entries])
    failed = [(*e, own) for e, own in zip(entries, owns) if not own >= arb(e[4]) * arb(unit)]
    cands = data["strategy"]["candidates"]
    for tau, i, jy, cand, mu, own in failed[:5]:
        problems.append(f"cell ({i}, {jy}) at t = {-tau:g} ({cands[cand]}): claimed margin "
                        f"{mu * unit:.4g} m, re-derived only {float(own.upper()):.4g} m")
    if len(failed) > 5:
        problems.append(f"... and {len(failed) - 5} more cells")
    # the cone axis of the t = -T cells (5)
    first = min(sl["cells"], key=lambda g: g["t"]) if sl["cells"] else None
    axis = cells_axis_heading(xs, ys, first["cells"]) if first else None
    stated = data["cone"]["cells_axis_heading"]
    if (axis is None) != (stated is None) or (axis is not None and not close(axis, stated,
                                                                                1e-9)):
        problems.append(f"cone axis of the cells {stated!r}, re-derived {axis!r}")
    least = min(mu for *_, mu in entries) * unit
    if problems:
        return Derived("unknown", None, tuple(problems))
    return Derived("holds", least, ())


register_checker("reach_tube", check_tube)
