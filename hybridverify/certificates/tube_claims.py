"""Tube claims: what a computed reach tube lets an analyst rely on, written into the certificate.

Syntax:   claim = tube_claim(tube, "tube.bbd3606d64ab")     # a Claim of kind "reach_tube"
Content (docs/certificates.md, "reach_tube"): the tube's spec and its sha256, the model numbers
of (5.5)-(5.8), the strategy (the chain law of docs/reach.md: poles, gains, heading limit,
cos clip, its candidates), the time step and horizon, the bounded disturbance terms per channel
(current, mismatch, hold: read from the tube's own model, each with its input vector, its bound
and where the bound comes from), the sample time when a hold is declared, the certified cells
of the stored slices and the cone heading, and the assumptions the claim rests on (which terms
are proved, which measured).
Cells: a cell is the grid rectangle [xs_i, xs_i+1] x [ys_j, ys_j+1] at the slices' psi and r; its
margin is the reach layer's own bound for every state of the cell
(``Certifier.evaluate_cells``, membership.py), under the candidate that gives it, min the tube's
corner margins, rounded down to 0.1 mm: "inside with margin >= m for every state of the cell at
time t".  Nothing here comes from the checker (tests/certificates/test_checker_isolation.py):
the checker re-derives every cell on its own.  Compact: four integers a cell.
Refusal: a tube with a term the checker cannot re-derive (``CHECKABLE``) is refused with a
ValueError, never issued as a claim verify could wrongly accept.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any

import numpy as np

from hybridverify.certificates.document import Claim, canonical_bytes, register_issuer
from hybridverify.reach.disturbance import (disturbance_terms, hold_channel_gain,
                                            yaw_channel_gain)
from hybridverify.reach.strategy import COS_PSI_CLIP
from hybridverify.reach.tube import Tube
from hybridverify.vehicles.lauv import LAUV
from hybridverify.verdicts import Status, Verdict

MARGIN_UNIT = 1e-4   # m: claimed margins are integers of this unit, rounded down
CELL_FIELDS = ["x_index", "y_index", "candidate", "margin_units"]
#: What the checker re-derives (docs/certificates.md, "The tube checker"): the dynamics it
#: knows, and for each the terms it can check (the hold's rudder-step check is for "lauv-yaw").
CHECKABLE = {"lauv-yaw": {"current", "mismatch", "hold"}, "kinematic": {"current", "mismatch"}}
BASE_ASSUMPTIONS = (
    "reduced model (5.5)-(5.8): planar, sway neglected, constant surge U, the yaw-rate model "
    "(5.8) of the vehicle parameters",
    "perfect measurement of (x, y, psi, r)",
    "the rest-to-rest references are the exact polynomials; the flown float coefficients "
    "differ by rounding only",
)


def _spec_sha256(spec: dict) -> str:
    return hashlib.sha256(canonical_bytes(spec)).hexdigest()


def _unit(n: int, k: int, gain: float = 1.0) -> list[float]:
    return [gain if i == k else 0.0 for i in range(n)]


def _disturbances(tube: Tube) -> dict[str, Any]:
    """The named terms of the tube's own model (reach/disturbance.py), one entry per input, in
    a fixed order (zero bounds where the spec declares no such term): lateral entries enter the
    chain through ``input`` (the chain sees input * w, |w| <= bound): the current dy and the
    mismatch y on xi1 ((5.6)), the mismatch yaw on xi_n with gain U, the hold's rudder step
    Delta on xi_n with gain U |b|; along entries on (5.5).  ``sources`` says where each bound
    comes from.  The per-channel sums are the bounds the tube was computed with (checked
    here, so the claim states what reach used)."""
    m, spec = tube.model, tube.spec
    n = tube.strategy.order
    by = float(m.bound[0] if m.ball else m.bound[1])
    mx, my, myaw = (float(v) for v in m.mismatch)
    step = float(m.hold_rudder_step) if m.hold_period else 0.0
    lateral = [{"term": "current", "input": _unit(n, 0), "bound": by},
               {"term": "mismatch", "input": _unit(n, 0), "bound": my},
               {"term": "mismatch", "input": _unit(n, n - 1, yaw_channel_gain(m)),
                "bound": myaw},
               {"term": "hold", "input": _unit(n, n - 1, hold_channel_gain(m)), "bound": step}]
    along = [{"term": "current", "bound": float(m.bound[0])},
             {"term": "mismatch", "bound": mx},
             {"term": "hold", "bound": 0.0}]
    sources = {"current": "spec [current] bound: PROVED for every current history in the box"}
    if spec.mismatch is not None:
        mm = spec.mismatch
        sources["mismatch"] = (f"spec [mismatch] (x, y, yaw): MEASURED, not proved, by a "
                               f"conformance test (hybridverify/check/conformance.py; "
                               f"measured_by: {mm.measured_by or 'not stated'}; safety factor "
                               f"{mm.safety_factor:g})")
    else:
        sources["mismatch"] = "none declared (no [mismatch]): the pure reduced model"
    if m.hold_period:
        sources["hold"] = (f"spec [hold]: sample time {m.hold_period:g} s, rudder step Delta "
                           f"{math.degrees(step):g} deg, PROVED on every node box by the "
                           "rudder-rate bound (docs/reach.md; membership.py step 6)")
    else:
        sources["hold"] = "none declared (no [hold]): continuous-time law"
    dist = disturbance_terms(m, n)
    chain = np.zeros(n)
    for e in lateral:
        chain = chain + np.abs(np.asarray(e["input"])) * e["bound"]
    bx = sum(e["bound"] for e in along)
    if not (np.allclose(chain, dist.chain_bound, rtol=1e-12, atol=0.0)
            and math.isclose(bx, dist.along_bound, rel_tol=1e-12, abs_tol=0.0)):
        raise ValueError(f"tube {spec.name}: the claim's disturbance entries do not sum to the "
                         "tube's channel bounds (reach/disturbance.py changed?)")
    return {"lateral": lateral, "along": along, "sources": sources,
            "sample_time": float(m.hold_period) if m.hold_period else None}


def _assumptions(tube: Tube) -> list[str]:
    m, spec = tube.model, tube.spec
    out = list(BASE_ASSUMPTIONS)
    if m.hold_period:
        out.append(f"the strategy is sampled every {m.hold_period:g} s and held (zero-order "
                   f"hold): sample time {m.hold_period:g} s; the held rudder differs from the "
                   f"law by at most {math.degrees(m.hold_rudder_step):g} deg, PROVED on every "
                   "node box, and enters (5.8) as the hold term on the last chain channel")
    else:
        out.append("the strategy is applied in continuous time (no [hold]: the zero-order hold "
                   "of the control period is not covered)")
    out.append("PROVED: the current's deviation from the case's nominal current stays in the "
               "stated box (any measurable history)")
    if spec.mismatch is not None:
        mm = spec.mismatch
        out.append(f"MEASURED, not proved: the vehicle's residual against (5.5)-(5.8) is within "
                   f"x {mm.x:g} m/s, y {mm.y:g} m/s, yaw {mm.yaw:g} rad/s^2 per channel "
                   f"(conformance test, hybridverify/check/conformance.py: "
                   f"{mm.measured_by or 'not stated'}; safety factor {mm.safety_factor:g}); "
                   "the tube is proved given these bounds")
    else:
        out.append("not covered: the 6-DOF vehicle (no [mismatch]: the vehicle is taken to be "
                   "the reduced model)")
    return out


def _checkable(tube: Tube) -> None:
    """Refuse a tube whose terms the checker cannot re-derive (module docstring)."""
    kind = tube.model.kind
    used = {"current"} | ({"mismatch"} if tube.spec.mismatch is not None else set()) \
        | ({"hold"} if tube.model.hold_period else set())
    missing = used - CHECKABLE.get(kind, set())
    if missing:
        raise ValueError(f"tube {tube.spec.name}: the checker cannot re-derive the "
                         f"{', '.join(sorted(missing))} term(s) of the {kind!r} model; no "
                         "checkable tube claim is issued (docs/certificates.md)")


def cells_axis_heading(xs: list[float], ys: list[float], cells: list) -> float | None:
    """The cone axis of a set of cells (flat, CELL_FIELDS): the least-squares line y = m x
    through the dock over the columns' mean cell-centre y (weights: cells per column), x < 0;
    atan(m).  (The checker computes it again on its own.)"""
    cols: dict[int, list[float]] = {}
    for k in range(0, len(cells), 4):
        i, j = cells[k], cells[k + 1]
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


def _head(tube: Tube) -> dict[str, Any]:
    """Everything of the claim but its cells and cone."""
    spec = tube.spec.to_dict()
    m, st, o = tube.model, tube.strategy, tube.spec.options
    return {
        "tube": {"name": tube.spec.name, "spec_digest": tube.spec.digest()},
        "spec": spec, "spec_sha256": _spec_sha256(spec),
        "model": {"dynamics": m.kind, "surge": m.U, "rov_surge": m.u_rov, "a": m.a, "c": m.c,
                  "b": m.b, "control_limit": m.control_limit,
                  "current_nominal": list(m.nominal), "k": m.k, "radius": m.rho},
        "strategy": {"family": "chain feedback linearization (docs/reach.md)",
                     "poles": list(tube.poles), "gains": list(st.gains),
                     "heading_limit": math.radians(o.heading_limit_deg),
                     "cos_psi_clip": COS_PSI_CLIP,
                     "candidates": list(tube.certifier.candidate_names)},
        "time": {"step": tube.enclosure.step, "horizon": tube.horizon,
                 "semantics": tube.semantics},
        "disturbances": _disturbances(tube),
        "assumptions": _assumptions(tube),
    }


def _cell_margins(tube: Tube) -> list[tuple[float, int, int, int, float]]:
    """(tau, i, j, candidate, margin) of every cell of the stored slices: the reach layer's
    margin of the whole cell (membership.py, ``Certifier.evaluate_cells``) under the candidate
    that gives it, min the tube's margins at its four corners (best candidate each)."""
    sl0 = tube.slices[0]
    xs, ys = np.asarray(sl0.xs, dtype=float), np.asarray(sl0.ys, dtype=float)
    corner = np.stack([sl.margin for sl in tube.slices])            # (S, nx, ny)
    low = np.minimum.reduce([corner[:, :-1, :-1], corner[:, 1:, :-1], corner[:, :-1, 1:],
                             corner[:, 1:, 1:]])                     # (S, nx-1, ny-1)
    some = np.any(low > 0, axis=0)                                   # cells worth evaluating
    I, J = np.nonzero(some)
    if not I.size:
        return []
    psi, r = tube.slice_psi, tube.slice_r
    cells = np.stack([xs[I], xs[I + 1], ys[J], ys[J + 1], np.full(I.size, psi),
                      np.full(I.size, r)], axis=1)
    scores = tube.certifier.cell_node_scores(cells)
    out = []
    for k, sl in enumerate(tube.slices):
        tau = float(-sl.t)
        margin, cand = tube.certifier.select(scores, np.full(I.size, tau), tube.semantics)
        both = np.minimum(margin, low[k, I, J])
        for q in np.nonzero(both > 0)[0]:
            out.append((tau, int(I[q]), int(J[q]), int(cand[q]), float(both[q])))
    return out


