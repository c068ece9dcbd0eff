"""The record of one hybrid run: sampled signals, the mode timeline, jumps and events.

A trace point is recorded at every control sample, at every input event, and twice at every
jump (just before it, in the source mode, and just after it, in the target mode, at the same
time), so the signals are piecewise and properties see both sides of a jump.
"""

from __future__ import annotations

from collections import ChainMap
from collections.abc import Callable, Iterator, Mapping, MutableMapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from hybridverify.automata.expr import Node
from hybridverify.automata.model import Edge

__all__ = ["Jump", "EventRecord", "InvariantViolation", "ModeInterval", "Trace", "EndReason",
           "BetweenSamples", "LazyColumns"]

EndReason = Literal["terminal", "t_final", "zeno"]


class LazyColumns(MutableMapping):
    """Name -> column, where some columns are computed only when first read.

    A system may give costly columns (the reach-tube query over a whole trace) as a producer
    that returns several columns at once (:meth:`defer`); every name is listed from the start,
    and reading one of them runs its producer once.  Pickling computes every column first.
    """

    def __init__(self, columns: Mapping[str, Any] | None = None) -> None:
        self._data: dict[str, Any] = dict(columns or {})
        self._pending: dict[str, Callable[[], Mapping[str, Any]]] = {}
        self._at: dict[str, Callable[[int], Mapping[str, Any]]] = {}

    def defer(self, names: tuple[str, ...], produce: Callable[[], Mapping[str, Any]],
              at: Callable[[int], Mapping[str, Any]] | None = None) -> None:
        """``names`` are given by ``produce()`` (called once, on the first read of any);
        ``at(index)``, when given, gives their values at one index, the same as the columns'
        (so that :meth:`point` need not compute the whole columns)."""
        for name in names:
            self._data.setdefault(name, None)
            self._pending[name] = produce
            if at is not None:
                self._at[name] = at

    def point(self, index: int) -> dict[str, Any]:
        """Every column's value at ``index``, in column order; a pending column with a
        per-index form (``defer(..., at=...)``) is not computed whole."""
        out: dict[str, Any] = {}
        once: dict[int, Mapping[str, Any]] = {}
        for name in self._data:
            at = self._at.get(name) if name in self._pending else None
            if at is None:
                out[name] = self[name][index]
                continue
            if id(at) not in once:
                once[id(at)] = at(index)
            out[name] = once[id(at)][name]
        return out

    def __getitem__(self, name: str) -> Any:
        produce = self._pending.get(name)
        if produce is not None:
            values = produce()
            for key, fn in list(self._pending.items()):
                if fn is produce:
                    del self._pending[key]
                    self._data[key] = values[key]
        return self._data[name]

    def __setitem__(self, name: str, value: Any) -> None:
        self._pending.pop(name, None)
        self._data[name] = value

    def __delitem__(self, name: str) -> None:
        self._pending.pop(name, None)
        del self._data[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __contains__(self, name: object) -> bool:
        return name in self._data

    def __reduce__(self):
        return (LazyColumns, ({k: self[k] for k in self._data},))

    def __repr__(self) -> str:
        return f"LazyColumns({list(self._data)})"


@dataclass(frozen=True)
class Jump:
    """One discrete transition: taken edge, time and the state on both sides."""

    time: float
    edge: Edge
    source: str | None  # None for the initial edge
    target: str
    state_before: np.ndarray
    state_after: np.ndarray
    index: int  # trace point just after the jump

    @property
    def edge_name(self) -> str:
        return self.edge.name


@dataclass(frozen=True)
class EventRecord:
    """An input event of the case and what became of it (``accepted_by`` None: ignored)."""

    name: str
    time: float
    accepted_by: str | None
    index: int  # trace point at the event time, before any jump it causes


@dataclass(frozen=True)
class InvariantViolation:
    """The state left a mode's invariant with no enabled edge (recorded, not raised)."""

    time: float
    mode: str
    invariant: str
    state: np.ndarray
    index: int


@dataclass(frozen=True)
class ModeInterval:
    mode: str
    start: float
    end: float


@dataclass(frozen=True)
class BetweenSamples:
    """What a system states about its quantities between two trace points
    (docs/automata-format.md, "Between samples").

    ``derivatives[q]``: dq/dt at every trace point (exact, from the state);
    ``curvature[q]``: an (n-1, 2) array, row k = [lo, hi] with lo <= d2q/dt2 <= hi on
    [times[k], times[k+1]]; ``rates[q]``: first-order bounds |dq/dt| <= rates[q][k] there;
    ``steady``: quantities constant between two points of one mode (mode flags, settings);
    ``assumes``: one sentence, what the bounds rest on (for the verdict's note).
    """

    derivatives: Mapping[str, np.ndarray] = field(default_factory=dict)
    curvature: Mapping[str, np.ndarray] = field(default_factory=dict)
    rates: Mapping[str, np.ndarray] = field(default_factory=dict)
    steady: frozenset[str] = frozenset()
    assumes: str = ""


@dataclass
class Trace:
    """Signals sampled at ``times`` (non-decreasing; equal times at jumps).

    ``quantities`` maps each name (system quantities, continuous and discrete variables,
    timers, ``t``, ``t_mode``, ``<event>_received``) to an array over the trace points.
    ``end_reason`` is ``terminal`` (a terminal mode was reached: the run is complete),
    ``t_final`` (cut at the horizon) or ``zeno`` (stopped by the Zeno guard).
    ``rate_bounds`` maps a quantity name to bounds on its rate, one per sample interval
    (entry k >= |d/dt name| on [times[k], times[k+1]]), when the system states them: the
    property evaluator then judges the trace between its samples too
    (:mod:`hybridverify.automata.between_samples`).  ``between``, when the system states it,
    adds second-order bounds (slopes and curvature bounds) and the assumptions they rest on.
    """

    automaton: str
    case: str | None
    times: np.ndarray
    states: np.ndarray
    mode_index: np.ndarray
    mode_names: tuple[str, ...]
    quantities: dict[str, np.ndarray]
    jumps: list[Jump]
    events: list[EventRecord]
    invariant_violations: list[InvariantViolation]
    end_reason: EndReason
    t_final: float
    state_names: tuple[str, ...] | None = None
    constants: Mapping[str, float] = field(default_factory=dict)
    robustness_aliases: Mapping[str, Node] = field(default_factory=dict)
    rate_bounds: Mapping[str, np.ndarray] = field(default_factory=dict)
    between: BetweenSamples | None = None

    def __len__(self) -> int:
        return int(self.times.shape[0])

    @property
    def complete(self) -> bool:
        """True when the run ended in a terminal mode (its behaviour is fully observed)."""
        return self.end_reason == "terminal"

    @property
    def t_end(self) -> float:
        return float(self.times[-1])

    @property
    def modes(self) -> tuple[str, ...]:
        """The mode of every trace point."""
        return tuple(self.mode_names[i] for i in self.mode_index)

    @property
    def final_mode(self) -> str:
        return self.mode_names[int(self.mode_index[-1])]

    def mode_sequence(self) -> list[str]:
        """The modes visited, in order (a mode re-entered appears again)."""
        seq: list[str] = []
        for i in self.mode_index:
            name = self.mode_names[int(i)]
            if not seq or seq[-1] != name:
                seq.append(name)
        return seq

    def timeline(self) -> list[ModeInterval]:
        """Each mode visit with its entry and exit time."""
        out: list[ModeInterval] = []
        start = 0
        for k in range(1, len(self) + 1):
            if k == len(self) or self.mode_index[k] != self.mode_index[start]:
                out.append(ModeInterval(self.mode_names[int(self.mode_index[start])],
                                        float(self.times[start]), float(self.times[k - 1])))
                start = k
        return out

    def jump_times(self, edge: str | None = None) -> np.ndarray:
        """Times of all jumps (initial edge excluded), or of those through ``edge``."""
        return np.array([j.time for j in self.jumps if j.source is not None
                         and (edge is None or j.edge.name == edge)])

    def point(self, index: int) -> dict[str, Any]:
        """Everything recorded at one trace point."""
        q = self.quantities
        at = q.point(index) if isinstance(q, LazyColumns) else {k: v[index] for k, v in q.items()}
        values = {k: _py(v) for k, v in at.items()}
        mode = self.mode_names[int(self.mode_index[index])]
        return {"time": float(self.times[index]), "mode": mode,
                "state": self.states[index].copy(), "quantities": values}

    def env(self) -> Mapping[str, Any]:
        """Name -> array (constants as scalars): what property predicates are evaluated on.

        A quantity of the same name as a constant wins; a column computed on demand
        (:class:`LazyColumns`) is computed only if a predicate reads it.
        """
        return ChainMap(self.quantities, dict(self.constants))


def _py(v: Any) -> Any:
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    try:
        return float(v)
    except (TypeError, ValueError):
        return v
