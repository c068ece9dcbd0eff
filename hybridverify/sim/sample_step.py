"""The compiled per-sample path of a supervised docking run (docs/simulation.md, "Speed").

At every 50 ms control sample the docking system (:mod:`hybridverify.sim.docking_system`)
needs the ROV-frame view of the state (for the maneuver and the quantities), the two vehicles'
control laws, and the plant's RK4 interval.  :class:`CompiledSample` evaluates the three as
compiled functions (:mod:`hybridverify.sim.compiled`, :mod:`hybridverify.sim.native`); the
maneuver logic stays in Python.  The functions are the same equations as the Python step
(:meth:`~hybridverify.sim.docking_system.DockingSystem.reference_hold`), on symbols;
``tests/sim/test_sample_step.py`` checks that the two agree to 1e-9 on random states.

Quantities that cost a query (the reach-tube membership, the zone classification) are
*deferred*: during a run they are computed only in the modes whose guards, resets or invariant
read them (:func:`sample_reads`), and their columns over the whole trace are computed after the
run in one vectorised pass (:func:`deferred_columns`), with the same values point by point.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.automata.expr import free_names
from hybridverify.automata.model import Automaton
from hybridverify.automata.system import INITIAL_PSEUDO_MODE
from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.control.rov_control import ROVController
from hybridverify.sim.compiled import (control_function, frames_function, gains_vector,
                                       step_frames_function)
from hybridverify.sim.native import NativeFunction
from hybridverify.sim.plant import Current, Plant
from hybridverify.vehicles.rov import ROV

#: deferred group -> the quantities it gives
DEFERRED: dict[str, tuple[str, ...]] = {
    "tube": ("inside_brs", "brs_margin"),
    "zones": ("in_avoidance_zone", "in_los_zone"),
}
DEFERRED_NAMES: tuple[str, ...] = tuple(n for names in DEFERRED.values() for n in names)


def mode_reads(automaton: Automaton, *, event_edges: bool = True) -> dict[str, frozenset[str]]:
    """Mode name -> the quantity names its samples read: the guards and resets of the edges out
    of it (``event_edges=False`` leaves out edges taken on an input event, which the executor
    evaluates with every quantity) and its invariant, robustness aliases expanded; the initial
    pseudo mode reads the initial edges.  The one rule for "computed only where read"."""
    reads: dict[str, set[str]] = {m.name: set() for m in automaton.modes}
    reads[INITIAL_PSEUDO_MODE.name] = set()
    for e in automaton.edges:
        if e.event is not None and not event_edges:
            continue
        names = reads.setdefault(e.source, set())
        names |= set(free_names(e.guard))
        for expr in e.reset.values():
            names |= set(free_names(expr))
    for e in automaton.initial_edges:
        reads[INITIAL_PSEUDO_MODE.name] |= set(free_names(e.guard))
        for expr in e.reset.values():
            reads[INITIAL_PSEUDO_MODE.name] |= set(free_names(expr))
    for m in automaton.modes:
        if m.invariant is not None:
            reads[m.name] |= set(free_names(m.invariant))
    aliases = dict(automaton.robustness_aliases or {})
    for names in reads.values():
        for a in list(names):          # an alias read by a guard reads what it names
            if a in aliases:
                names |= set(free_names(aliases[a]))
    return {mode: frozenset(names) for mode, names in reads.items()}


def property_reads(automaton: Automaton) -> frozenset[str]:
    """The quantity names the properties read (needed at every sample of every mode)."""
    aliases = dict(automaton.robustness_aliases or {})
    names: set[str] = set()
    for p in automaton.properties:
        names |= set(free_names(p.formula))
    for a in list(names):
        if a in aliases:
            names |= set(free_names(aliases[a]))
    return frozenset(names)


def sample_reads(automaton: Automaton) -> dict[str, frozenset[str]]:
    """Mode name -> the deferred groups its samples may skip (none of its guards, resets or
    invariant reads them, :func:`mode_reads` without event edges)."""
    return {mode: frozenset(g for g, qs in DEFERRED.items() if not names & set(qs))
            for mode, names in mode_reads(automaton, event_edges=False).items()}


class Frames:
    """One evaluation of :func:`~hybridverify.sim.compiled.frames_function`: ``pose``,
    ``velocity``, ``drift``, ``current_rov``, ``v_rel``, ``axis`` (views of its output vector)
    and ``body``, the smallest distance of the hull's three points to the ROV body.  A plain
    slotted class: one is made at every control sample."""

    __slots__ = ("pose", "velocity", "drift", "current_rov", "v_rel", "axis", "body")

    def __init__(self, v: np.ndarray) -> None:
        self.pose = v[0:6]
        self.velocity = v[6:9]
        self.drift = v[9:11]
        self.current_rov = v[11:14]
        self.v_rel = v[14:17]
        self.axis = v[17:20]
        self.body = float(v[20])

    @classmethod
    def from_vector(cls, v: np.ndarray) -> "Frames":
        return cls(v)


class CompiledSample:
    """Frames, control and the RK4 interval of the joint plant as compiled functions."""

    def __init__(self, autopilot: LAUVAutopilot, plant: Plant, rov: ROV,
                 dock_radius: float) -> None:
        self.autopilot = autopilot
        self.plant = plant
        self.rov_controller = ROVController(rov)
        vehicles = (plant.lauv, plant.rov, plant.substeps, autopilot.gains)
        self._vehicles = vehicles
        size = tuple(float(v) for v in rov.size)
        self._frames = _cached(("frames", size), lambda: frames_function(size))
        self._params = np.array([float(dock_radius), 0.5 * plant.lauv.length])
        self._step = _cached(("step_frames", vehicles, size),
                             lambda: step_frames_function(plant.stepper, size))
        self._control = _cached(("control", self._vehicles),
                                lambda: control_function(autopilot, self.rov_controller))
        self._rates = _cached(("rates", plant.lauv, plant.rov, RATES_CHUNK),
                              lambda: plant.rhs.map(RATES_CHUNK))
        # the per-sample calls, each giving its one output (NativeFunction.first_output)
        self._frames_at = self._frames.first_output()
        self._step_at = self._step.first_output()
        self._control_at = self._control.first_output()
        self._gains: dict[float, np.ndarray] = {}
        self._by_surge: dict[Any, np.ndarray] = {}
        self._last_key: Any = None
        self._last: Frames | None = None
        self._refs = np.zeros(6)
        self._rov = np.zeros(8)
        self._dt = np.zeros(1)

    def frames(self, x: np.ndarray, current: np.ndarray, t: float) -> Frames:
        """The ROV-frame view of x under ``current`` (the last one is kept: a sample's guards
        and its controller read the state :meth:`advance` reached)."""
        key = (x.tobytes(), current.tobytes())
        if key != self._last_key:
            self._last = Frames.from_vector(self._frames_at(x, current, self._params))
            self._last_key = key
        assert self._last is not None
        return self._last

    def control(self, x: np.ndarray, refs: References, p_d: np.ndarray, v_d: np.ndarray,
                r_d: float, e_psi: float, current: np.ndarray) -> np.ndarray:
        """The held inputs [X_prop, delta_R, delta_S, F1h..F4h, F5v] at one sample."""
        gains = self._by_surge.get(refs.surge)   # the same gains for the same surge command
        if gains is None:
            speed = self.autopilot.scheduled_speed(refs.surge)
            gains = self._gains.get(speed)
            if gains is None:
                ap = self.autopilot
                gains = gains_vector(ap.steering_at(speed).gains, ap.diving_at(speed).gains)
                self._gains[speed] = gains
            self._by_surge[refs.surge] = gains
        rudder = refs.rudder is not None
        r = self._refs
        r[0], r[1], r[2] = float(refs.psi), float(refs.depth), float(refs.surge)
        r[3] = float(refs.rudder) if rudder else 0.0
        r[4] = float(refs.psi_rate)
        r[5] = 1.0 if rudder else 0.0
        q = self._rov
        q[0:3] = p_d
        q[3:6] = v_d
        q[6], q[7] = float(r_d), float(e_psi)
        return self._control_at(x, r, gains, q, current)

    def rates(self, x: np.ndarray, u: np.ndarray, c: np.ndarray) -> np.ndarray:
        """d/dt x of the joint plant at many points, (m, 24) from (m, 24), (m, 8), (m, 3):
        :func:`hybridverify.sim.docking_rates.plant_rates`, compiled, ``RATES_CHUNK`` points
        a call (the last chunk padded with copies of the last point)."""
        m = len(x)
        out = np.empty((m, x.shape[1] if x.ndim == 2 else 24))
        for k in range(0, m, RATES_CHUNK):
            part = slice(k, min(k + RATES_CHUNK, m))
            args = []
            for a in (x, u, c):
                block = np.asarray(a[part], dtype=float)
                if len(block) < RATES_CHUNK:
                    block = np.vstack([block, np.repeat(block[-1:], RATES_CHUNK - len(block),
                                                        axis=0)])
                args.append(block.ravel())     # (chunk, n) rows = CasADi's column-major (n, chunk)
            out[part] = self._rates(*args)[0].reshape(RATES_CHUNK, -1)[:part.stop - k]
        return out

    def advance(self, x: np.ndarray, inputs: np.ndarray, current: Current, t: float,
                dt: float) -> np.ndarray:
        """As :meth:`hybridverify.sim.plant.Plant.advance`, compiled."""
        self._dt[0] = dt
        c1 = current(t + dt)
        v = self._step_at(x, inputs, current(t), c1, self._dt, self._params)
        out = v[:24]
        # a finite sum has no inf or NaN term (they propagate); else look element by element
        if not math.isfinite(out.sum()) and not np.isfinite(out).all():
            raise FloatingPointError(
                f"the simulation diverged (non-finite state) between t = {t:.3f} and "
                f"t = {t + dt:.3f} s")
        self._last_key = (out.tobytes(), np.asarray(c1, dtype=float).tobytes())
        self._last = Frames.from_vector(v[24:])
        return out


#: points per call of the compiled plant rates (CompiledSample.rates)
RATES_CHUNK = 64

# compiled functions are built once per process for the nominal vehicles (the default
# DockingSystem; a perturbed one takes the Python path, see DockingSystem.__init__)
_FUNCTIONS: dict[tuple, NativeFunction] = {}


def _cached(key: tuple, make) -> NativeFunction:
    if key not in _FUNCTIONS:
        _FUNCTIONS[key] = NativeFunction.keyed(key, make)
    return _FUNCTIONS[key]


def _zone_columns(px: np.ndarray, py: np.ndarray, goal: np.ndarray, radius: float
                  ) -> tuple[np.ndarray, np.ndarray]:
    """(in_avoidance_zone, in_los_zone) of :func:`~hybridverify.control.roundabout.zone_flags`
    ("exact" method, obstacle at the origin) for many positions."""
    safety = np.hypot(px, py) < radius
    abx, aby = goal[0] - px, goal[1] - py
    n2 = abx * abx + aby * aby
    with np.errstate(divide="ignore", invalid="ignore"):
        tt = np.where(n2 < 1e-18, 0.0,
                      np.minimum(1.0, np.maximum(0.0, ((0.0 - px) * abx + (0.0 - py) * aby) / n2)))
    cx, cy = px + tt * abx, py + tt * aby
    blocked = ~(np.hypot(cx - 0.0, cy - 0.0) >= radius)
    return ~safety & blocked, ~safety & ~blocked


def deferred_columns(q: Mapping[str, np.ndarray], tube: Any, reach: float, goal: np.ndarray,
                     safety_radius: float) -> dict[str, np.ndarray]:
    """The deferred quantities' columns from a trace's ``x_rel``, ``y_rel``, ``psi_rel``, ``r``
    and ``dist_rov`` columns (the same values as the point-by-point query)."""
    px, py = np.asarray(q["x_rel"], float), np.asarray(q["y_rel"], float)
    n = px.shape[0]
    avoid, los = _zone_columns(px, py, np.asarray(goal, float), safety_radius)
    inside = np.zeros(n, dtype=bool)
    if tube is None:
        margin = np.full(n, -1.0)
    else:
        dist = np.asarray(q["dist_rov"], float)
        margin = reach - dist
        near = np.flatnonzero(dist <= reach)
        if near.size:
            states = np.column_stack([px[near], py[near], np.asarray(q["psi_rel"], float)[near],
                                      np.asarray(q["r"], float)[near]])
            ins, mar = tube.inside_many(states)
            inside[near] = np.asarray(ins, dtype=bool)
            margin[near] = np.asarray(mar, dtype=float)
    return {"inside_brs": inside, "brs_margin": margin, "in_avoidance_zone": avoid,
            "in_los_zone": los}


__all__ = ["CompiledSample", "DEFERRED", "DEFERRED_NAMES", "Frames", "deferred_columns", "mode_reads",
           "property_reads", "sample_reads"]
