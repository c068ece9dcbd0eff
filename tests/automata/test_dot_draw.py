"""Graphviz export and the matplotlib drawing."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyArrowPatch  # noqa: E402

from hybridverify.automata import load_automaton, simulate_ode_automaton  # noqa: E402
from hybridverify.automata.draw import circular_layout, draw  # noqa: E402


def test_dot_lists_modes_edges_and_labels():
    ball = load_automaton("bouncing_ball")
    dot = ball.to_dot()
    assert dot.startswith('digraph "bouncing_ball" {') and dot.rstrip().endswith("}")
    assert '"fly" -> "fly"' in dot and '"fly" -> "rest"' in dot
    assert "h <= 0 and v <= -v_stop / v := -c * v, bounces := bounces + 1" in dot
    assert "h' = v" in dot and "inv: h >= -1e-06" in dot
    assert '"__start" -> "fly"' in dot
    assert "peripheries=2" in dot or "doublecircle" in dot      # rest is terminal
    assert "#d62728" not in dot


def test_dot_highlights_a_taken_path():
    th = load_automaton("thermostat")
    trace = simulate_ode_automaton(th, 1, t_final=5.0)          # heating -> cooling only
    dot = th.to_dot(trace)
    lines = {line.split("[")[0].strip(): line for line in dot.splitlines() if "->" in line}
    assert "#d62728" in lines['"heating" -> "cooling"']
    assert "#d62728" not in lines['"cooling" -> "heating"']
    assert 'guard' not in dot
    assert '"__start" -> "heating"' in dot and "T < T_high" in dot
    by_name = th.to_dot(["on"])
    on_line = [line for line in by_name.splitlines() if '"cooling" -> "heating"' in line][0]
    assert "#d62728" in on_line


def test_dot_escapes_quotes():
    from hybridverify.automata.dot import _q
    assert _q('a "b" \\ c\nd') == '"a \\"b\\" \\\\ c\\nd"'


def test_draw_returns_axes_and_highlights_taken_edges():
    th = load_automaton("thermostat")
    trace = simulate_ode_automaton(th, 1, t_final=5.0)
    ax = draw(th, trace)
    arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
    assert len(arrows) == 2 + 2                                  # two edges, two start arrows
    red = [p for p in arrows if matplotlib.colors.to_hex(p.get_edgecolor()) == "#d62728"]
    assert len(red) == 2                                         # heating->cooling and start
    texts = [t.get_text() for t in ax.texts]
    assert "heating" in texts and "cooling" in texts and "T >= T_high" in texts
    plt.close(ax.figure)


def test_draw_self_loops_and_existing_axes():
    ball = load_automaton("bouncing_ball")
    fig, ax = plt.subplots()
    out = draw(ball, ["bounce"], ax=ax)
    assert out is ax and ax.get_title() == "bouncing_ball"
    pos = circular_layout(ball)
    assert pos["fly"] == (0.0, 1.0)
    plt.close(fig)
