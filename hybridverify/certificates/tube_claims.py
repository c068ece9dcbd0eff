"""Tube claims: what a computed reach tube lets an analyst rely on, written into the certificate.

Syntax:   claim = tube_claim(tube, "tube.bbd3606d64ab")     # a Claim of kind "reach_tube"
Content (docs/certificates.md, "reach_tube"): the tube's spec and its sha256, the model numbers
of (5.5)-(5.8), the strategy (the chain law of docs/reach.md: poles, gains, heading limit,
cos clip, its candidates), the time step and horizon, the bounded disturbance terms per channel
(current, mismatch, hold: today only the current is non-zero), the certified cells of the stored
slices and the cone heading, and the assumptions the claim rests on.
Cells: a cell is the grid rectangle [xs_i, xs_i+1] x [ys_j, ys_j+1] at the slices' psi and r; it is
claimed at a slice time when the tube certifies its four corners there, under the candidate that
certifies its weakest corner, with the margin m = min(the tube's corner margins, the checker's
margin of the whole cell), rounded down to 0.1 mm: "inside with margin >= m for every state of
the cell at time t".  The reach layer evaluates points only, so the cell bound is the trusted
checker's (checker/tube_claims.py); a cell it cannot certify is not claimed.  Compact: four
integers a cell, no per-sample arrays.
"""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any

import numpy as np

from hybridverify.certificates.checker.tube_claims import (CELL_FIELDS, cells_axis_heading,
                                                          derive_cell_margins)
from hybridverify.certificates.document import Claim, canonical_bytes, register_issuer
from hybridverify.reach.strategy import COS_PSI_CLIP
from hybridverify.reach.tube import Tube
from hybridverify.vehicles.lauv import LAUV
from hybridverify.verdicts import Status, Verdict

MARGIN_UNIT = 1e-4   # m: claimed margins are integers of this unit, rounded down
ASSUMPTIONS = (
    "reduced model (5.5)-(5.8): planar, sway neglected, constant surge U, the yaw-rate model "
    "(5.8) of the vehicle parameters",
    "the strategy is applied in continuous time, with perfect measurement of (x, y, psi, r)",
    "the current's deviation from the case's nominal current stays in the stated box (any "
    "measurable history)",
    "not covered: the 6-DOF vehicle (model mismatch terms are 0), the zero-order hold of the "
    "control period (hold terms are 0)",
    "the rest-to-rest references are the exact polynomials; the flown float coefficients "
    "differ by rounding only",
)


def _spec_sha256(spec: dict) -> str:
    return hashlib.sha256(canonical_bytes(spec)).hexdigest()


def _disturbances(tube: Tube) -> dict[str, list[dict[str, Any]]]:
    m = tube.model
    n = tube.strategy.order
    by = float(m.bound[0] if m.ball else m.bound[1])
    e1 = [1.0] + [0.0] * (n - 1)
    en = [0.0] * (n - 1) + [1.0]
    return {"lateral": [{"term": "current", "input": e1, "bound": by},
                        {"term": "mismatch", "input": e1, "bound": 0.0},
                        {"term": "hold", "input": en, "bound": 0.0}],
            "along": [{"term": "current", "bound": float(m.bound[0])},
                      {"term": "mismatch", "bound": 0.0},
                      {"term": "hold", "bound": 0.0}]}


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
        "assumptions": list(ASSUMPTIONS),
    }


def _candidate_cells(tube: Tube) -> list[tuple[float, int, int, int, float]]:
    """(tau, i, j, candidate, corner margin) of every cell whose corners the tube certifies."""
    sl0 = tube.slices[0]
    X, Y = np.meshgrid(sl0.xs, sl0.ys, indexing="ij")
    # candidates only where some slice is inside (the stored margins say where)
    some = np.any([sl.margin > 0 for sl in tube.slices], axis=0).ravel()
    S = tube.slice_state(X, Y)[some]
    scores = tube.certifier.node_scores(S)
    out = []
    for sl in tube.slices:
        m_in, c_in = tube.certifier.select(scores, np.full(S.shape[0], -sl.t), tube.semantics)
        margin = np.full(X.size, -1.0)
        cand = np.zeros(X.size, dtype=int)
        margin[some], cand[some] = m_in, c_in
        margin, cand = margin.reshape(X.shape), cand.reshape(X.shape)
        corners = np.stack([margin[:-1, :-1], margin[1:, :-1], margin[:-1, 1:], margin[1:, 1:]])
        ccand = np.stack([cand[:-1, :-1], cand[1:, :-1], cand[:-1, 1:], cand[1:, 1:]])
        low = corners.min(axis=0)
        weakest = np.take_along_axis(ccand, corners.argmin(axis=0)[None], 0)[0]
        for i, j in zip(*np.nonzero(low > 0)):
            out.append((float(-sl.t), int(i), int(j), int(weakest[i, j]), float(low[i, j])))
    return out


def tube_claim(tube: Tube, claim_id: str, vehicle: LAUV | None = None) -> Claim:
    """The ``reach_tube`` claim of a computed tube (see the module docstring)."""
    data = _head(tube)
    sl0 = tube.slices[0]
    data["slices"] = {"psi": tube.slice_psi, "r": tube.slice_r, "xs": sl0.xs.tolist(),
                      "ys": sl0.ys.tolist(), "margin_unit": MARGIN_UNIT,
                      "cell_fields": CELL_FIELDS, "cells": []}
    found = _candidate_cells(tube)
    own = derive_cell_margins(data, vehicle or LAUV(), [f[:4] for f in found])
    by_time: dict[float, list[int]] = {-sl.t: [] for sl in tube.slices}
    for (tau, i, j, cand, corner), mine in zip(found, own):
        mu = int(math.floor(min(corner, mine) / MARGIN_UNIT - 1e-6))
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
