"""A library of certified cells over (x, y, psi, r), cached on disk (issue 14 item 1).

Syntax:   lib = library_for(tube)            # built, or loaded and re-checked, per spec digest
          inside, margin, cand = lib.query(states, taus, semantics, fallback)
Grid:     the spec's [library] table (reach_spec.LibrarySpec): a uniform grid of closed cells
          over its (x, y, psi, r) ranges, and the budgets tau_k = -t_k of the tube's stored
          times (Tube slices), both semantics.
Build:    (1) propose: the cell centre is scored pointwise by every candidate of the family
          (funnels.py); for each stored time and semantics the best centre candidates (the
          ``proposals`` best with a positive centre margin) are the cell's proposals.  This is a
          search: evidence only.  (2) accept: each proposed (cell, candidate) is scored by the
          cell certifier (funnels.FunnelFamily.cell_scores, a lower bound of the margin of every
          state of the cell); a cell is certified at (time, semantics) when some proposal has a
          positive cell margin, and the library keeps the best.
          The library also keeps, per (budget, semantics, cell), the ``proposals`` best centre
          candidates (the cell's proposals: evidence that needs no check, since whatever
          candidate they name is certified pointwise before it counts).
Query:    a state (heading wrapped) is looked up in its cell; "by" uses the largest stored
          budget tau_k <= tau (a fixed candidate's "by" margin never decreases with the budget,
          membership.py step 5), "at" only a stored budget equal to tau.  A certified cell says
          inside with its cell margin (a lookup).  Otherwise the state's margin is the larger of
          ``fallback``'s (today's pointwise certifier) and the pointwise certificates of the
          cell's proposals (one bound evaluation per proposal).  The union of sound inner
          sets is sound.
Prefixes: with ``prefix_levels`` in the table (prefix.py): candidate indices G + p G + g name
          "rudder delta_p for t_p, then family candidate g" (G the family's size).  The build
          proposes them at the cell centres (the landing midpoint scored by the plain laws of
          the PREFIX_TAILS slowest pole sets; evidence) and certifies each proposed pair on the
          cell as the start box (prefix.py, steps 1-7); the cell keeps ``prefix_proposals`` of
          them.  A query that no cell answers also tries the cell's prefixed proposals and a
          sweep over every prefix (``Library.sweep``: search, then the same certificate).
Cache:    the document (cache.py) is keyed by ``library_digest(spec)`` and carries it; it holds
          the accepted (cell, candidate) pairs and their margins.  On load every pair is
          certified again (only the certifier says inside; the file says which candidate to
          check), and the file is rejected, rebuilt and overwritten when a stored margin differs
          from the recomputed one by more than 1e-9 m, or its grid, family or times are not the
          ones asked for.
"""

from __future__ import annotations

import base64
import hashlib
import json
import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from hybridverify.reach import cache as _cache
from hybridverify.reach.dynamics import wrap_heading
from hybridverify.reach.funnels import FunnelFamily
from hybridverify.reach.prefix import PrefixedPolicy, PrefixSet, point_boxes

FORMAT = "hybridverify-reach-library/1"
SEMANTICS_ORDER = ("at", "by")
_TOL = 1e-9          # |stored - recomputed| margin allowed on load (float64 batch effects)
_BLOCK = 512         # cells per proposal block


