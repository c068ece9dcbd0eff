"""The figures an analyst expects in a safety report (thesis figures 5.2-5.3, 6.1-6.3, 6.20-6.21).

Every function draws from plain arrays and returns PNG bytes, so the report can embed them in a
self-contained HTML file.  matplotlib runs with the non-interactive Agg backend.  Figures are
drawn at a modest resolution (``DPI``) so that a four-case report renders in a few seconds.

Conventions (as the thesis' figures): positions in the ROV body frame with the dock entry at
the origin and the ROV body ahead of it (x in [0, L]); z positive down; fins in degrees,
thrust in newtons; the reach-set cone is the certified slice of the backward reach tube.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle, Polygon, Rectangle  # noqa: E402

# Mode colours avoid the colours that carry meaning in the figures: red (limits, safety zone),
# green (dock, waypoints), purple (reach tube) and cyan (ROV).
MODE_COLORS = ("tab:blue", "tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:gray",
               "navy", "goldenrod", "teal", "magenta", "black", "salmon")
DPI = 80
MAX_POINTS = 1500          # samples drawn per line (longer series are thinned evenly)
_TUBE = "tab:purple"
_LIMIT = "tab:red"


@dataclass
class CaseSeries:
    """What the case figures need, in the ROV body frame and SI units."""

    t: np.ndarray
    rel: np.ndarray                  # (N, 3) AUV position in the ROV frame
    modes: Sequence[str]             # mode name at each sample
    nu: np.ndarray                   # (N, 6) AUV body velocities relative to the water
    inputs: np.ndarray               # (N, 3) [X_prop, delta_R, delta_S]
    distance: np.ndarray             # (N,) distance to the dock
    waypoints: np.ndarray | None = None           # (M, 2 or 3) in the ROV frame
    tube_boundary: list[np.ndarray] = field(default_factory=list)   # polylines (K, 2), ROV frame
    tube_fill: list[np.ndarray] = field(default_factory=list)       # certified slices (K, 2),
    #                                   closed outlines, the first the largest (t = -T)
    inside_brs: np.ndarray | None = None          # (N,) bool: sample certified inside the tube
    current: tuple[float, float] | None = None    # ROV-frame current (x, y) in m/s, for an arrow
    safety_radius: float = 5.0
    dock_radius: float = 0.5
    rov_size: tuple[float, float, float] = (2.1, 1.6, 1.7)
    fin_limit: float = float(np.deg2rad(20.0))
    thrust_limit: float = 20.0
    jumps: Sequence[tuple[float, str]] = ()       # (time, target mode)
    title: str = ""
    mode_order: Sequence[str] = ()                # all mode names: the same colour everywhere

    def mode_names(self) -> list[str]:
        """The colour order of the modes (``mode_order`` first, then the ones seen)."""
        return list(dict.fromkeys([*self.mode_order, *self.modes]))


def _png(fig: Any, dpi: int = DPI) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue()


def _thin(n: int) -> np.ndarray:
    """Indices of at most MAX_POINTS evenly spread samples, always keeping the last."""
    if n <= MAX_POINTS:
        return np.arange(n)
    idx = np.linspace(0, n - 1, MAX_POINTS).round().astype(int)
    return np.unique(idx)


def _mode_segments(modes: Sequence[str]) -> list[tuple[int, int, str]]:
    """(start, stop, mode) index runs of constant mode."""
    runs = []
    start = 0
    for i in range(1, len(modes) + 1):
        if i == len(modes) or modes[i] != modes[start]:
            runs.append((start, i, modes[start]))
            start = i
    return runs


def _mode_color(names: list[str], mode: str) -> Any:
    if mode not in names:
        names.append(mode)
    return MODE_COLORS[names.index(mode) % len(MODE_COLORS)]


def _plot_by_mode(ax: Any, x: np.ndarray, y: np.ndarray, modes: Sequence[str],
                  names: list[str], mask: np.ndarray | None = None, lw: float = 1.6,
                  label: bool = True) -> None:
    """A line coloured by mode (each run joined to the next sample, so the line is whole)."""
    n = len(x)
    for a, b, mode in _mode_segments(modes):
        idx = np.arange(a, min(b + 1, n))
        if mask is not None:
            idx = idx[mask[idx]]
        if len(idx) == 0:
            continue
        if len(idx) > MAX_POINTS:
            idx = idx[_thin(len(idx))]
        col = _mode_color(names, mode)
        ax.plot(x[idx], y[idx], color=col, lw=lw, label=mode if label else None)


def _dedupe_legend(ax: Any, **kwargs: Any) -> None:
    handles, labels = ax.get_legend_handles_labels()
    uniq = dict(zip(labels, handles))
    if uniq:
        ax.legend(uniq.values(), uniq.keys(), **kwargs)


def _mark_jumps(ax: Any, jumps: Sequence[tuple[float, str]], label: bool = True) -> None:
    """Vertical lines at the mode switches, labelled with the mode entered."""
    for t, target in jumps:
        ax.axvline(t, color="0.55", lw=0.6, ls="-", zorder=1)
        if label:
            ax.text(t, 0.98, f" {target}", rotation=90, fontsize=6, va="top", ha="right",
                    transform=ax.get_xaxis_transform(), color="0.3")


def _draw_tube(ax: Any, c: CaseSeries, all_slices: bool = False) -> None:
    """The reach-set cone: certified slices filled (outer t = -T first), OCP boundary lines."""
    fills = c.tube_fill if all_slices else c.tube_fill[:1]
    for k, poly in enumerate(fills):
        poly = np.asarray(poly, dtype=float)
        if len(poly) < 3:
            continue
        first = k == 0
        ax.add_patch(Polygon(poly, closed=True, facecolor=_TUBE if first else "none",
                             alpha=0.25 if first else 0.7, edgecolor=_TUBE, lw=0.8,
                             label="reach tube (certified)" if first else None, zorder=2))
    for k, line in enumerate(c.tube_boundary):
        line = np.asarray(line, dtype=float)
        if len(line):
            ax.plot(line[:, 0], line[:, 1], color="k", lw=0.8, zorder=3,
                    label="reach-set boundary (OCP)" if k == 0 else None)


def _draw_current(ax: Any, c: CaseSeries, length_pt: float = 28.0) -> None:
    """An arrow for the ocean current in the ROV frame (as figure 6.20), in the lower left.

    The arrow's direction is the current's on screen (the XY axes have equal aspect), its
    length fixed; the speed is written beside it.
    """
    if c.current is None:
        return
    cx, cy = float(c.current[0]), float(c.current[1])
    speed = float(np.hypot(cx, cy))
    if speed < 1e-9:
        return
    tip = (0.10 + 0.5 * cx / speed * 0.06, 0.12 + 0.5 * cy / speed * 0.10)
    ax.annotate("", xy=tip, xycoords="axes fraction",
                xytext=(-cx / speed * length_pt, -cy / speed * length_pt),
                textcoords="offset points",
                arrowprops={"arrowstyle": "-|>", "color": "tab:blue", "lw": 1.6})
    ax.text(0.16, 0.05, f"current {speed:.2f} m/s", transform=ax.transAxes, fontsize=7,
            color="tab:blue")


def trajectory_figure(c: CaseSeries) -> bytes:
    """XY and XZ trajectory in the ROV frame, coloured by mode, with waypoints, the reach-set
    cone, the safety circle, the ROV body and the dock (figures 6.1 and 6.20)."""
    fig, (ax_xy, ax_xz) = plt.subplots(1, 2, figsize=(11, 4.2))
    names = c.mode_names()
    _plot_by_mode(ax_xy, c.rel[:, 0], c.rel[:, 1], c.modes, names, label=False)
    _plot_by_mode(ax_xz, c.rel[:, 0], c.rel[:, 2], c.modes, names)
    for ax, k in ((ax_xy, 1), (ax_xz, 2)):
        ax.plot(c.rel[0, 0], c.rel[0, k], "ko", ms=4, label="start" if k == 1 else None)
        ax.plot(c.rel[-1, 0], c.rel[-1, k], "k*", ms=7, label="end" if k == 1 else None)
    ax_xy.add_patch(Circle((0.0, 0.0), c.safety_radius, fill=False, ls="--", color=_LIMIT,
                           lw=1.0, label=f"safety zone {c.safety_radius:g} m"))
    L, W, H = c.rov_size
    ax_xy.add_patch(Rectangle((0.0, -W / 2), L, W, facecolor="tab:cyan", alpha=0.45,
                              edgecolor="k", lw=0.6, label="ROV"))
    ax_xz.add_patch(Rectangle((0.0, -H / 2), L, H, facecolor="tab:cyan", alpha=0.45,
                              edgecolor="k", lw=0.6))
    for ax in (ax_xy, ax_xz):
        ax.plot([0.0, 0.0], [-c.dock_radius, c.dock_radius], color="tab:green", lw=3,
                label="dock" if ax is ax_xy else None, zorder=4)
    _draw_tube(ax_xy, c)
    if c.waypoints is not None and len(c.waypoints):
        wp = np.asarray(c.waypoints, dtype=float)
        ax_xy.plot(wp[:, 0], wp[:, 1], "--", color="tab:green", lw=0.8)
        ax_xy.plot(wp[:, 0], wp[:, 1], "s", mfc="tab:green", mec="k", ms=5, label="waypoints")
    ax_xy.set_xlabel("x (m, ROV frame)")
    ax_xy.set_ylabel("y (m)")
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.grid(alpha=0.3)
    ax_xy.set_title("horizontal plane", fontsize=9)
    _dedupe_legend(ax_xy, fontsize=6.5, loc="best", ncol=2, framealpha=0.8)
    ax_xz.set_xlabel("x (m, ROV frame)")
    ax_xz.set_ylabel("z (m, down)")
    ax_xz.invert_yaxis()
    ax_xz.grid(alpha=0.3)
    ax_xz.set_title("vertical plane", fontsize=9)
    _dedupe_legend(ax_xz, fontsize=7, loc="best", title="mode", title_fontsize=7)
    _draw_current(ax_xy, c)
    fig.suptitle(c.title or "Trajectory in the ROV frame", fontsize=10)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.12, top=0.88, wspace=0.18)
    return _png(fig)


def final_approach_figure(c: CaseSeries, window: float = 8.0) -> bytes:
    """The last metres in the horizontal plane with the reach tube (figures 6.21, 6.34, 6.36).

    Samples certified inside the tube are marked; every slice of the tube is outlined (the
    filled one is t = -T, the inner ones have less time left).
    """
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    tube_x = [float(np.min(np.asarray(p)[:, 0])) for p in c.tube_fill if len(p)]
    tube_x += [float(np.min(np.asarray(p)[:, 0])) for p in c.tube_boundary if len(p)]
    window = max(window, -min(tube_x, default=0.0) + 1.0)
    mask = (c.rel[:, 0] > -window) & (c.rel[:, 0] < 2.5)
    names = c.mode_names()
    _plot_by_mode(ax, c.rel[:, 0], c.rel[:, 1], c.modes, names, mask=mask)
    if c.inside_brs is not None:
        ins = np.asarray(c.inside_brs, dtype=bool) & mask
        if ins.any():
            idx = np.nonzero(ins)[0]
            idx = idx[:: max(1, len(idx) // 60)]
            ax.plot(c.rel[idx, 0], c.rel[idx, 1], ".", color="k", ms=3,
                    label="certified inside the tube")
    _draw_tube(ax, c, all_slices=True)
    L, W, _ = c.rov_size
    ax.add_patch(Rectangle((0.0, -W / 2), L, W, facecolor="tab:cyan", alpha=0.45,
                           edgecolor="k", lw=0.6, label="ROV"))
    ax.plot([0, 0], [-c.dock_radius, c.dock_radius], color="tab:green", lw=4, alpha=0.8,
            label=f"dock ({c.dock_radius:g} m)")
    ys = [c.rel[mask, 1]] if mask.any() else []
    ys += [np.asarray(p)[:, 1] for p in (*c.tube_fill[:1], *c.tube_boundary) if len(p)]
    ys.append(np.array([-W / 2, W / 2]))
    yall = np.concatenate(ys)
    pad = 0.15 * max(float(np.ptp(yall)), 1.0)
    ax.set_ylim(float(yall.min()) - pad, float(yall.max()) + pad)
    ax.set_xlim(-window, 1.0)
    ax.set_xlabel("x (m, ROV frame)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    _dedupe_legend(ax, fontsize=7, loc="best")
    ax.set_title((c.title + ": " if c.title else "") + "final approach", fontsize=10)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.12, top=0.92)
    return _png(fig)


def distance_figure(c: CaseSeries) -> bytes:
    """Position in the ROV frame and distance to the dock against time, with the mode
    switches marked (figure 6.2)."""
    fig, (ax_p, ax) = plt.subplots(1, 2, figsize=(11, 3.2))
    idx = _thin(len(c.t))
    for k, name in enumerate("xyz"):
        ax_p.plot(c.t[idx], c.rel[idx, k], label=name)
    ax_p.set_xlabel("t (s)")
    ax_p.set_ylabel("position in the ROV frame (m)")
    ax_p.legend(fontsize=7)
    _mark_jumps(ax_p, c.jumps, label=False)
    ax.plot(c.t[idx], c.distance[idx], color="tab:blue", label="distance to dock")
    ax.axhline(c.safety_radius, color=_LIMIT, ls="--", lw=0.8, label="safety zone")
    ax.axhline(c.dock_radius, color="tab:green", ls=":", lw=0.8,
               label=f"dock radius {c.dock_radius:g} m")
    _mark_jumps(ax, c.jumps)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("distance to dock (m)")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=7, loc="lower left")
    for a in (ax_p, ax):
        a.grid(alpha=0.3)
    fig.subplots_adjust(left=0.06, right=0.99, bottom=0.15, top=0.95, wspace=0.18)
    return _png(fig)


def actuation_figure(c: CaseSeries) -> bytes:
    """Body velocities and actuation against time with the limits drawn (figures 6.3, 6.21):
    thrust in N, fins in degrees."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 5.0), sharex=True)
    idx = _thin(len(c.t))
    t = c.t[idx]
    ax = axes[0, 0]
    for i, name in enumerate("uvw"):
        ax.plot(t, c.nu[idx, i], label=name)
    ax.set_ylabel("linear (m/s)")
    ax.legend(fontsize=7)
    ax = axes[0, 1]
    for i, name in enumerate("pqr"):
        ax.plot(t, c.nu[idx, 3 + i], label=name)
    ax.set_ylabel("angular (rad/s)")
    ax.legend(fontsize=7)
    ax = axes[1, 0]
    ax.plot(t, c.inputs[idx, 0], color="tab:blue", label="X_prop")
    for s in (-1, 1):
        ax.axhline(s * c.thrust_limit, color=_LIMIT, ls="--", lw=0.8,
                   label="limit" if s > 0 else None)
    ax.set_ylabel("thrust (N)")
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=7)
    ax = axes[1, 1]
    ax.plot(t, np.rad2deg(c.inputs[idx, 1]), label="rudder")
    ax.plot(t, np.rad2deg(c.inputs[idx, 2]), label="stern plane")
    for s in (-1, 1):
        ax.axhline(s * np.rad2deg(c.fin_limit), color=_LIMIT, ls="--", lw=0.8,
                   label="limit" if s > 0 else None)
    ax.set_ylabel("fins (deg)")
    ax.set_xlabel("t (s)")
    ax.legend(fontsize=7)
    for a in axes.ravel():
        a.grid(alpha=0.3)
        _mark_jumps(a, c.jumps, label=False)
    fig.suptitle("body velocities relative to the water, and actuation", fontsize=10)
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.1, top=0.92, wspace=0.18, hspace=0.12)
    return _png(fig)


