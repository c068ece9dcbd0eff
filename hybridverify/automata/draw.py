"""A matplotlib drawing of a hybrid automaton, for reports (figures 5.12, 5.15, 5.18 style).

Modes sit on a circle (in declaration order, the first at the top), edges are curved arrows
labelled with their guards, self-loops are small arcs outside the circle, terminal modes have a
double rim, and a taken path (a Trace, or edge names) is drawn red and thick.
"""

from __future__ import annotations

import math
from typing import Any

from hybridverify.automata.dot import taken_edges
from hybridverify.automata.model import Automaton

__all__ = ["draw", "circular_layout"]

_RED = "#d62728"


def circular_layout(automaton: Automaton, radius: float = 1.0) -> dict[str, tuple[float, float]]:
    """Mode name -> (x, y) on a circle, first mode at the top, clockwise."""
    names = automaton.mode_names
    n = len(names)
    if n == 1:
        return {names[0]: (0.0, 0.0)}
    return {name: (radius * math.sin(2 * math.pi * i / n), radius * math.cos(2 * math.pi * i / n))
            for i, name in enumerate(names)}


def _short(text: str, width: int = 28) -> str:
    return text if len(text) <= width else text[: width - 1] + "\u2026"


def draw(automaton: Automaton, path: Any = None, ax: Any = None, *,
         label_width: int = 28) -> Any:
    """Draw ``automaton`` on ``ax`` (a new figure when None); returns the axes."""
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, FancyArrowPatch

    if ax is None:
        _, ax = plt.subplots(figsize=(7, 7))
    edges_taken, modes_taken = taken_edges(path)
    pos = circular_layout(automaton)
    n = len(pos)
    r_node = 0.16 if n > 1 else 0.25
    for m in automaton.modes:
        x, y = pos[m.name]
        taken = m.name in modes_taken
        ax.add_patch(Circle((x, y), r_node, facecolor="#fde0dd" if taken else "#f0f0f0",
                            edgecolor=_RED if taken else "black", lw=1.5, zorder=3))
        if m.terminal:
            ax.add_patch(Circle((x, y), r_node * 0.85, fill=False, edgecolor="black", lw=1.0,
                                zorder=4))
        ax.text(x, y, m.name, ha="center", va="center", fontsize=8, zorder=5)

    def arrow(p0: tuple[float, float], p1: tuple[float, float], rad: float, taken: bool,
              dashed: bool) -> None:
        ax.add_patch(FancyArrowPatch(p0, p1, connectionstyle=f"arc3,rad={rad}",
                                     arrowstyle="-|>", mutation_scale=12,
                                     color=_RED if taken else "0.25", lw=2.4 if taken else 1.0,
                                     linestyle="--" if dashed else "-", zorder=2))

    pair_count: dict[tuple[str, str], int] = {}
    for e in automaton.edges:
        src, dst = str(e.source), e.target
        taken = e.name in edges_taken
        label = _short(e.guard.to_text() + (f" ?{e.event}" if e.event else ""), label_width)
        color = _RED if taken else "0.15"
        if src == dst:
            x, y = pos[src]
            norm = math.hypot(x, y) or 1.0
            ux, uy = (x / norm, y / norm) if (x, y) != (0.0, 0.0) else (0.0, 1.0)
            k = pair_count.get((src, dst), 0)
            pair_count[(src, dst)] = k + 1
            base = math.atan2(uy, ux) + 0.5 * k
            a0, a1 = base - 0.45, base + 0.45
            p0 = (x + r_node * math.cos(a0), y + r_node * math.sin(a0))
            p1 = (x + r_node * math.cos(a1), y + r_node * math.sin(a1))
            arrow(p0, p1, -1.8, taken, bool(e.event))
            lx, ly = x + 2.6 * r_node * math.cos(base), y + 2.6 * r_node * math.sin(base)
            ax.text(lx, ly, label, fontsize=6.5, ha="center", va="center", color=color)
            continue
        (x0, y0), (x1, y1) = pos[src], pos[dst]
        d = math.hypot(x1 - x0, y1 - y0) or 1.0
        ux, uy = (x1 - x0) / d, (y1 - y0) / d
        k = pair_count.get((src, dst), 0)
        pair_count[(src, dst)] = k + 1
        rad = 0.18 + 0.12 * k
        p0 = (x0 + r_node * ux, y0 + r_node * uy)
        p1 = (x1 - r_node * ux, y1 - r_node * uy)
        arrow(p0, p1, rad, taken, bool(e.event))
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2
        off = rad * d / 2
        lx, ly = mx + off * uy, my - off * ux
        ax.text(lx, ly, label, fontsize=6.5, ha="center", va="center", color=color,
                bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
                zorder=6)
    starts = automaton.initial_targets()
    for name in starts:
        x, y = pos[name]
        norm = math.hypot(x, y)
        ux, uy = (x / norm, y / norm) if norm else (0.0, 1.0)
        p0 = (x + ux * (r_node + 0.25) - 0.1 * uy, y + uy * (r_node + 0.25) + 0.1 * ux)
        p1 = (x + ux * r_node, y + uy * r_node)
        init_taken = any(e.target == name and e.name in edges_taken
                         for e in automaton.initial_edges)
        arrow(p0, p1, 0.0, init_taken, False)
        ax.plot([p0[0]], [p0[1]], "o", color="black", ms=4, zorder=3)
    ax.set_aspect("equal")
    lim = 1.0 + 4 * r_node if n > 1 else 1.0
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.axis("off")
    ax.set_title(automaton.name)
    return ax
