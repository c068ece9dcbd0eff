"""Run a hybrid automaton H = (Q, R^n, Sigma, E, Phi) (2.23) against a continuous system.

Semantics (thesis section 2.2, made precise for simulation):

- The executor owns the discrete state: the mode q, the discrete variables, the timers (rate 1
  everywhere), ``t`` (global time), ``t_mode`` (time in the current mode) and, for every input
  event E of Sigma, the latched quantity ``E_received`` (false before E's first occurrence,
  true from its instant on).  The :class:`~hybridverify.automata.system.ContinuousSystem` owns
  x and the flows.
- Control runs on a fixed global grid k * sample_time (zero-order hold).  After a jump the new
  mode's controller samples at once (``enter_mode`` then ``hold``) and then again at the next
  grid point.
- Guards are evaluated at every sample.  When a guard is false at the start of a sample and
  true at its end, the crossing is located by bisection on ``advance(..., dt=tau)`` down to
  ``tol`` (default 1e-9 s, i.e. 26 halvings of a 50 ms sample: errors of the order of ``tol``
  accumulate over successive jumps, so this is kept well below the 1e-5 s the bouncing ball
  is tested to).  The jump happens at the first bracketed instant where the guard holds, so
  jump times do not depend on the sample rate.  A guard that becomes true and false again
  inside one sample is not seen.
- An edge with an ``event`` is enabled only at an occurrence of that event, and only if its
  guard holds then; the event is consumed by the first edge that takes it at that instant, and
  is recorded as ignored otherwise.  Events split the sample (the held control continues).
- Among enabled edges the highest priority fires, ties going to the edge declared first.
  Resets are evaluated in the state before the jump and applied together.  After a jump the
  guards of the new mode are checked at the same instant (a cascade of instantaneous jumps).
- More than ``max_jumps`` (default 100) jumps within ``zeno_window`` seconds (default: one
  sample period; a single instant is the special case) raise :class:`ZenoError`, which carries
  the repeating cycle of edges and the partial trace: never a hang.  This catches both jumps
  back and forth at one instant and Zeno accumulation (a bouncing ball without a rest guard).
- An invariant that is false at a trace point while no edge is enabled is recorded as an
  :class:`~hybridverify.automata.trace.InvariantViolation` (once per excursion), not raised.
- The run ends when a terminal mode is entered (a *complete* trace) or at ``t_final``.
- A system with a ``between_samples(trace)`` method states what its quantities do between the
  trace points (a :class:`~hybridverify.automata.trace.BetweenSamples`, put on
  ``Trace.between``; docs/automata-format.md, "Between samples").
"""

from __future__ import annotations

import gc
from collections import deque
from operator import itemgetter
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from hybridverify.automata.executor_env import Deferred, Env
from hybridverify.automata.expr import EvaluationError, Node, compile_scalar, parse
from hybridverify.automata.model import Automaton, Case, Edge, Mode
from hybridverify.automata.system import INITIAL_PSEUDO_MODE, ContinuousSystem
from hybridverify.automata.trace import EventRecord, InvariantViolation, Jump, LazyColumns, Trace
from hybridverify.errors import InputError

__all__ = ["Executor", "ZenoError", "execute"]

_EPS = 1e-12
_NO_HOLD = object()


class ZenoError(RuntimeError):
    """Too many discrete jumps in too short a time (an instant, or an accumulating sequence).

    ``cycle`` is the repeating sequence of edge names, ``modes`` the modes it runs through,
    ``time`` where it happened and ``trace`` the run up to there.
    """

    def __init__(self, message: str, *, time: float, cycle: tuple[str, ...],
                 modes: tuple[str, ...], trace: Trace) -> None:
        super().__init__(message)
        self.time = time
        self.cycle = cycle
        self.modes = modes
        self.trace = trace


class _CompiledEdge:
    __slots__ = ("edge", "guard", "resets", "order")

    def __init__(self, edge: Edge, order: int) -> None:
        self.edge = edge
        self.guard = compile_scalar(edge.guard)
        self.resets = [(name, compile_scalar(expr)) for name, expr in edge.reset.items()]
        self.order = order