def margin_figure(t: np.ndarray, margin: np.ndarray, title: str, unit: str = "m") -> bytes:
    """A margin against time (attainability: bridge bound minus |tracking error|)."""
    fig, ax = plt.subplots(figsize=(7, 2.8))
    t = np.asarray(t, dtype=float)
    margin = np.asarray(margin, dtype=float)
    ax.plot(t, margin, color="tab:blue", marker="." if len(t) < 200 else None, ms=3)
    ax.axhline(0.0, color=_LIMIT, lw=0.8)
    if margin.size:
        k = int(np.nanargmin(margin))
        ax.plot([t[k]], [margin[k]], "o", color=_LIMIT, ms=4,
                label=f"min {margin[k]:.3g} {unit} at t = {t[k]:.1f} s")
        ax.legend(fontsize=7)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(f"margin ({unit})")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.17, top=0.9)
    return _png(fig)


def series_figure(t: np.ndarray, series: Mapping[str, np.ndarray], title: str,
                  ylabel: str = "") -> bytes:
    """Several series against time on one axis (a generic certificate time series)."""
    fig, ax = plt.subplots(figsize=(7, 2.8))
    for name, y in series.items():
        ax.plot(t, np.asarray(y, dtype=float), label=name)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    if series:
        ax.legend(fontsize=7)
    fig.subplots_adjust(left=0.1, right=0.98, bottom=0.17, top=0.9)
    return _png(fig)


