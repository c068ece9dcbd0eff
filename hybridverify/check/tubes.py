"""Reach tubes for the cases of a problem: one per distinct scenario, computed once, reused.

A problem names its reach spec (``reach_spec`` in ``[automaton]``).  Each case turns it into a
concrete reach problem: the nominal current is the case's (measured) current in the ROV frame,
the adversarial box stays as the spec declares it, the ROV surge is the case's, and the
LAUV's surge through the water is the one its final approach flies: the final surge relative
to the ROV along the dock axis, crabbing into the drift, i.e.
U = sqrt((final_surge - ucx)^2 + vcy^2) for the ROV heading 0 of Table 6.1.
"""

from __future__ import annotations

import math
from hybridverify.automata.expr import free_names
from hybridverify.automata.model import Automaton, Case
from hybridverify.errors import InputError
from hybridverify.reach import compute_tube, load_spec
from hybridverify.reach.reach_spec import ReachSpec
from hybridverify.reach.tube import Tube
from hybridverify.sim.docking_system import Scenario

TUBE_QUANTITIES = {"inside_brs", "brs_margin"}
_MEMORY: dict[str, Tube] = {}


def needs_tube(automaton: Automaton) -> bool:
    """True when a guard or property reads the reach tube, or the plan uses its cone."""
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


def tube_for_case(automaton: Automaton, case: Case, *, cache: bool = True) -> Tube | None:
    """The reach tube of a case's scenario, or None when the problem does not use one."""
    if not needs_tube(automaton):
        return None
    spec = spec_for_case(automaton, case)
    key = spec.digest()
    if key not in _MEMORY:
        _MEMORY[key] = compute_tube(spec, cache=cache)
    return _MEMORY[key]