def _sorted(edges: list[_CompiledEdge]) -> list[_CompiledEdge]:
    return sorted(edges, key=lambda c: (-c.edge.priority, c.order))


class Executor:
    """Compiles an automaton once; :meth:`run` simulates one case against ``system``."""

    def __init__(self, automaton: Automaton, system: ContinuousSystem, *, max_jumps: int = 100,
                 zeno_window: float | None = None, tol: float = 1e-9) -> None:
        if max_jumps < 1:
            raise ValueError("max_jumps must be at least 1")
        if not tol > 0:
            raise ValueError("tol must be positive")
        self.automaton = automaton
        self.system = system
        self.max_jumps = int(max_jumps)
        self.zeno_window = zeno_window
        self.tol = float(tol)
        self.modes = {m.name: m for m in automaton.modes}
        self.mode_index = {m.name: i for i, m in enumerate(automaton.modes)}
        self.kinds = {v.name: v.kind for v in automaton.variables}
        out: dict[str, list[_CompiledEdge]] = {m: [] for m in self.modes}
        for i, e in enumerate(automaton.edges):
            if e.source not in out:
                raise InputError(f"edge `{e.name}` leaves unknown mode `{e.source}`",
                                 file=automaton.source)
            out[e.source].append(_CompiledEdge(e, i))
        self.out = {m: _sorted(v) for m, v in out.items()}
        self.normal = {m: [c for c in v if c.edge.event is None] for m, v in self.out.items()}
        self.initial = _sorted([_CompiledEdge(e, i) for i, e in enumerate(automaton.initial_edges)])
        self.invariants: dict[str, Callable[[Mapping[str, Any]], Any] | None] = {
            m.name: (compile_scalar(m.invariant) if m.invariant is not None else None)
            for m in automaton.modes}
        aliases: dict[str, Node] = {}
        for name, text in dict(getattr(system, "robustness_aliases", None) or {}).items():
            aliases[name] = text if isinstance(text, Node) else parse(
                text, location=f"robustness alias `{name}` of the system")
        aliases.update(automaton.robustness_aliases)
        self.robustness_aliases = aliases

    def run(self, case: Case | None = None, *, t_final: float | None = None) -> Trace:
        """Simulate ``case`` (default: the declared initial values, no events) to the end.

        The cyclic garbage collector is paused during the run: a run allocates a record per
        point that it keeps, so the collector's passes over them find nothing and cost some
        5 % of a supervised run; the collector runs again after it."""
        paused = gc.isenabled()
        gc.disable()
        try:
            return _Run(self, case if case is not None else Case(name="default"), t_final).go()
        finally:
            if paused:
                gc.enable()


def execute(automaton: Automaton, system: ContinuousSystem, case: Case | None = None, *,
            t_final: float | None = None, max_jumps: int = 100,
            zeno_window: float | None = None, tol: float = 1e-9) -> Trace:
    """One run: ``Executor(automaton, system, ...).run(case, t_final=t_final)``."""
    return Executor(automaton, system, max_jumps=max_jumps, zeno_window=zeno_window,
                    tol=tol).run(case, t_final=t_final)


def _column(vals) -> np.ndarray:
    """A trace column: bool when every value is a bool, else float (None as NaN)."""
    arr = np.array(vals)
    if arr.ndim == 1 and arr.dtype == bool:
        return arr
    if arr.ndim == 1 and arr.dtype.kind in "fiu":
        return arr.astype(float)
    if all(isinstance(v, (bool, np.bool_)) for v in vals):
        return np.array(vals, dtype=bool)
    return np.array([np.nan if v is None else float(v) for v in vals])


def _lazy_columns(entries: list[dict[str, Deferred] | None], names: tuple[str, ...]
                  ) -> dict[str, np.ndarray]:
    """The trace columns of deferred quantities: each point's entry computed (None where the
    system gave none), as :func:`_column` makes any column."""
    out = {}
    for name in names:
        vals = []
        for d in entries:
            entry = d.get(name) if d else None
            vals.append(None if entry is None else entry())
        out[name] = _column(vals)
    return out