def state_figure(t: np.ndarray, states: np.ndarray, names: Sequence[str],
                 modes: Sequence[str], jumps: Sequence[tuple[float, str]] = (),
                 title: str = "", max_states: int = 6,
                 mode_order: Sequence[str] = ()) -> bytes:
    """State trajectories of an ODE automaton against time, coloured by mode."""
    states = np.asarray(states, dtype=float)
    if states.ndim == 1:
        states = states[:, None]
    k = max(1, min(states.shape[1], max_states))
    fig, axes = plt.subplots(k, 1, figsize=(9, 2.2 + 1.6 * k), sharex=True,
                             squeeze=False)
    names_seen = list(dict.fromkeys([*mode_order, *modes]))
    for i in range(k):
        ax = axes[i, 0]
        _plot_by_mode(ax, np.asarray(t, dtype=float), states[:, i], modes, names_seen,
                      label=i == 0)
        ax.set_ylabel(names[i] if i < len(names) else f"x{i}")
        ax.grid(alpha=0.3)
        _mark_jumps(ax, jumps if len(jumps) <= 12 else (), label=False)
    _dedupe_legend(axes[0, 0], fontsize=7, loc="best")
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(title or "state trajectories", fontsize=10)
    height = fig.get_figheight()
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.5 / height, top=1 - 0.4 / height,
                        hspace=0.1)
    return _png(fig)