def tube_claim(tube: Tube, claim_id: str, vehicle: LAUV | None = None) -> Claim:
    """The ``reach_tube`` claim of a computed tube (see the module docstring).  ``vehicle`` is
    kept for the issuer's signature; the margins are the tube's own."""
    _checkable(tube)
    data = _head(tube)
    sl0 = tube.slices[0]
    data["slices"] = {"psi": tube.slice_psi, "r": tube.slice_r, "xs": sl0.xs.tolist(),
                      "ys": sl0.ys.tolist(), "margin_unit": MARGIN_UNIT,
                      "cell_fields": CELL_FIELDS, "cells": []}
    by_time: dict[float, list[int]] = {-sl.t: [] for sl in tube.slices}
    for tau, i, j, cand, margin in _cell_margins(tube):
        mu = int(math.floor(margin / MARGIN_UNIT - 1e-6))
        if mu >= 1:
            by_time[tau] += [i, j, cand, mu]
    data["slices"]["cells"] = [{"t": -tau if tau else 0.0, "cells": cells}
                               for tau, cells in sorted(by_time.items(), reverse=True)]
    first = data["slices"]["cells"][0]["cells"] if data["slices"]["cells"] else []
    cone = tube.cone_heading
    data["cone"] = {"heading": cone, "heading_is": "evidence (optimal-control boundary fit)",
                    "cells_axis_heading": cells_axis_heading(data["slices"]["xs"],
                                                             data["slices"]["ys"], first)}
    counts = [len(g["cells"]) // 4 for g in data["slices"]["cells"]]
    units = [u for g in data["slices"]["cells"] for u in g["cells"][3::4]]
    data = json.loads(json.dumps(data))
    if not units:
        return Claim(claim_id, "reach_tube", data,
                     Verdict(Status.UNKNOWN, None, "no cell of the stored slices is certified",
                             {}))
    return Claim(claim_id, "reach_tube", data,
                 Verdict(Status.HOLDS, min(units) * MARGIN_UNIT,
                         f"{sum(counts)} cells of {len(counts)} slices certified "
                         f"(least margin {min(units) * MARGIN_UNIT:.4f} m)", {}))


def _issue_tubes(tubes: dict[str, Tube] | None = None, vehicle: LAUV | None = None
                 ) -> list[Claim]:
    """One claim per distinct tube (by spec digest), ids ``tube.<digest[:12]>``."""
    out, seen = [], set()
    for tube in (tubes or {}).values():
        if tube is None:
            continue
        d = tube.spec.digest()
        if d in seen:
            continue
        seen.add(d)
        out.append(tube_claim(tube, f"tube.{d[:12]}", vehicle))
    return out


def tube_claim_id(tube: Tube) -> str:
    return f"tube.{tube.spec.digest()[:12]}"


register_issuer("reach_tube", _issue_tubes)