def _lazy_point(entries: list[dict[str, Deferred] | None], names: tuple[str, ...],
                index: int) -> dict[str, Any]:
    """The values of :func:`_lazy_columns` at one index, without the other points."""
    d = entries[index]
    out = {}
    for name in names:
        entry = d.get(name) if d else None
        out[name] = _column([None if entry is None else entry()])[0]
    return out


class _Run:
    """The mutable state of one run."""

    def __init__(self, ex: Executor, case: Case, t_final: float | None) -> None:
        a = ex.automaton
        self.ex, self.a, self.sys, self.case = ex, a, ex.system, case
        horizon = t_final if t_final is not None else (
            case.t_final if case.t_final is not None else a.t_final)
        if horizon is None or not np.isfinite(horizon) or horizon < 0:
            raise InputError(f"no valid t_final for case `{case.name}` (got {horizon!r})",
                             file=a.source, location=f"case {case.name}",
                             hint="give t_final to the run, the case or [automaton]")
        self.horizon = float(horizon)
        self.ts = float(self.sys.sample_time)
        if not self.ts > 0:
            raise ValueError(f"sample_time must be positive, got {self.ts}")
        self.window = float(ex.zeno_window) if ex.zeno_window is not None else self.ts
        for name in case.initial:
            if name not in ex.kinds:
                raise InputError(f"case `{case.name}` sets unknown variable `{name}`",
                                 file=a.source, location=f"case {case.name}")
        self.disc = {v.name: float(case.initial.get(v.name, v.initial))
                     for v in a.variables if v.kind == "discrete"}
        self.timer_off = {v.name: float(case.initial.get(v.name, v.initial))
                          for v in a.variables if v.kind == "timer"}
        self.latch_of = {e: a.latch_name(e) for e in a.events}
        self.latches = {name: False for name in self.latch_of.values()}
        for name, time in case.events:
            if name not in self.latch_of:
                raise InputError(f"case `{case.name}` has unknown event `{name}`",
                                 file=a.source, location=f"case {case.name}",
                                 hint=f"declared events: {', '.join(a.events) or 'none'}")
        self.pending_events = sorted((float(t), i, n) for i, (n, t) in enumerate(case.events)
                                     if t <= self.horizon + _EPS)
        self.constants = dict(a.constants)
        self.t = 0.0
        self.t_entry = 0.0
        self.x = np.asarray(self.sys.initial_state(case), dtype=float)
        self.mode: Mode = INITIAL_PSEUDO_MODE
        self.held: Any = _NO_HOLD
        self.k_next = 1
        self.terminated = False
        self.in_violation = False
        self.recent_t: deque[float] = deque(maxlen=ex.max_jumps + 1)
        self.recent_e: deque[str] = deque(maxlen=2 * ex.max_jumps + 2)
        self.rec_t: list[float] = []
        self.rec_x: list[np.ndarray] = []
        self.rec_m: list[int] = []
        self.rec_q: list[dict[str, Any]] = []
        self.jumps: list[Jump] = []
        self.events: list[EventRecord] = []
        self.violations: list[InvariantViolation] = []
        self.last_env: dict[str, Any] = {}
        # a system may defer costly quantities that the mode does not read, and give their
        # columns after the run (DockingSystem.sample_quantities / deferred_columns)
        self.sample_quantities = getattr(self.sys, "sample_quantities", self.sys.quantities)
        self.pending_now = False
        # quantities a system may give as deferred entries, computed only where a guard reads
        # them (automata/executor_env.py); always trace columns, after the system's last key
        self.lazy_names: tuple[str, ...] = tuple(getattr(self.sys, "lazy_quantities", ()))
        self.lazy_after: str | None = None

    # ------------------------------------------------------------------ environment & records
    def env_at(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, Any]:
        env = Env(self.constants)
        # at an input event the event edges' guards read the state too: all quantities
        quantities = self.sys.quantities if self.pending_now else self.sample_quantities
        q = quantities(mode, t, x)
        env.update(q)
        deferred = getattr(q, "deferred", None)
        if self.lazy_names:
            if self.lazy_after is None:
                self.lazy_after = next((k for k in reversed(q) if k not in self.lazy_names),
                                       None)
            for name in self.lazy_names:   # computed ones (an event's) become entries too
                if name in env:
                    value = dict.pop(env, name)
                    if value is not None:
                        deferred = dict(deferred or {})
                        deferred[name] = Deferred.known(value)
        env.deferred = deferred
        env.update(self.disc)
        for name, off in self.timer_off.items():
            env[name] = off + t
        env["t"] = t
        env["t_mode"] = t - self.t_entry
        env.update(self.latches)
        return env

    def record(self, t: float, x: np.ndarray, env: dict[str, Any]) -> int:
        self.rec_t.append(t)
        self.rec_x.append(np.array(x, dtype=float, copy=True))
        self.rec_m.append(self.ex.mode_index.get(self.mode.name, -1))
        self.rec_q.append(env)
        self.last_env = env
        return len(self.rec_t) - 1

    def notify_discrete(self) -> None:
        setter = getattr(self.sys, "set_discrete", None)
        if setter is not None:
            timers = {name: off + self.t for name, off in self.timer_off.items()}
            timers["t_mode"] = self.t - self.t_entry
            setter(dict(self.disc), timers, self.t)

    # ---------------------------------------------------------------------------- discrete
    def first_enabled(self, candidates: list[_CompiledEdge], env: Mapping[str, Any],
                      pending: list[str]) -> _CompiledEdge | None:
        for c in candidates:
            ev = c.edge.event
            if ev is not None and ev not in pending:
                continue
            if self.guard(c, env):
                return c
        return None

    def any_normal_enabled(self, env: Mapping[str, Any]) -> bool:
        return any(self.guard(c, env) for c in self.ex.normal[self.mode.name])

    def guard(self, c: _CompiledEdge, env: Mapping[str, Any]) -> bool:
        try:
            return bool(c.guard(env))
        except EvaluationError as exc:
            t = env.get("t", 0.0)
            raise EvaluationError(f"guard of edge `{c.edge.name}` at t = {t:.9g} s in mode "
                                  f"`{self.mode.name}`: {exc}") from None

    def jump(self, c: _CompiledEdge, env: Mapping[str, Any]) -> None:
        t = self.t
        values = [(name, float(fn(env))) for name, fn in c.resets]
        x_before = self.x
        x = self.x
        for name, value in values:
            kind = self.ex.kinds.get(name)
            if kind == "continuous":
                x = np.asarray(self.sys.assign(x, name, value), dtype=float)
            elif kind == "discrete":
                self.disc[name] = value
            elif kind == "timer":
                self.timer_off[name] = value - t
            else:
                raise InputError(f"edge `{c.edge.name}` resets unknown variable `{name}`",
                                 file=self.a.source)
        self.x = x
        source = None if c.edge.source is None else self.mode.name
        self.mode = self.ex.modes[c.edge.target]
        self.t_entry = t
        self.held = _NO_HOLD
        self.in_violation = False
        self.notify_discrete()
        self.sys.enter_mode(self.mode, t, self.x)
        index = self.record(t, self.x, self.env_at(self.mode, t, self.x))
        self.jumps.append(Jump(t, c.edge, source, self.mode.name, np.array(x_before, copy=True),
                               np.array(self.x, copy=True), index))
        if self.mode.terminal:
            self.terminated = True
        if source is not None:
            self.zeno_check(c.edge.name)

    def zeno_check(self, edge_name: str) -> None:
        self.recent_t.append(self.t)
        self.recent_e.append(edge_name)
        n = self.ex.max_jumps
        if len(self.recent_t) == n + 1 and self.recent_t[-1] - self.recent_t[0] <= self.window:
            seq = list(self.recent_e)
            cycle = tuple(seq[-min(len(seq), 4):])
            for p in range(1, len(seq) // 2 + 1):
                if seq[-p:] == seq[-2 * p:-p]:
                    cycle = tuple(seq[-p:])
                    break
            modes = tuple(self.a.edge(e).source or "<initial>" for e in cycle)
            span = self.recent_t[-1] - self.recent_t[0]
            where = "at one instant" if span <= _EPS else f"within {span:.3g} s"
            trace = self.build("zeno")
            raise ZenoError(f"Zeno behaviour: {n + 1} jumps {where} at t = {self.t:.9g} s, "
                            f"cycling through {' -> '.join(cycle)}", time=self.t, cycle=cycle,
                            modes=modes, trace=trace)

    def instant(self, pending: list[str]) -> dict[str, str]:
        """Take every jump enabled at the current instant; returns event -> accepting edge."""
        accepted: dict[str, str] = {}
        env = self.env_at(self.mode, self.t, self.x)
        while not self.terminated:
            c = self.first_enabled(self.ex.out[self.mode.name], env, pending)
            if c is None:
                break
            if c.edge.event is not None:
                pending.remove(c.edge.event)
                accepted.setdefault(c.edge.event, c.edge.name)
            self.jump(c, env)
            env = self.last_env
        return accepted

    def check_invariant(self) -> None:
        inv = self.ex.invariants.get(self.mode.name)
        if inv is None or self.terminated:
            return
        if inv(self.last_env):
            self.in_violation = False
        elif not self.in_violation:
            self.in_violation = True
            index = len(self.rec_t) - 1
            self.violations.append(InvariantViolation(self.t, self.mode.name,
                                                      self.mode.invariant.to_text(),
                                                      np.array(self.x, copy=True), index))

    def fire_events(self, due: list[tuple[float, int, str]]) -> None:
        for _, _, name in due:
            self.latches[self.latch_of[name]] = True
        self.pending_now = True
        try:
            index = self.record(self.t, self.x, self.env_at(self.mode, self.t, self.x))
            names = [n for _, _, n in due]
            accepted = self.instant(list(names))
        finally:
            self.pending_now = False
        for name in names:
            edge = accepted.pop(name, None)
            self.events.append(EventRecord(name, self.t, edge, index))

    def due_events(self, t: float) -> list[tuple[float, int, str]]:
        due = []
        while self.pending_events and self.pending_events[0][0] <= t + _EPS:
            due.append(self.pending_events.pop(0))
        return due

    # ----------------------------------------------------------------------------- the run
    def start(self) -> None:
        a, ex = self.a, self.ex
        if a.initial_mode is not None:
            self.mode = ex.modes[a.initial_mode]
            self.notify_discrete()
            self.sys.enter_mode(self.mode, 0.0, self.x)
            self.record(0.0, self.x, self.env_at(self.mode, 0.0, self.x))
            if self.mode.terminal:
                self.terminated = True
        else:
            env = self.env_at(INITIAL_PSEUDO_MODE, 0.0, self.x)
            c = self.first_enabled(ex.initial, env, [])
            if c is None:
                raise InputError(f"no initial edge is enabled for case `{self.case.name}`",
                                 file=a.source, location=f"case {self.case.name}",
                                 hint="the [[initial]] guards must cover every initial state")
            self.jump(c, env)
        due = self.due_events(0.0)
        if due and not self.terminated:
            self.fire_events(due)
        elif not self.terminated:
            self.instant([])
        self.check_invariant()

    def bisect(self, t0: float, x0: np.ndarray, h: float, x1: np.ndarray,
               env1: dict[str, Any]) -> tuple[float, np.ndarray, dict[str, Any]]:
        lo, hi = 0.0, h
        x_hi, env_hi = x1, env1
        tol = self.ex.tol
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi:
                break
            xm = np.asarray(self.sys.advance(self.mode, self.held, t0, x0, mid), dtype=float)
            em = self.env_at(self.mode, t0 + mid, xm)
            if self.any_normal_enabled(em):
                hi, x_hi, env_hi = mid, xm, em
            else:
                lo = mid
        return hi, x_hi, env_hi

    def go(self) -> Trace:
        self.start()
        ts = self.ts
        while not self.terminated:
            t = self.t
            if t >= self.horizon - _EPS:
                break
            t_grid = self.k_next * ts
            while t_grid <= t + _EPS:
                self.k_next += 1
                t_grid = self.k_next * ts
            t1 = min(t_grid, self.horizon)
            if self.pending_events:
                t1 = min(t1, self.pending_events[0][0])
            if self.held is _NO_HOLD:
                self.held = self.sys.hold(self.mode, t, self.x)
            h = t1 - t
            x0 = self.x
            if h > _EPS:
                x1 = np.asarray(self.sys.advance(self.mode, self.held, t, x0, h), dtype=float)
            else:
                x1 = x0
            env1 = self.env_at(self.mode, t1, x1)
            if self.any_normal_enabled(env1):
                tau, xc, envc = self.bisect(t, x0, h, x1, env1)
                self.t = t + tau if tau < h else t1
                self.x = xc
                self.record(self.t, xc, envc)
                if abs(self.t - t_grid) <= _EPS:
                    self.k_next += 1
                self.instant([])
                self.check_invariant()
                continue
            self.t, self.x = t1, x1
            if abs(t1 - t_grid) <= _EPS:
                self.k_next += 1
                self.held = _NO_HOLD
            due = self.due_events(t1)
            if due:
                self.fire_events(due)
            else:
                self.record(t1, x1, env1)
            self.check_invariant()
        return self.build("terminal" if self.terminated else "t_final")

    def build(self, end_reason: str) -> Trace:
        rows = self.rec_q
        # the usual case: every point has the names of the first (same count, and each row
        # gives every name below, or the general path is taken)
        uniform = bool(rows) and all(len(e) == len(rows[0]) for e in rows)
        keys: dict[str, None] = dict.fromkeys(rows[0]) if uniform else {}
        if not uniform:
            for env in rows:
                keys.update(dict.fromkeys(env))
        if self.lazy_names and self.rec_q:
            names = list(keys)
            at = names.index(self.lazy_after) + 1 if self.lazy_after in keys else len(names)
            names[at:at] = [n for n in self.lazy_names if n not in keys]
            keys = dict.fromkeys(names)
        for c in self.constants:
            keys.pop(c, None)
        quantities: dict[str, np.ndarray] = {}
        fill = getattr(self.sys, "deferred_columns", None)
        deferred = tuple(getattr(self.sys, "deferred_names", ())) if fill is not None else ()
        lazy = tuple(n for n in self.lazy_names if n in keys and n not in deferred)
        wanted = [k for k in keys if k not in deferred and k not in lazy]
        columns = None
        if uniform and len(wanted) > 1:   # transpose at once, the names that become columns
            get = itemgetter(*wanted)
            try:
                columns = dict(zip(wanted, zip(*[get(e) for e in rows])))
            except KeyError:              # a point without one of them: the general path
                columns = None
        for k in keys:
            if k in deferred:
                continue
            if k in lazy:
                quantities[k] = None       # a place holder: LazyColumns.defer keeps the order
                continue
            vals = columns[k] if columns is not None else [env.get(k) for env in rows]
            quantities[k] = _column(vals)
        if (fill is not None or lazy) and rows:
            quantities = LazyColumns(quantities)
            if lazy:
                entries = [getattr(env, "deferred", None) for env in rows]
                quantities.defer(lazy, lambda: _lazy_columns(entries, lazy),
                                 at=lambda i: _lazy_point(entries, lazy, i))
            if fill is not None:
                quantities.defer(deferred, lambda q=quantities: fill(q))
        n = len(self.x)
        states = np.vstack(self.rec_x) if self.rec_x else np.zeros((0, n))
        names = getattr(self.sys, "state_names", None)
        trace = Trace(
            automaton=self.a.name, case=self.case.name, times=np.array(self.rec_t, dtype=float),
            states=states, mode_index=np.array(self.rec_m, dtype=int),
            mode_names=self.a.mode_names, quantities=quantities, jumps=list(self.jumps),
            events=list(self.events), invariant_violations=list(self.violations),
            end_reason=end_reason, t_final=self.horizon,  # type: ignore[arg-type]
            state_names=tuple(names) if names is not None else None,
            constants=dict(self.constants), robustness_aliases=dict(self.ex.robustness_aliases))
        # optional: the system states what is known between the samples (Trace.between)
        between = getattr(self.sys, "between_samples", None)
        if between is not None:
            trace.between = between(trace)
        return trace