def automaton_figure(automaton: Any, path: Any = None, title: str = "") -> bytes:
    """The automaton drawn with a taken path highlighted (figures 5.12, 5.15, 5.18)."""
    from hybridverify.automata.draw import draw

    n = len(getattr(automaton, "modes", ()))
    size = 5.5 if n <= 4 else 7.0
    fig, ax = plt.subplots(figsize=(size, size))
    draw(automaton, path=path, ax=ax)
    if title:
        ax.set_title(title, fontsize=10)
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.95)
    return _png(fig)


_VERDICT_COLORS = {"holds": "tab:green", "violated": "tab:red", "unknown": "tab:gray"}


def verdict_scatter_figure(x: np.ndarray, y: np.ndarray, verdicts: Sequence[str],
                           xlabel: str, ylabel: str, title: str = "") -> bytes:
    """Runs as points over two of their inputs, coloured by verdict (the envelope's verdict
    map of an automaton that drives no vehicle: the ODE examples, an analyst's own)."""
    fig, ax = plt.subplots(figsize=(7, 4.8))
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    values = [str(v) for v in verdicts]
    for word, color in _VERDICT_COLORS.items():
        sel = np.array([v == word for v in values], dtype=bool)
        if sel.any():
            ax.scatter(x[sel], y[sel], s=28 if word != "violated" else 46, color=color,
                       marker="o" if word != "violated" else "X", edgecolors="none",
                       label=f"{word} ({int(sel.sum())})", zorder=3 if word == "violated" else 2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title or "verdict of each run", fontsize=10)
    fig.subplots_adjust(left=0.12, right=0.98, bottom=0.12, top=0.9)
    return _png(fig)