def library_digest(spec: Any) -> str:
    """sha256 of the spec digest (which covers the [library] table) and this format."""
    text = json.dumps({"spec": spec.digest(), "format": FORMAT}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _encode(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


def _decode(text: str, dtype: str, shape: tuple[int, ...]) -> np.ndarray:
    raw = base64.b64decode(text.encode("ascii"), validate=True)
    return np.frombuffer(raw, dtype=dtype).reshape(shape).copy()


@dataclass(frozen=True)
class CellGrid:
    """Uniform closed cells over the ranges (x, y, psi, r), ``counts`` cells per axis."""

    ranges: tuple[tuple[float, float], ...]
    counts: tuple[int, ...]

    @property
    def size(self) -> int:
        return int(np.prod(self.counts))

    def edges(self, axis: int) -> np.ndarray:
        lo, hi = self.ranges[axis]
        return np.linspace(lo, hi, self.counts[axis] + 1)

    def cells(self) -> np.ndarray:
        """All cells as rows (x0, x1, y0, y1, psi0, psi1, r0, r1), C-order of the counts."""
        e = [self.edges(a) for a in range(4)]
        idx = np.indices(self.counts).reshape(4, -1)
        cols = []
        for a in range(4):
            cols += [e[a][idx[a]], e[a][idx[a] + 1]]
        return np.stack(cols, axis=1)

    def locate(self, states: np.ndarray) -> np.ndarray:
        """Flat cell index of each state (N, 4), -1 when no cell holds it.  The index found by
        floor is confirmed against the cell's own edges (the ones certified)."""
        flat = np.zeros(states.shape[0], dtype=np.int64)
        ok = np.ones(states.shape[0], dtype=bool)
        for a in range(4):
            e = self.edges(a)
            lo, hi = self.ranges[a]
            n = self.counts[a]
            v = states[:, a]
            i = np.clip(np.floor((v - lo) / (hi - lo) * n).astype(np.int64), 0, n - 1)
            ok &= (v >= e[i]) & (v <= e[i + 1])
            flat = flat * n + i
        return np.where(ok, flat, -1)


class Library:
    """Certified cells: best candidate and cell margin per (budget, semantics, cell)."""

    def __init__(self, family: FunnelFamily, grid: CellGrid, taus: np.ndarray,
                 pair_cells: np.ndarray, pair_cands: np.ndarray, pair_margin: np.ndarray,
                 proposal: np.ndarray, build_seconds: float | None = None,
                 prefixes: PrefixSet | None = None, prefix_proposal: np.ndarray | None = None):
        self.family = family
        self.prefixes = prefixes
        T0 = np.asarray(taus).size
        self.prefix_proposal = (np.full((T0, 2, grid.size, 0), -1, dtype=np.int64)
                                if prefix_proposal is None
                                else np.asarray(prefix_proposal, dtype=np.int64))
        self._prefix_near = _dilate((self.prefix_proposal >= 0).any(axis=-1), grid.counts)
        self.grid = grid
        self.taus = np.asarray(taus, dtype=float)          # ascending budgets
        self.pair_cells = np.asarray(pair_cells, dtype=np.int64)
        self.pair_cands = np.asarray(pair_cands, dtype=np.int64)
        self.pair_margin = np.asarray(pair_margin, dtype=float)   # (P, T, 2)
        self.proposal = np.asarray(proposal, dtype=np.int64)   # (T, 2, cells, K), -1: none
        self.build_seconds = build_seconds
        T = self.taus.size
        self.margin = np.full((T, 2, grid.size), -np.inf)
        self.candidate = np.full((T, 2, grid.size), -1, dtype=np.int64)
        for p in range(self.pair_cells.size):
            c = self.pair_cells[p]
            better = self.pair_margin[p] > self.margin[:, :, c]
            self.margin[:, :, c] = np.where(better, self.pair_margin[p], self.margin[:, :, c])
            self.candidate[:, :, c] = np.where(better, self.pair_cands[p],
                                               self.candidate[:, :, c])

    # -- queries ---------------------------------------------------------------------------------
    def lookup(self, states: np.ndarray, taus: np.ndarray, semantics: str
               ) -> tuple[np.ndarray, np.ndarray]:
        """(margin, candidate) (N,) of the certified cell of each state; margin -inf and
        candidate -1 where no certified cell applies."""
        margin, cand, _ = self._lookup(states, taus, semantics)
        return margin, cand

    def _lookup(self, states: np.ndarray, taus: np.ndarray, semantics: str):
        s = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        N = s.shape[0]
        taus = np.broadcast_to(np.asarray(taus, dtype=float), (N,))
        cell = self.grid.locate(s)
        if semantics == "by":
            k = np.searchsorted(self.taus, taus + 1e-9, side="right") - 1
        else:
            k = np.searchsorted(self.taus, taus - 1e-9, side="left")
            kk = np.clip(k, 0, self.taus.size - 1)
            k = np.where(np.abs(self.taus[kk] - taus) <= 1e-9, kk, -1)
        sem = SEMANTICS_ORDER.index(semantics)
        ok = (cell >= 0) & (k >= 0) & (taus >= 0)
        kc, cc = np.where(ok, k, 0), np.where(ok, cell, 0)
        margin = np.where(ok, self.margin[kc, sem, cc], -np.inf)
        cand = np.where(ok & (margin > 0), self.candidate[kc, sem, cc], -1)
        prop = np.where(ok[:, None], self.proposal[kc, sem, cc], -1)          # (N, K)
        return np.where(cand >= 0, margin, -np.inf), cand, prop

    def _sweep_wanted(self, states: np.ndarray, taus: np.ndarray, semantics: str
                      ) -> np.ndarray:
        """(N,) where the query's prefix sweep runs: outside the grid, or where the build's
        search found a prefixed candidate in the state's cell or a neighbour (+/-1 cell on
        every axis) at that budget and semantics.  Skipping is always sound (the sweep only
        adds certified states); this keeps a query far from any certified prefix a lookup."""
        s = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        cell = self.grid.locate(s)
        k = self._budget_index(taus, semantics)
        sem = SEMANTICS_ORDER.index(semantics)
        near = self._prefix_near[np.clip(k, 0, None), sem, np.clip(cell, 0, None)]
        return (cell < 0) | ((k >= 0) & near)

    def _budget_index(self, taus: np.ndarray, semantics: str) -> np.ndarray:
        if semantics == "by":
            return np.searchsorted(self.taus, taus + 1e-9, side="right") - 1
        k = np.searchsorted(self.taus, taus - 1e-9, side="left")
        kk = np.clip(k, 0, self.taus.size - 1)
        return np.where(np.abs(self.taus[kk] - taus) <= 1e-9, kk, -1)

    def query(self, states: np.ndarray, taus: np.ndarray, semantics: str,
              fallback: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(inside, margin, candidate): certified cells answer, the rest is ``fallback``'s
        (inside, margin) with candidate -1.  Headings are wrapped first, so the proposals'
        pointwise certificates and the prefix sweep see the physical heading (the prefix
        enclosure is not 2 pi-periodic: its heading limit is on psi itself)."""
        states = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        states[:, 2] = wrap_heading(states[:, 2])
        taus = np.broadcast_to(np.asarray(taus, dtype=float), (states.shape[0],))
        margin, cand, prop = self._lookup(states, taus, semantics)
        miss = cand < 0
        if miss.any():
            margin, cand = margin.copy(), cand.copy()
            _, fm = fallback(states[miss], taus[miss])
            margin[miss] = fm
            for j in range(prop.shape[1]):
                col = prop[:, j]
                for g in np.unique(col[miss & (col >= 0)]):
                    rows = np.nonzero(miss & (col == g))[0]
                    pm = self.point_margins(states[rows], int(g), taus[rows], semantics)
                    wins = (pm > 0) & (pm > margin[rows])
                    margin[rows[wins]] = pm[wins]
                    cand[rows[wins]] = g
            if self.prefixes is not None and self.prefixes.size:
                need = np.nonzero(miss & ~(margin > 0) & ~self.family.certifiers[0]
                                  .surely_outside(states)
                                  & self._sweep_wanted(states, taus, semantics))[0]
                if need.size:
                    sm, sc = self.sweep(states[need], taus[need], semantics)
                    wins = (sm > 0) & (sm > margin[need])
                    margin[need[wins]] = sm[wins]
                    cand[need[wins]] = sc[wins]
        return margin > 0, margin, cand

    def sweep(self, states: np.ndarray, taus: np.ndarray, semantics: str, keep: int = 2
              ) -> tuple[np.ndarray, np.ndarray]:
        """The pointwise prefix search of a query, then its certificate: (margin, candidate)
        (N,) (candidate -1, margin -inf where none certifies).

        Search (evidence): every prefix pushes the state through prefix.py's enclosure, the
        midpoint of the landing box is scored by the plain law of every pole set at the
        budget tau - t_p; the ``keep`` best positive (prefix, law) per state are proposed.
        Certificate: each proposal is scored by prefix.py's argument (the landing box through
        FunnelFamily.cell_scores, with the prefix slacks); the best certified margin counts."""
        pre, fam = self.prefixes, self.family
        G = fam.size
        R, P = states.shape[0], pre.size
        boxes = point_boxes(states)
        pidx = np.tile(np.arange(P), R)
        rep = np.repeat(boxes, P, axis=0)                       # row r P + p
        deltas = np.array([q.delta for q in pre.prefixes])[pidx]
        steps = np.array([q.steps for q in pre.prefixes])[pidx]
        durs = np.array([q.duration for q in pre.prefixes])[pidx]
        enc = pre.enclose(rep, deltas, steps)
        slack = pre.slack(enc)
        ok = slack > 0
        land = enc.landing
        mid = 0.5 * (land[:, 0::2] + land[:, 1::2])
        mid[~ok] = [-1.0, 0.0, 0.0, 0.0]
        tt = np.repeat(np.asarray(taus, dtype=float), P) - durs
        tt = np.where(tt > -1e-9, np.maximum(tt, 0.0), tt)
        tails = prefix_tails(fam)
        est = np.full((len(tails), R * P), -np.inf)
        for j, g in enumerate(tails):
            live = np.nonzero(ok & (tt >= 0))[0]
            if live.size:
                sc = fam.candidate_point_scores(mid[live], g)
                est[j, live] = np.minimum(fam.select(sc, tt[live], semantics), slack[live])
        est = est.reshape(len(tails), R, P).transpose(1, 0, 2).reshape(R, -1)   # (R, tails*P)
        order = np.argsort(-est, axis=1)[:, :keep]
        margin = np.full(R, -np.inf)
        cand = np.full(R, -1, dtype=np.int64)
        for k in range(order.shape[1]):
            pick = order[:, k]
            good = np.take_along_axis(est, pick[:, None], axis=1)[:, 0] > 0
            good &= ~(margin > 0)                 # the next proposal only where none held
            jt, p = divmod(pick, P)
            for j in np.unique(jt[good]):
                rows = np.nonzero(good & (jt == j))[0]
                flat = rows * P + p[rows]
                box = land[flat].copy()
                box[:, 4:6] = np.clip(box[:, 4:6], -pre.heading_limit, pre.heading_limit)
                g = tails[int(j)]
                cm = np.minimum(fam.select(fam.cell_scores(box, g), tt[flat], semantics),
                                slack[flat])
                wins = cm > margin[rows]
                margin[rows[wins]] = cm[wins]
                cand[rows[wins]] = G + p[rows[wins]] * G + g
        cand = np.where(margin > 0, cand, -1)
        return margin, cand

    # -- candidates: the family's (index < G), prefixed ones (G + p G + g) ------------------
    @property
    def total_candidates(self) -> int:
        """Indices of the candidate space: the family's G, then G per prefix."""
        P = 0 if self.prefixes is None else self.prefixes.size
        return self.family.size * (1 + P)

    def point_margins(self, states: np.ndarray, c: int, taus: np.ndarray, semantics: str
                      ) -> np.ndarray:
        """(N,) pointwise certified margins of candidate c (family or prefixed) at states."""
        return candidate_margins(self.family, self.prefixes, point_boxes(states)
                                 if int(c) >= self.family.size else states, int(c), taus,
                                 semantics, points=int(c) < self.family.size)

    def policy(self, c: int, state: np.ndarray):
        """The strategy candidate c names for a start state: the family's TrackingPolicy, or
        a PrefixedPolicy (rudder delta_p until t_p, then the family candidate)."""
        G = self.family.size
        if int(c) < G:
            return self.family.policy(int(c), state)
        p, g = divmod(int(c) - G, G)
        return PrefixedPolicy(self.prefixes.prefixes[p], self.family.candidates[g], self.family)

    def candidate_name(self, c: int) -> str:
        G = self.family.size
        if int(c) < G:
            return self.family.candidates[int(c)].name
        p, g = divmod(int(c) - G, G)
        pre = self.prefixes.prefixes[p]
        return (f"rudder {math.degrees(pre.delta):+.1f} deg for {pre.duration:g} s, then "
                f"{self.family.candidates[g].name}")

    @property
    def certified_cells(self) -> int:
        """Cells certified at some budget and semantics."""
        return int((self.margin > 0).any(axis=(0, 1)).sum())

    # -- the document ------------------------------------------------------------------------
    def to_dict(self, digest: str, spec_digest: str) -> dict[str, Any]:
        return {"format": FORMAT, "digest": digest, "spec_digest": spec_digest,
                "grid": {"ranges": [list(r) for r in self.grid.ranges],
                         "counts": list(self.grid.counts)},
                "family": self.family.to_dict(), "taus": self.taus.tolist(),
                "pairs": int(self.pair_cells.size),
                "pair_cells": _encode(self.pair_cells.astype("<i8")),
                "pair_candidates": _encode(self.pair_cands.astype("<i8")),
                "pair_margin": _encode(self.pair_margin.astype("<f8")),
                "proposals": int(self.proposal.shape[-1]),
                "proposal": _encode(self.proposal.astype("<i8")),
                "prefixes": None if self.prefixes is None else self.prefixes.to_dict(),
                "prefix_proposals": int(self.prefix_proposal.shape[-1]),
                "prefix_proposal": _encode(self.prefix_proposal.astype("<i8")),
                "build_seconds": self.build_seconds}


def _dilate(mask: np.ndarray, counts: tuple[int, ...]) -> np.ndarray:
    """(T, 2, cells) mask or'ed over the +/-1 neighbours of each cell on every grid axis."""
    T, S = mask.shape[:2]
    m = mask.reshape(T, S, *counts)
    for a in range(4):
        ax = 2 + a
        up = np.zeros_like(m)
        dn = np.zeros_like(m)
        sl = [slice(None)] * m.ndim
        src = list(sl)
        sl[ax], src[ax] = slice(1, None), slice(None, -1)
        up[tuple(sl)] = m[tuple(src)]
        dn[tuple(src)] = m[tuple(sl)]
        m = m | up | dn
    return m.reshape(T, S, -1)


def _margins(family: FunnelFamily, scores, taus: np.ndarray) -> np.ndarray:
    """(N, T, 2) margins of one candidate's node scores at each budget and semantics."""
    N = scores[0].shape[0]
    out = np.empty((N, taus.size, 2))
    for k, tau in enumerate(taus):
        for j, sem in enumerate(SEMANTICS_ORDER):
            out[:, k, j] = family.select(scores, np.full(N, tau), sem)
    return out


def candidate_margins(family: FunnelFamily, prefixes: PrefixSet | None, rows: np.ndarray,
                      c: int, taus: np.ndarray, semantics: str, points: bool = False
                      ) -> np.ndarray:
    """(N,) certified margins of candidate c on rows: cells (N, 8) (a lower bound for every
    state of each), or points (N, 4) when ``points`` (family candidates only)."""
    G = family.size
    if c < G:
        scores = (family.candidate_point_scores(rows, c) if points
                  else family.cell_scores(rows, c))
        return family.select(scores, taus, semantics)
    p, g = divmod(c - G, G)
    return prefixes.margins(family, rows, p, g, taus, semantics)


def _prefixed_margins(family: FunnelFamily, prefixes: PrefixSet, boxes: np.ndarray, c: int,
                      taus: np.ndarray) -> np.ndarray:
    """(N, T, 2) margins of prefixed candidate c on start boxes at every budget and semantics
    (prefix.py, step 7: the chain's budget is tau - t_p)."""
    G = family.size
    p, g = divmod(c - G, G)
    scores, slack = prefixes.scores(family, boxes, p, g)
    t_p = prefixes.prefixes[p].duration
    N = boxes.shape[0]
    out = np.empty((N, taus.size, 2))
    for k, tau in enumerate(taus):
        tt = tau - t_p
        tt = max(tt, 0.0) if tt > -1e-9 else tt
        for j, sem in enumerate(SEMANTICS_ORDER):
            out[:, k, j] = np.minimum(family.select(scores, np.full(N, tt), sem), slack)
    return out


def certify_pairs(family: FunnelFamily, cells: np.ndarray, pair_cells: np.ndarray,
                  pair_cands: np.ndarray, taus: np.ndarray,
                  prefixes: PrefixSet | None = None) -> np.ndarray:
    """(P, T, 2) cell margins of each (cell, candidate) pair (the acceptance step); prefixed
    candidates (index >= G) by prefix.py's argument on the cell as the start box."""
    out = np.full((pair_cells.size, taus.size, 2), -np.inf)
    for g in np.unique(pair_cands):
        rows = np.nonzero(pair_cands == g)[0]
        if g < family.size:
            scores = family.cell_scores(cells[pair_cells[rows]], int(g))
            out[rows] = _margins(family, scores, taus)
        else:
            out[rows] = _prefixed_margins(family, prefixes, cells[pair_cells[rows]], int(g),
                                          taus)
    return out


#: Tails the prefix search tries (the query's sweep and the build's proposals): the plain law
#: of this many of the slowest pole sets (docs/reach.md, "Saturating prefixes": they win
#: almost every state a prefix adds; the certificate takes any tail).
PREFIX_TAILS = 2


def prefix_tails(family: FunnelFamily) -> list[int]:
    """The candidate indices of the plain laws of the PREFIX_TAILS slowest pole sets."""
    plain = [c for c in family.candidates if c.sf is None]
    plain.sort(key=lambda c: max(abs(p) for p in c.poles))
    return [c.index for c in plain[:PREFIX_TAILS]]


def propose_prefixed(family: FunnelFamily, prefixes: PrefixSet, cells: np.ndarray,
                     taus: np.ndarray, proposals: int
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The search for prefixed candidates (evidence only): for each prefix, the cell centre is
    pushed through it (prefix.py) and the midpoint of its landing box is scored pointwise by
    the plain law of every pole set at the budgets tau - t_p, with the prefix slack; the
    ``proposals`` best positive (prefix, law) per budget and semantics are the cell's.
    Returns pairs (cells, combined candidate indices) and (T, 2, cells, proposals)."""
    G = family.size
    plain = prefix_tails(family)
    centres = np.stack([0.5 * (cells[:, 2 * a] + cells[:, 2 * a + 1]) for a in range(4)], 1)
    N, T = centres.shape[0], taus.size
    boxes = point_boxes(centres)
    combos, scores = [], []
    for p, pre in enumerate(prefixes.prefixes):
        enc = prefixes.enclose(boxes, pre.delta, pre.steps)
        slack = prefixes.slack(enc)
        mid = np.stack([0.5 * (enc.landing[:, 2 * a] + enc.landing[:, 2 * a + 1])
                        for a in range(4)], 1)
        live = np.nonzero((slack > 0) & (pre.duration < taus.max() - 1e-9))[0]
        shifted = np.maximum(taus - pre.duration, -1.0)
        shifted = np.where(shifted > -1e-9, np.maximum(shifted, 0.0), shifted)
        for g in plain:
            m = np.full((N, T, 2), -np.inf)
            if live.size:
                sc = family.candidate_point_scores(mid[live], g)
                m[live] = np.minimum(_margins(family, sc, shifted), slack[live, None, None])
            combos.append(G + p * G + g)
            scores.append(m.reshape(N, T * 2))
    M = np.stack(scores)                                   # (C, N, T*2)
    order = np.argsort(-M, axis=0)[:proposals]
    top = np.take_along_axis(M, order, axis=0)
    keep = top > 0
    idx = np.asarray(combos, dtype=np.int64)[order]
    best = np.where(keep, idx, -1)                         # (k, N, T*2)
    cell_idx = np.broadcast_to(np.arange(N)[None, :, None], order.shape)
    pairs = np.unique(np.stack([cell_idx[keep], idx[keep]], 1), axis=0) if keep.any() \
        else np.zeros((0, 2), dtype=np.int64)
    best = best.reshape(best.shape[0], N, T, 2).transpose(2, 3, 1, 0)
    if best.shape[-1] < proposals:
        pad = np.full(best.shape[:-1] + (proposals - best.shape[-1],), -1, dtype=np.int64)
        best = np.concatenate([best, pad], axis=-1)
    return pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64), best


def propose(family: FunnelFamily, cells: np.ndarray, taus: np.ndarray, proposals: int
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The search: (cell, candidate) pairs, the ``proposals`` best candidates by the pointwise
    margin of the cell centre at each budget and semantics, where that margin is positive;
    and these per (budget, semantics, cell), (T, 2, cells, proposals), -1 where none."""
    centres = np.stack([0.5 * (cells[:, 2 * a] + cells[:, 2 * a + 1]) for a in range(4)], 1)
    pc, pg = [], []
    best = np.full((proposals, taus.size * 2, centres.shape[0]), -1, dtype=np.int64)
    for i in range(0, centres.shape[0], _BLOCK):
        by, at, atb = family.point_scores(centres[i:i + _BLOCK])
        G, nb = by.shape[0], by.shape[1]
        m = np.stack([_margins(family, (by[g], at[g], atb[g]), taus) for g in range(G)])
        m = m.reshape(G, nb, -1)                           # (G, nb, T*2)
        order = np.argsort(-m, axis=0)[:proposals]         # (k, nb, T*2)
        top = np.take_along_axis(m, order, axis=0)
        keep = top > 0
        best[:order.shape[0], :, i:i + nb] = np.where(keep, order, -1).transpose(0, 2, 1)
        cell_idx = np.broadcast_to(np.arange(nb)[None, :, None], order.shape)
        pairs = np.unique(np.stack([cell_idx[keep] + i, order[keep]], 1), axis=0)
        pc.append(pairs[:, 0])
        pg.append(pairs[:, 1])
    best = best.reshape(proposals, taus.size, 2, centres.shape[0]).transpose(1, 2, 3, 0)
    if not pc:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), best
    return np.concatenate(pc).astype(np.int64), np.concatenate(pg).astype(np.int64), best


def build_library(family: FunnelFamily, grid: CellGrid, taus: np.ndarray,
                  proposals: int = 1, prefixes: PrefixSet | None = None,
                  prefix_proposals: int = 2) -> Library:
    """Propose, then accept by the cell certifier (module docstring); keeps accepted pairs.
    With ``prefixes``, the prefixed candidates are proposed and certified the same way."""
    t0 = time.perf_counter()
    taus = np.asarray(sorted(float(t) for t in taus))
    cells = grid.cells()
    pcell, pcand, best = propose(family, cells, taus, proposals)
    pbest = None
    if prefixes is not None and prefixes.size:
        qc, qg, pbest = propose_prefixed(family, prefixes, cells, taus, prefix_proposals)
        pcell, pcand = np.concatenate([pcell, qc]), np.concatenate([pcand, qg])
    margin = certify_pairs(family, cells, pcell, pcand, taus, prefixes)
    keep = (margin > 0).any(axis=(1, 2))
    return Library(family, grid, taus, pcell[keep], pcand[keep], margin[keep], best,
                   time.perf_counter() - t0, prefixes, pbest)


def library_from_dict(doc: Any, family: FunnelFamily, grid: CellGrid, taus: np.ndarray,
                      proposals: int, prefixes: PrefixSet | None = None,
                      prefix_proposals: int = 0) -> Library | None:
    """The library of a cached document, every pair certified again; None when the document
    is not of this grid, family and budgets, or a stored margin is not the certified one."""
    try:
        if doc.get("format") != FORMAT:
            return None
        if doc["grid"] != {"ranges": [list(r) for r in grid.ranges],
                           "counts": list(grid.counts)}:
            return None
        if json.loads(json.dumps(doc["family"])) != json.loads(json.dumps(family.to_dict())):
            return None
        if [float(t) for t in doc["taus"]] != [float(t) for t in taus]:
            return None
        P = int(doc["pairs"])
        pc = _decode(doc["pair_cells"], "<i8", (P,))
        pg = _decode(doc["pair_candidates"], "<i8", (P,))
        pm = _decode(doc["pair_margin"], "<f8", (P, taus.size, 2))
        if int(doc["proposals"]) != proposals:
            return None
        prop = _decode(doc["proposal"], "<i8", (taus.size, 2, grid.size, proposals))
        has = prefixes is not None and prefixes.size > 0
        if doc.get("prefixes") != (prefixes.to_dict() if has else None):
            return None
        kp = prefix_proposals if has else 0
        if int(doc.get("prefix_proposals", 0)) != kp:
            return None
        pprop = _decode(doc["prefix_proposal"], "<i8", (taus.size, 2, grid.size, kp))
    except (KeyError, TypeError, ValueError, AttributeError):
        return None
    total = family.size * (1 + (prefixes.size if has else 0))
    if P and (pc.min() < 0 or pc.max() >= grid.size or pg.min() < 0 or pg.max() >= total):
        return None
    if prop.min() < -1 or prop.max() >= family.size:
        return None
    if pprop.size and (pprop.min() < -1 or pprop.max() >= total
                       or ((pprop >= 0) & (pprop < family.size)).any()):
        return None
    cells = grid.cells()
    recomputed = certify_pairs(family, cells, pc, pg, taus, prefixes if has else None)
    same = (np.isinf(recomputed) & (recomputed == pm)) | (np.abs(recomputed - pm) <= _TOL)
    if not same.all():
        return None
    return Library(family, grid, taus, pc, pg, recomputed, prop, doc.get("build_seconds"),
                   prefixes if has else None, pprop if has else None)


def family_for(tube: Any) -> FunnelFamily:
    """The funnel family of a tube's spec ([library] table; base poles: the tube's)."""
    spec, lib = tube.spec, tube.spec.library
    return FunnelFamily.build(tube.model, tuple(tube.poles), tuple(lib.pole_scales),
                              tuple(lib.transfer_times), spec.options.step, spec.horizon,
                              math.radians(spec.options.heading_limit_deg),
                              hold=spec.hold is not None)


def prefixes_for(tube: Any) -> PrefixSet | None:
    """The saturating prefixes of a tube's [library] table (prefix_levels), else None."""
    spec, lib = tube.spec, tube.spec.library
    if not lib.prefix_levels:
        return None
    return PrefixSet.build(tube.model, tuple(lib.prefix_levels), tuple(lib.prefix_durations),
                           spec.options.step, math.radians(spec.options.heading_limit_deg))


def grid_for(spec: Any) -> CellGrid:
    lib = spec.library
    return CellGrid((lib.x, lib.y, lib.psi, lib.r), tuple(lib.cells))


def budgets_for(spec: Any) -> np.ndarray:
    """The budgets -t of the tube's stored times (options.slice_times, or 6 from -T to 0)."""
    o = spec.options
    times = list(o.slice_times) or [float(v) for v in np.linspace(-spec.horizon, 0.0, 6)]
    return np.asarray(sorted({round(-float(t), 12) for t in times}))


def library_for(tube: Any, *, cache: bool = True) -> Library:
    """The library of a tube whose spec has a [library] table: from the cache (re-checked,
    see the module docstring) or built and stored."""
    spec = tube.spec
    family, grid, taus = family_for(tube), grid_for(spec), budgets_for(spec)
    prefixes, kp = prefixes_for(tube), spec.library.prefix_proposals
    digest, sdig = library_digest(spec), spec.digest()
    if cache:
        doc = _cache.load(digest)
        if doc is not None and doc.get("spec_digest") == sdig:
            lib = library_from_dict(doc, family, grid, taus, spec.library.proposals,
                                    prefixes, kp)
            if lib is not None:
                return lib
    lib = build_library(family, grid, taus, spec.library.proposals, prefixes, kp)
    if cache:
        _cache.store(digest, lib.to_dict(digest, sdig))
    return lib


__all__ = ["CellGrid", "Library", "build_library", "candidate_margins", "certify_pairs",
           "library_digest", "library_for", "library_from_dict", "prefixes_for", "propose",
           "propose_prefixed"]
