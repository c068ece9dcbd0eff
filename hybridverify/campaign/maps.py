"""Attainability maps of a campaign (matplotlib, Agg backend, PNG bytes).

* :func:`start_plane_map`: every run at its start position in the ROV frame (t = 0), coloured
  by its outcome (left) and by its verdict (right), with the dock at the origin, the ROV body,
  the safety zone D (circle of the safety radius, (4.28)) and, when given, the reach tube's
  t = -T slice (section 5.4) for the base case's current drawn over them.
* :func:`current_map`: for each current (binned in the ucx-vcy plane) the fraction of runs that
  docked, with the number of runs in each cell.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

from hybridverify.search.runner import ERROR_OUTCOMES  # noqa: E402
from hybridverify.verdicts import Status  # noqa: E402

OUTCOME_COLORS = {"docked": "#2ca02c", "aborted": "#ff7f0e", "missed": "#d62728",
                  "collided": "#9467bd", "incomplete": "#7f7f7f"}
VERDICT_COLORS = {Status.HOLDS: "#2ca02c", Status.VIOLATED: "#d62728",
                  Status.UNKNOWN: "#7f7f7f"}
_EXTRA = plt.get_cmap("tab10").colors


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=120, bbox_inches="tight")
    plt.close(fig)
    return buf.getvalue()


def _colors(values: Sequence[str], palette: Mapping[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    extra = iter(_EXTRA[4:] + _EXTRA[:4])
    for v in sorted(set(values)):
        if v in ERROR_OUTCOMES:
            continue
        out[v] = palette.get(v) or next(extra, "#17becf")
    return out


def _scene(ax, safety_radius: float, rov_size: Sequence[float],
           tube: Mapping[str, np.ndarray] | None) -> list:
    handles = []
    L, W = float(rov_size[0]), float(rov_size[1])
    ax.add_patch(Rectangle((0.0, -W / 2), L, W, facecolor="#444444", edgecolor="black",
                           zorder=4))
    ax.add_patch(Circle((0.0, 0.0), safety_radius, fill=False, linestyle="--",
                        edgecolor="black", linewidth=1.2, zorder=5))
    handles.append(Line2D([], [], color="black", linestyle="--",
                          label=f"safety zone D ({safety_radius:g} m)"))
    handles.append(Line2D([], [], color="#444444", marker="s", linestyle="", markersize=8,
                          label="ROV body (moves +x)"))
    if tube is not None and len(tube.get("x", [])) >= 2:
        x = np.asarray(tube["x"])
        poly = np.column_stack([np.concatenate([x, x[::-1]]),
                                np.concatenate([tube["upper"], tube["lower"][::-1]])])
        ax.add_patch(Polygon(poly, closed=True, facecolor="#1f77b4", alpha=0.15,
                             edgecolor="#1f77b4", linewidth=1.5, zorder=3))
        handles.append(Line2D([], [], color="#1f77b4", linewidth=6, alpha=0.4,
                              label=tube.get("label", "reach tube")))
    ax.plot([0.0], [0.0], marker="*", color="gold", markeredgecolor="black", markersize=12,
            linestyle="", zorder=6)
    handles.append(Line2D([], [], marker="*", color="gold", markeredgecolor="black",
                          linestyle="", markersize=10, label="dock entry"))
    return handles


def start_plane_map(rows: Sequence[Mapping[str, Any]], *, safety_radius: float = 5.0,
                    rov_size: Sequence[float] = (2.1, 1.6, 1.7),
                    tube: Mapping[str, np.ndarray] | None = None, title: str = "") -> bytes:
    """Outcome and verdict of every run over its start position (ROV frame), as PNG."""
    xs = np.array([float(r["x"]) for r in rows]) if rows else np.zeros(0)
    ys = np.array([float(r["y"]) for r in rows]) if rows else np.zeros(0)
    xlo = min([*xs, -safety_radius, 0.0]) - 3.0
    xhi = max([*xs, safety_radius, float(rov_size[0])]) + 3.0
    ylo = min([*ys, -safety_radius]) - 3.0
    yhi = max([*ys, safety_radius]) + 3.0
    aspect = (xhi - xlo) / (yhi - ylo)
    width = 9.0
    height = float(np.clip(width / aspect, 2.5, 9.0))
    fig, axes = plt.subplots(2, 1, figsize=(width + 4.0, 2 * height + 1.2),
                             layout="constrained")
    size = float(np.clip(5000.0 / max(len(rows), 1), 6.0, 60.0))
    for ax, column, palette, heading in ((axes[0], "outcome", OUTCOME_COLORS, "outcome"),
                                         (axes[1], "verdict", VERDICT_COLORS, "verdict")):
        values = [str(r.get(column) or "") for r in rows]
        failed = np.array([r.get("outcome") in ERROR_OUTCOMES for r in rows], dtype=bool)
        handles = _scene(ax, safety_radius, rov_size, tube)
        colors = _colors([v for v, f in zip(values, failed) if not f], palette)
        for value, color in colors.items():
            sel = np.array([v == value for v in values]) & ~failed
            ax.scatter(xs[sel], ys[sel], s=size, color=color, edgecolors="none", zorder=2)
            handles.append(Line2D([], [], marker="o", color=color, linestyle="",
                                  label=f"{value} ({int(sel.sum())})"))
        if failed.any():
            ax.scatter(xs[failed], ys[failed], s=size * 1.5, color="black", marker="x",
                       zorder=7)
            handles.append(Line2D([], [], marker="x", color="black", linestyle="",
                                  label=f"error/timeout ({int(failed.sum())})"))
        ax.set_title(f"{heading} by start position")
        ax.set_xlabel("x at t = 0, ROV frame (m)")
        ax.set_xlim(xlo, xhi)
        ax.set_ylim(ylo, yhi)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, alpha=0.3)
        ax.set_ylabel("y at t = 0, ROV frame (m)")
        ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8,
                  framealpha=0.85)
    if title:
        fig.suptitle(title)
    return _png(fig)


def _edges(values: np.ndarray, max_levels: int = 12, bins: int = 8) -> np.ndarray:
    uniq = np.unique(values)
    if uniq.size <= max_levels:
        if uniq.size == 1:
            return np.array([uniq[0] - 0.05, uniq[0] + 0.05])
        mids = 0.5 * (uniq[1:] + uniq[:-1])
        return np.concatenate([[uniq[0] - (mids[0] - uniq[0])], mids,
                               [uniq[-1] + (uniq[-1] - mids[-1])]])
    return np.linspace(values.min(), values.max() + 1e-12, bins + 1)


def current_map(rows: Sequence[Mapping[str, Any]], title: str = "") -> bytes:
    """The fraction of runs that docked for each current (ucx, vcy bins), as PNG."""
    ok = [r for r in rows if r.get("outcome") not in ERROR_OUTCOMES]
    fig, ax = plt.subplots(figsize=(7, 6))
    if not ok:
        ax.text(0.5, 0.5, "no completed runs", ha="center", va="center")
        ax.set_axis_off()
        return _png(fig)
    u = np.array([float(r["ucx"]) for r in ok])
    v = np.array([float(r["vcy"]) for r in ok])
    docked = np.array([r.get("outcome") == "docked" for r in ok], dtype=float)
    ue, ve = _edges(u), _edges(v)
    n, _, _ = np.histogram2d(u, v, bins=[ue, ve])
    d, _, _ = np.histogram2d(u, v, bins=[ue, ve], weights=docked)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(n > 0, d / np.maximum(n, 1), np.nan)
    mesh = ax.pcolormesh(ue, ve, frac.T, cmap="RdYlGn", vmin=0.0, vmax=1.0, shading="flat")
    fig.colorbar(mesh, ax=ax, label="fraction docked")
    if n.size <= 144:
        for i in range(len(ue) - 1):
            for j in range(len(ve) - 1):
                if n[i, j] > 0:
                    ax.text(0.5 * (ue[i] + ue[i + 1]), 0.5 * (ve[j] + ve[j + 1]),
                            f"{frac[i, j]:.2f}\n({int(n[i, j])})", ha="center", va="center",
                            fontsize=7)
    ax.set_xlabel("ucx, earth frame (m/s)")
    ax.set_ylabel("vcy, earth frame (m/s)")
    ax.set_title(title or "fraction docked per current")
    return _png(fig)
