"""Shared fixtures: a tiny maneuver-driven continuous system (a point on a line)."""

from __future__ import annotations

import numpy as np
import pytest

from hybridverify.automata import loads
from hybridverify.automata.model import Case, Maneuver, Mode
from hybridverify.automata.system import Quantity


class LineSystem:
    """A point moving at the held speed of the current maneuver (``move``: params.speed).

    Counts the calls so tests can check the executor's protocol use.
    """

    robustness_aliases = {"near": "p - 5"}
    state_names = ("p",)

    def __init__(self, sample_time: float = 0.05) -> None:
        self.sample_time = sample_time
        self.holds: list[tuple[str, float]] = []
        self.entries: list[tuple[str, float]] = []

    def initial_state(self, case: Case) -> np.ndarray:
        return np.array([float(case.initial.get("p", case.data.get("p0", 0.0)))])

    def enter_mode(self, mode: Mode, t: float, x: np.ndarray) -> None:
        self.entries.append((mode.name, t))

    def hold(self, mode: Mode, t: float, x: np.ndarray) -> object:
        self.holds.append((mode.name, t))
        if isinstance(mode.flow, Maneuver) and mode.flow.name == "move":
            return float(mode.flow.params.get("speed", 1.0))
        return 0.0

    def advance(self, mode: Mode, held: object, t: float, x: np.ndarray, dt: float) -> np.ndarray:
        return x + float(held) * dt  # type: ignore[arg-type]

    def quantities(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, float | bool]:
        return {"p": float(x[0]), "near": bool(x[0] > 5.0)}

    def assign(self, x: np.ndarray, name: str, value: float) -> np.ndarray:
        assert name == "p"
        return np.array([value])


LINE_MANEUVERS = {"move": {"speed"}, "halt": None}
LINE_QUANTITIES = {"p": Quantity("p", "number", (-100.0, 100.0)),
                   "near": Quantity("near", "boolean")}

LINE_HEADER = '''\
[automaton]
name = "line"
initial_mode = "move"
events = ["stop_cmd"]
t_final = 10.0

[[variable]]
name = "p"
kind = "continuous"
range = [-100, 100]

[[mode]]
name = "move"
maneuver = "move"
params = { speed = 1.0 }

[[mode]]
name = "halt"
maneuver = "halt"
terminal = true
'''


@pytest.fixture
def line_header():
    return LINE_HEADER


@pytest.fixture
def line_system():
    return LineSystem


@pytest.fixture
def line_automaton():
    """Build a line automaton from extra TOML appended to the header."""
    def build(extra: str, header: str = LINE_HEADER, **kw):
        kw.setdefault("maneuvers", LINE_MANEUVERS)
        kw.setdefault("quantities", LINE_QUANTITIES)
        return loads(header + extra, file="line.toml", **kw)
    return build
