"""Graphviz DOT export of a hybrid automaton (modes as nodes, edges with their labels).

A mode shows its flow (maneuver and parameters, or ODEs) and invariant; a terminal mode is a
double circle; a point node marks the start (with the guards of initial edges).  An edge shows
``guard ?event / var := expr [priority]``.  A taken path (a Trace, or edge names) is drawn red
and thick, and the modes it visits are filled.  This is the text form of the figures 5.12,
5.15 and 5.18 of the thesis.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from hybridverify.automata.model import ODE, Automaton, Edge, Mode

__all__ = ["to_dot", "taken_edges"]

_HIGHLIGHT = 'color="#d62728", fontcolor="#d62728", penwidth=2.5'


def _q(text: str) -> str:
    """A DOT double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _mode_label(m: Mode) -> str:
    lines = [m.name]
    if isinstance(m.flow, ODE):
        lines += [f"{v}' = {rhs}" for v, rhs in m.flow.rhs.items()]
    else:
        params = ", ".join(f"{k}={v}" for k, v in m.flow.params.items())
        lines.append(f"{m.flow.name}({params})" if params else m.flow.name)
    if m.invariant is not None:
        lines.append(f"inv: {m.invariant}")
    return "\n".join(lines)


def _edge_label(e: Edge) -> str:
    label = e.label
    if e.priority:
        label += f" [{e.priority}]"
    return label


def taken_edges(path: Any) -> tuple[set[str], set[str]]:
    """(edge names, mode names) of a path given as a Trace or as edge names."""
    if path is None:
        return set(), set()
    jumps = getattr(path, "jumps", None)
    if jumps is not None:
        edges = {j.edge.name for j in jumps}
        modes = set(path.mode_sequence())
        return edges, modes
    if isinstance(path, str):
        path = [path]
    return set(path), set()


def to_dot(automaton: Automaton, path: Any = None, *, rankdir: str = "LR") -> str:
    """DOT text of ``automaton``; ``path`` (a Trace or edge names) is highlighted."""
    edges_taken, modes_taken = taken_edges(path)
    if not modes_taken:
        for e in automaton.edges + automaton.initial_edges:
            if e.name in edges_taken:
                modes_taken.add(e.target)
                if e.source:
                    modes_taken.add(e.source)
    out = [f"digraph {_q(automaton.name)} {{", f"  rankdir={rankdir};",
           '  node [shape=ellipse, fontname="Helvetica", fontsize=11];',
           '  edge [fontname="Helvetica", fontsize=9];',
           '  "__start" [shape=point, width=0.12, label=""];']
    for m in automaton.modes:
        attrs = [f"label={_q(_mode_label(m))}"]
        if m.terminal:
            attrs.append("shape=doublecircle" if len(_mode_label(m)) < 12 else "peripheries=2")
        if m.name in modes_taken:
            attrs.append('style=filled, fillcolor="#fde0dd"')
        out.append(f"  {_q(m.name)} [{', '.join(attrs)}];")
    initial: Iterable[Edge] = automaton.initial_edges
    if automaton.initial_mode is not None:
        out.append(f"  \"__start\" -> {_q(automaton.initial_mode)};")
    for e in initial:
        attrs = [f"label={_q(_edge_label(e))}"]
        if e.name in edges_taken:
            attrs.append(_HIGHLIGHT)
        out.append(f"  \"__start\" -> {_q(e.target)} [{', '.join(attrs)}];")
    for e in automaton.edges:
        attrs = [f"label={_q(_edge_label(e))}"]
        if e.event:
            attrs.append("style=dashed")
        if e.name in edges_taken:
            attrs.append(_HIGHLIGHT)
        out.append(f"  {_q(str(e.source))} -> {_q(e.target)} [{', '.join(attrs)}];")
    out.append("}")
    return "\n".join(out) + "\n"
