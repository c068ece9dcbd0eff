"""Reach tubes for the cases of a problem: one per distinct scenario, computed once, reused.

A problem names its reach spec (``reach_spec`` in ``[automaton]``).  Each case turns it into a
concrete reach problem: the nominal current is the case's (measured) current in the ROV frame,
the adversarial box stays as the spec declares it, the ROV surge is the case's, and the
LAUV's surge through the water is the one its final approach flies: the final surge relative
to the ROV along the dock axis, crabbing into the drift, i.e.
U = sqrt((final_surge - ucx)^2 + vcy^2) for the ROV heading 0 of Table 6.1.

A run that is not one of the file's cases (an envelope run, a what-if ``simulate
--current``) has a current of its own, and a tube costs about a second: it takes the tube of a
*grid* of nominal currents instead (:func:`grid_spec_for_case`, docs/reach.md, "Tubes on a
current grid"), so a search of hundreds of runs computes a few dozen tubes, once, through the
on-disk cache (:mod:`hybridverify.reach.cache`).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

from hybridverify.automata.expr import free_names
from hybridverify.automata.model import Automaton, Case
from hybridverify.errors import InputError
from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.reach_spec import ReachSpec
from hybridverify.reach.tube import Tube
from hybridverify.sim.docking_system import Scenario
from hybridverify.tube_view import TubeView

TUBE_QUANTITIES = {"inside_brs", "brs_margin"}
#: grid cell half-width, as a fraction of the spec's adversarial bound (<= 1: the box covers it)
GRID_CELL = 1.0
#: the tubes of this process by spec digest, least recently used first (an envelope search
#: gives every run its own current, so the memory is bounded)
_MEMORY: OrderedDict[str, Tube] = OrderedDict()
MEMORY_TUBES = 8


#: needs_tube per automaton object of this process (an Automaton is frozen; the entry keeps
#: the object, so its id is not reused while the entry lives)
_NEEDS: dict[int, tuple[Automaton, bool]] = {}
MEMORY_AUTOMATA = 8


def needs_tube(automaton: Automaton) -> bool:
    """True when a guard or property reads the reach tube, or the plan uses its cone."""
    hit = _NEEDS.get(id(automaton))
    if hit is not None and hit[0] is automaton:
        return hit[1]
    need = _needs_tube(automaton)
    if len(_NEEDS) >= MEMORY_AUTOMATA:
        _NEEDS.clear()
    _NEEDS[id(automaton)] = (automaton, need)
    return need


def _needs_tube(automaton: Automaton) -> bool:
    names: set[str] = set()
    for e in (*automaton.edges, *automaton.initial_edges):
        names |= set(free_names(e.guard))
    for m in automaton.modes:
        if m.invariant is not None:
            names |= set(free_names(m.invariant))
    for p in automaton.properties:
        names |= set(free_names(p.formula))
    meta = dict(automaton.metadata or {})
    return bool(names & TUBE_QUANTITIES) or bool(meta.get("use_reach_cone", False))


def spec_for_case(automaton: Automaton, case: Case) -> ReachSpec:
    """The reach problem of one case (see the module docstring)."""
    if not automaton.reach_spec:
        raise InputError("the problem reads the reach tube but names no reach spec",
                         file=automaton.source, location="[automaton]",
                         hint='add reach_spec = "docking"')
    base = load_spec(automaton.reach_spec)
    sc = Scenario.from_case(case, automaton.source)
    psi_r = sc.rov_motion.start_heading
    ucx = math.cos(psi_r) * sc.current[0] + math.sin(psi_r) * sc.current[1]
    vcy = -math.sin(psi_r) * sc.current[0] + math.cos(psi_r) * sc.current[1]
    surge = math.hypot(sc.final_surge - ucx, vcy)
    return base.with_overrides(current_nominal=(ucx, vcy), rov_surge=sc.rov_surge, surge=surge)


@dataclass(frozen=True)
class CurrentCell:
    """The grid cell of a current: ``centre`` (ucx, vcy) and ``half_width`` (hx, hy), ROV frame,
    m/s; the cell is the box centre +- half_width, and contains the current it was made for."""

    centre: tuple[float, float]
    half_width: tuple[float, float]

    def contains(self, current: tuple[float, float]) -> bool:
        return all(abs(c - m) <= h * (1 + 1e-12) for c, m, h in
                   zip(current, self.centre, self.half_width))


def current_cell(current: tuple[float, float], half_width: tuple[float, float]) -> CurrentCell:
    """The cell of the grid {2 h k : k integer} (per axis) whose box [c0 - h, c0 + h] holds
    ``current``: c0 = 2 h round(c / 2 h), so |c - c0| <= h on each axis."""
    centre = []
    for c, h in zip(current, half_width):
        if not h > 0:
            raise ValueError(f"a grid cell needs a positive half-width, got {h}")
        centre.append(round(2.0 * h * round(float(c) / (2.0 * h)), 12) + 0.0)
    return CurrentCell((centre[0], centre[1]), (float(half_width[0]), float(half_width[1])))


def grid_spec_for_case(automaton: Automaton, case: Case) -> tuple[ReachSpec, CurrentCell]:
    """The reach problem of a run on the current grid, and the cell of its current.

    The cell half-widths are ``GRID_CELL`` times the spec's adversarial bound (h = b on each
    axis by default: the coarsest grid whose cells the adversarial box covers, the fewest
    tubes; a smaller fraction gives tighter tubes and more of them).  For a run with current c in the cell of
    grid point c0 the tube is computed about the nominal current c0 with the adversarial bound
    b + h (box: per axis; ball: b + |h|), so its adversarial set c0 + [-(b + h), b + h] holds
    the run's own c + [-b, b], and a state certified inside for the grid point's problem is
    inside for the run's (the tube is an inner approximation, docs/reach.md).  The surge U is
    that of the grid point's current (U of the module docstring at c0): it differs from the
    run's by at most |c - c0|, which the bound does not cover; the ROV surge is the run's.
    """
    exact = spec_for_case(automaton, case)
    cur = exact.current
    b = tuple(float(v) for v in cur.bound)
    if not all(v > 0 for v in b):
        raise InputError("a current grid needs a positive adversarial bound",
                         file=automaton.source, location="[current] of the reach spec",
                         hint="give bound = [bx, by] > 0")
    cell = current_cell(cur.nominal, (GRID_CELL * b[0], GRID_CELL * b[1]))
    h = cell.half_width
    if cur.shape == "ball":
        bound = (b[0] + math.hypot(*h),) * 2
    else:
        bound = (b[0] + h[0], b[1] + h[1])
    sc = Scenario.from_case(case, automaton.source)
    ucx, vcy = cell.centre
    surge = math.hypot(sc.final_surge - ucx, vcy)
    spec = exact.with_overrides(current_nominal=cell.centre, current_bound=bound, surge=surge)
    return spec, cell


def tube_for_case(automaton: Automaton, case: Case, *, cache: bool = True,
                  grid: bool = False) -> TubeView | None:
    """The reach tube of a run, or None when the problem does not use one.

    Every run gets the tube of its own current (:func:`spec_for_case`): the one rule of
    ``simulate``, ``check``'s cases and its envelope runs (``check/run_task.py``), so that a
    replay command gives the run it replays.  A run's own tube costs its certificate only
    (about 0.1 s: reach/tube.py makes the boundary and slices on first use).  ``grid=True``
    gives the tube of the current's grid cell instead (:func:`grid_spec_for_case`, sound for
    the current by the cell argument there, but smaller: a supervisor reading it decides
    otherwise), for benchmarks that compare the two.
    Tubes are kept per spec digest in a process (the last :data:`MEMORY_TUBES`) and, with
    ``cache``, on disk (a disk entry stores the slices too, which costs their computation:
    a run that only queries membership passes ``cache=False``).
    """
    if not needs_tube(automaton):
        return None
    spec = grid_spec_for_case(automaton, case)[0] if grid else spec_for_case(automaton, case)
    key = spec.digest()
    if key in _MEMORY:
        _MEMORY.move_to_end(key)
        return _MEMORY[key]
    tube = _MEMORY[key] = compute_tube(spec, cache=cache)
    while len(_MEMORY) > MEMORY_TUBES:
        _MEMORY.popitem(last=False)
    return tube
