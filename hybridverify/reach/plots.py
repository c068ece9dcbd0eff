"""Figures in the manner of thesis figures 5.2 and 5.3 (matplotlib, Agg backend).

Syntax:   plot_tube(tube, path, title=None)
Left:     the distance d(t) (5.10) along the optimal-control boundary trajectories.
Right:    the certified (x, y) slice at t = -T (filled, inner approximation), the optimal-control
          boundary (outer estimate, dashed), the boundary trajectories and the cone axis.
"""

from __future__ import annotations

import math
from pathlib import Path

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hybridverify.reach.tube import Tube


def plot_tube(tube: Tube, path: str | Path, title: str | None = None) -> Path:
    """Write the two-panel figure of a tube to ``path`` (PNG); returns the path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = tube.model
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.6))
    b = tube.ocp_boundary()
    for sol in b.solutions:
        d = m.distance(sol.states)
        ax1.plot(sol.times, d, color="tab:blue" if sol.side > 0 else "tab:orange", lw=0.8)
    ax1.axhline(m.rho, color="k", ls=":", lw=1, label="rho")
    ax1.set_xlabel("t (s)")
    ax1.set_ylabel("distance value d (m)")
    ax1.set_title("distance along the boundary trajectories")
    ax1.set_xlim(-tube.horizon, 0)
    ax1.legend(loc="upper right")
    if tube.slices:
        sl = tube.slice_at(-tube.horizon)
        X, Y = np.meshgrid(sl.xs, sl.ys, indexing="ij")
        ax2.contourf(X, Y, sl.margin, levels=[0, np.inf], colors=["tab:green"], alpha=0.45)
        ax2.contour(X, Y, sl.margin, levels=[0], colors=["tab:green"], linewidths=1.2)
    if b.size:
        ax2.plot(b.x0, b.upper, "k--", lw=1, label="optimal-control boundary (outer est.)")
        ax2.plot(b.x0, b.lower, "k--", lw=1)
        for sol in b.solutions:
            ax2.plot(sol.states[:, 0], sol.states[:, 1], color="0.6", lw=0.5)
    h = tube.cone_heading
    if h is not None:
        L = tube.horizon * max(m.closing_speed_range(0.0)[1], 0.1)
        ax2.plot([-L * math.cos(h), 0], [-L * math.sin(h), 0], "r-", lw=1.2,
                 label=f"cone axis {math.degrees(h):.1f} deg")
    circ = plt.Circle((0, 0), m.rho, fill=False, color="k", lw=0.8)
    ax2.add_patch(circ)
    if abs(m.nominal[1]) > 0 or abs(m.nominal[0]) > 0:
        xa, ya = ax2.get_xlim()[0] * 0.85, 0.0
        ax2.annotate("", xy=(xa + m.nominal[0], ya + m.nominal[1]), xytext=(xa, ya),
                     arrowprops={"arrowstyle": "->", "color": "tab:blue"})
        ax2.text(xa, ya - 0.2, "ocean current", color="tab:blue", fontsize=8)
    ax2.set_xlabel("x (m)")
    ax2.set_ylabel("y (m)")
    ax2.set_title(f"slice at t = -{tube.horizon:g} s, psi = {tube.slice_psi:g}: "
                  "certified (green)")
    ax2.set_aspect("equal", adjustable="datalim")
    ax2.legend(loc="lower left", fontsize=7)
    fig.suptitle(title or f"{tube.spec.name}: current {list(m.nominal)} +/- {list(m.bound)} m/s")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
