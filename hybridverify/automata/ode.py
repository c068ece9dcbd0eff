"""A continuous system for automata whose modes have ODE flows over their own variables.

Each mode's flow is d(x_i)/dt = f_i(x, discrete variables, timers, t, t_mode, constants)
(the differential inclusion F_q of (2.23) narrowed to an ODE).  Integration is classical
fourth-order Runge-Kutta with equal substeps no longer than ``max_step``: it is exact for
polynomial solutions up to degree four (the bouncing ball) and its error is O(max_step^4)
otherwise (1e-2 s gives ~1e-13 relative error per step on the thermostat), and, unlike an
adaptive solver, the result of ``advance(dt)`` is a smooth function of dt, which is what the
executor's bisection of a guard crossing needs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.automata.expr import compile_scalar
from hybridverify.automata.model import ODE, Automaton, Case, Mode
from hybridverify.errors import InputError

__all__ = ["ODESystem"]


class ODESystem:
    """:class:`~hybridverify.automata.system.ContinuousSystem` of an ODE automaton.

    The state x holds the automaton's continuous variables in declaration order
    (``state_names``).  A continuous variable missing from a mode's ODE has derivative 0 there.
    """

    def __init__(self, automaton: Automaton, *, sample_time: float = 0.01,
                 max_step: float | None = None) -> None:
        if not sample_time > 0:
            raise ValueError("sample_time must be positive")
        self.automaton = automaton
        self.sample_time = float(sample_time)
        self.max_step = float(max_step) if max_step is not None else min(1e-2, self.sample_time)
        if not self.max_step > 0:
            raise ValueError("max_step must be positive")
        self.state_names = tuple(v.name for v in automaton.variables if v.kind == "continuous")
        self._index = {n: i for i, n in enumerate(self.state_names)}
        self._rhs: dict[str, list[Any]] = {}
        for mode in automaton.modes:
            if not isinstance(mode.flow, ODE):
                raise InputError(f"mode `{mode.name}` has the maneuver flow "
                                 f"`{mode.flow.name}`; an ODESystem runs only ODE flows",
                                 file=automaton.source,
                                 hint="simulate it with the vehicle simulation layer")
            for var in mode.flow.rhs:
                if var not in self._index:
                    raise InputError(f"mode `{mode.name}` gives an ODE for `{var}`, which is "
                                     "not a continuous variable", file=automaton.source)
            self._rhs[mode.name] = [
                compile_scalar(mode.flow.rhs[n]) if n in mode.flow.rhs else None
                for n in self.state_names]
        self._rhs["<initial>"] = [None] * len(self.state_names)
        self._base: dict[str, float] = dict(automaton.constants)
        self._timers: dict[str, float] = {"t_mode": 0.0}
        self._t_ref = 0.0

    # -- protocol
    def initial_state(self, case: Case) -> np.ndarray:
        values = []
        for v in self.automaton.variables:
            if v.kind == "continuous":
                values.append(float(case.initial.get(v.name, v.initial)))
        return np.array(values, dtype=float)

    def enter_mode(self, mode: Mode, t: float, x: np.ndarray) -> None:
        return None

    def hold(self, mode: Mode, t: float, x: np.ndarray) -> object:
        return None

    def set_discrete(self, values: Mapping[str, float], timers: Mapping[str, float],
                     t_ref: float) -> None:
        self._base = dict(self.automaton.constants)
        self._base.update(values)
        self._timers = dict(timers)
        self._t_ref = float(t_ref)

    def derivative(self, mode: Mode, t: float, x: np.ndarray) -> np.ndarray:
        """dx/dt in ``mode`` at (t, x)."""
        env = dict(self._base)
        for name, value in self._timers.items():
            env[name] = value + (t - self._t_ref)
        env["t"] = t
        for name, value in zip(self.state_names, x):
            env[name] = float(value)
        return np.array([0.0 if f is None else float(f(env)) for f in self._rhs[mode.name]])

    def advance(self, mode: Mode, held: object, t: float, x: np.ndarray,
                dt: float) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if dt <= 0:
            return x.copy()
        n = max(1, math.ceil(dt / self.max_step - 1e-9))
        h = dt / n
        f = self.derivative
        for k in range(n):
            tk = t + k * h
            k1 = f(mode, tk, x)
            k2 = f(mode, tk + h / 2, x + h / 2 * k1)
            k3 = f(mode, tk + h / 2, x + h / 2 * k2)
            k4 = f(mode, tk + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        return x

    def quantities(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, float | bool]:
        return {name: float(value) for name, value in zip(self.state_names, x)}

    def assign(self, x: np.ndarray, name: str, value: float) -> np.ndarray:
        if name not in self._index:
            raise KeyError(f"`{name}` is not a continuous variable")
        out = np.array(x, dtype=float, copy=True)
        out[self._index[name]] = value
        return out
