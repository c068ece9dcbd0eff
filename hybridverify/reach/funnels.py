"""A richer certified strategy family, and certified margins of 4-D cells (issue 14 item 1).

Syntax:   fam = FunnelFamily.build(model, base_poles, pole_scales, transfer_times, step,
                                   horizon, heading_limit)
          by, at, atb = fam.point_scores(states)            # (G, N, M+1) per candidate
          by, at, atb = fam.cell_scores(cells, candidate)    # one candidate, cells (N, 8)
          fam.policy(candidate, state)                       # the TrackingPolicy it names
Family:   candidate g = (pole set p, law c): the chain law of strategy.py with the poles
          scale_p * base_poles (slow to fast), either plain (c = 0) or tracking the
          rest-to-rest reference of reference.py with transfer time sf_c (c >= 1).  Every
          candidate is a ChainStrategy with its own Enclosure and Certifier (membership.py),
          so each is certified by the unchanged argument of membership.py steps 1-6, with the
          spec's current, mismatch and hold terms (disturbance.py).  Which candidate a cell
          uses is chosen by a search (library.py): evidence only; the certifier decides.
Cells:    rows (x0, x1, y0, y1, psi0, psi1, r0, r1), the box of states [x0, x1] x [y0, y1] x
          [psi0, psi1] x [r0, r1].  Why the cell score bounds the margin of every state of the
          cell (docs/reach.md, "A library of certified cells"):
          a. xi0 = (y, U sin psi + vcy, U cos psi r) of every state of the cell lies in the
             box X0 = [y0, y1] x U [sin psi0, sin psi1] + vcy x U [cos psi]_cell [r0, r1]
             (sin is increasing on |psi| < pi/2; the interval product; widened outward).
          b. Every tracked projection of every nominal motion (the plain law: e^{As} xi0; the
             reference: its polynomial, whose coefficients are linear in xi0) is linear in
             xi0, so its range over X0 is the hull of its values at the 8 vertices of X0; the
             chord bound of step 2 is a norm (plain law) or a sum of |linear| terms (the
             reference's Taylor sum), convex in xi0, so its maximum over X0 is at a vertex.
          c. Hence the hull of the 8 vertex node and interval boxes, widened by the largest
             vertex chord bound and the disturbance half-widths, holds the boxes B_j of every
             state of the cell; steps 3-6 run on these hull boxes exactly as for a point (the
             same Certifier code), with the along-track bounds from x0 (lower) and x1
             (upper), the start heading check at max |psi| and the start distance at the
             farthest corner (rounded up).  This is Certifier.cell_node_scores with a hull of
             8 vertices in xi0 instead of 2 ends in y.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hybridverify.reach.dynamics import DockingModel, wrap_heading
from hybridverify.reach.membership import Certifier, Enclosure
from hybridverify.reach.strategy import ChainStrategy, TrackingPolicy

_CHUNK = 256      # rows per vectorized block (bounded working set)
_WIDEN = 1e-12    # relative outward widening of the xi0 box (float64 sin/cos: ~1 ulp)


@dataclass(frozen=True)
class Candidate:
    """One strategy of the family: pole set ``poles`` and transfer time ``sf`` (None: the
    plain law)."""

    index: int
    pole_set: int
    poles: tuple[float, ...]
    sf: float | None

    @property
    def name(self) -> str:
        law = "feedback" if self.sf is None else f"transfer {self.sf:g} s"
        return f"poles {list(self.poles)}, {law}"

    def to_dict(self) -> dict:
        return {"poles": list(self.poles), "sf": self.sf}


class FunnelFamily:
    """The candidates of the module docstring, with one Certifier per pole set."""

    def __init__(self, model: DockingModel, pole_sets: list[tuple[float, ...]],
                 transfer_steps: tuple[int, ...], step: float, horizon: float,
                 heading_limit: float, hold: bool):
        self.model = model
        self.step = float(step)
        self.heading_limit = float(heading_limit)
        self.transfer_steps = tuple(int(k) for k in transfer_steps)
        self.strategies: list[ChainStrategy] = []
        self.certifiers: list[Certifier] = []     # all laws of one pole set (point scores)
        self._single: dict[tuple[int, int], Certifier] = {}   # (p, k): one reference law
        for poles in pole_sets:
            st = ChainStrategy.from_poles(model, tuple(poles))
            enc = Enclosure.build(st, horizon, step, rate_direction=hold)
            self.strategies.append(st)
            self.certifiers.append(Certifier(st, enc, heading_limit, self.transfer_steps))
        per = 1 + len(self.transfer_steps)
        self.candidates = tuple(
            Candidate(p * per + c, p, tuple(float(v) for v in pole_sets[p]),
                      None if c == 0 else self.transfer_steps[c - 1] * self.step)
            for p in range(len(pole_sets)) for c in range(per))
        self._per = per

    @staticmethod
    def build(model: DockingModel, base_poles: tuple[float, ...], pole_scales: tuple[float, ...],
              transfer_times: tuple[float, ...], step: float, horizon: float,
              heading_limit: float, hold: bool = False) -> "FunnelFamily":
        """Pole sets scale * base_poles for each scale; transfer times rounded to node steps."""
        sets = [tuple(s * p for p in base_poles) for s in pole_scales]
        steps = tuple(sorted({max(1, int(round(t / step))) for t in transfer_times}))
        return FunnelFamily(model, sets, steps, step, horizon, heading_limit, hold)

    @property
    def size(self) -> int:
        return len(self.candidates)

    @property
    def rho(self) -> float:
        return float(self.model.rho)

    # -- the certifier of one candidate ---------------------------------------------------------
    def _law(self, g: int) -> tuple[Certifier, int]:
        p, c = divmod(int(g), self._per)
        return self.certifiers[p], c

    def _single_certifier(self, p: int, c: int) -> Certifier:
        """A Certifier whose reference candidate is exactly law c of pole set p."""
        key = (p, c)
        if key not in self._single:
            base = self.certifiers[p]
            self._single[key] = Certifier(base.strategy, base.enc, self.heading_limit,
                                          (self.transfer_steps[c - 1],))
        return self._single[key]

    def _nominals(self, g: int, xi0: np.ndarray):
        """(nom, left, right, chord) of candidate g from chain states xi0 (N, n)."""
        p, c = divmod(int(g), self._per)
        if c == 0:
            return self.certifiers[p]._nominal_feedback(xi0)
        return self._single_certifier(p, c)._nominal_references(xi0)

    # -- scores ---------------------------------------------------------------------------------
    def point_scores(self, states: np.ndarray):
        """Per-candidate node scores (by, at, atb), each (G, N, M+1) (atb: M), of points, as
        Certifier.node_scores computes them before its maximum over candidates."""
        s = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        N = s.shape[0]
        outs = []
        for i in range(0, N, _CHUNK):
            part = s[i:i + _CHUNK]
            rows = []
            for cert in self.certifiers:
                C = 1 + cert._nref
                stack = cert._stacked_nominals(part)
                by, at, atb = cert._score(np.tile(part, (C, 1)), *stack)
                rows.append([a.reshape(C, part.shape[0], -1) for a in (by, at, atb)])
            outs.append([np.concatenate([r[k] for r in rows], axis=0) for k in range(3)])
        return tuple(np.concatenate([o[k] for o in outs], axis=1) for k in range(3))

    def candidate_point_scores(self, states: np.ndarray, g: int):
        """Node scores (by, at, atb), (N, M+1), of candidate g alone at points (N, n): the
        pointwise certificate of that one strategy (membership.py steps 1-6)."""
        s = np.atleast_2d(np.asarray(states, dtype=float)).copy()
        s[:, 2] = wrap_heading(s[:, 2])
        cert, _ = self._law(g)
        outs = []
        for i in range(0, s.shape[0], _CHUNK):
            part = s[i:i + _CHUNK]
            nom = self._nominals(g, cert.strategy.xi(part))
            outs.append(cert._score(part, *nom))
        return tuple(np.concatenate([o[k] for o in outs], axis=0) for k in range(3))

    def cell_scores(self, cells: np.ndarray, g: int):
        """Node scores (by, at, atb), (N, M+1), of candidate g on 4-D cells (N, 8): lower
        bounds of the margin of every state of each cell (module docstring, a-c)."""
        c = np.atleast_2d(np.asarray(cells, dtype=float))
        if c.shape[1] != 8:
            raise ValueError("cells are rows (x0, x1, y0, y1, psi0, psi1, r0, r1)")
        if not (np.all(c[:, 1] >= c[:, 0]) and np.all(c[:, 3] >= c[:, 2])
                and np.all(c[:, 5] >= c[:, 4]) and np.all(c[:, 7] >= c[:, 6])):
            raise ValueError("a cell needs lo <= hi on every axis")
        if np.any(np.maximum(np.abs(c[:, 4]), np.abs(c[:, 5])) >= 0.5 * math.pi):
            raise ValueError("cell headings must lie in (-pi/2, pi/2)")
        outs = [self._cell_block(c[i:i + _CHUNK], g) for i in range(0, c.shape[0], _CHUNK)]
        return tuple(np.concatenate([o[k] for o in outs], axis=0) for k in range(3))

    def _cell_block(self, c: np.ndarray, g: int):
        cert, _ = self._law(g)
        m = self.model
        N = c.shape[0]
        lo, hi = xi0_box(m, c)
        # the 8 vertices of the xi0 box, vertex-major rows
        n = lo.shape[1]
        verts = []
        for bits in range(2 ** n):
            pick = [(bits >> i) & 1 for i in range(n)]
            verts.append(np.stack([hi[:, i] if pick[i] else lo[:, i] for i in range(n)], 1))
        parts = [self._nominals(g, v) for v in verts]
        nom = np.stack([q[0] for q in parts])            # (V, N, M+1, n)
        left = np.stack([q[1] for q in parts])
        right = np.stack([q[2] for q in parts])
        chord = np.stack([q[3] for q in parts]).max(axis=0)
        dl = cert.enc.delta[None]
        nlo = nom.min(axis=0) - dl[..., :n]
        nhi = nom.max(axis=0) + dl[..., :n]
        blo = np.minimum(left.min(axis=0), right.min(axis=0)) - chord - dl[:, 1:]
        bhi = np.maximum(left.max(axis=0), right.max(axis=0)) + chord + dl[:, 1:]
        apsi = np.maximum(np.abs(c[:, 4]), np.abs(c[:, 5]))
        x2 = np.maximum(c[:, 0] ** 2, c[:, 1] ** 2)
        y2 = np.maximum(c[:, 2] ** 2, c[:, 3] ** 2)
        d0 = np.nextafter(np.sqrt(x2 + y2 + m.k * apsi ** 2), np.inf)
        by, at, atb = cert._score_boxes(c[:, 0], c[:, 1], apsi, d0, nlo, nhi, blo, bhi)
        assert by.shape[0] == N
        return by, at, atb

    def select(self, scores, taus: np.ndarray, semantics: str) -> np.ndarray:
        """Margins (N,) of one candidate's node scores (by, at, atb) at budgets taus (N,)
        (Certifier.select: "by" uses the largest node <= tau, "at" the node or interval)."""
        by, at, atb = scores
        zeros = np.zeros(by.shape, dtype=int)
        best = (zeros, zeros, zeros[:, :-1])
        margin, _ = self.certifiers[0].select((by, at, atb, best),
                                              np.broadcast_to(taus, (by.shape[0],)), semantics)
        return margin

    def policy(self, g: int, state: np.ndarray) -> TrackingPolicy:
        """The strategy candidate g names for a start state (its reference from that state)."""
        cand = self.candidates[int(g)]
        st = self.strategies[cand.pole_set]
        if cand.sf is None:
            return TrackingPolicy.plain(st)
        return TrackingPolicy.transfer(st, np.asarray(state, dtype=float), cand.sf)

    def to_dict(self) -> dict:
        return {"candidates": [c.to_dict() for c in self.candidates], "step": self.step,
                "heading_limit": self.heading_limit}


def xi0_box(model: DockingModel, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward box (lo, hi), each (N, n), of the chain coordinates xi0 of every state of the
    cells (module docstring, a)."""
    c = cells
    U, vcy = model.U, model.nominal[1]
    ylo, yhi = c[:, 2], c[:, 3]
    s_lo, s_hi = U * np.sin(c[:, 4]) + vcy, U * np.sin(c[:, 5]) + vcy
    cols_lo, cols_hi = [ylo, s_lo], [yhi, s_hi]
    if model.kind == "lauv-yaw":
        amax = np.maximum(np.abs(c[:, 4]), np.abs(c[:, 5]))
        amin = np.where((c[:, 4] <= 0) & (c[:, 5] >= 0), 0.0,
                        np.minimum(np.abs(c[:, 4]), np.abs(c[:, 5])))
        clo, chi = U * np.cos(amax), U * np.cos(amin)        # U cos psi, both > 0
        prods = np.stack([clo * c[:, 6], clo * c[:, 7], chi * c[:, 6], chi * c[:, 7]])
        cols_lo.append(prods.min(axis=0))
        cols_hi.append(prods.max(axis=0))
    lo, hi = np.stack(cols_lo, 1), np.stack(cols_hi, 1)
    pad = _WIDEN * (1.0 + np.maximum(np.abs(lo), np.abs(hi)))
    return lo - pad, hi + pad
