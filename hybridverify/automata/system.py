"""The continuous side of a hybrid automaton, as a protocol the executor drives.

The executor (:mod:`hybridverify.automata.executor`) owns the discrete part of
H = (Q, R^n, Sigma, E, Phi) (2.23): the mode q, the discrete variables, the timers, the events.
A :class:`ContinuousSystem` owns x in R^n and the flows Phi: for ODE automata that is
:class:`~hybridverify.automata.ode.ODESystem`; for the docking problems it is the vehicle
simulation (controllers at a fixed sample rate with zero-order hold, plant integrated between
samples), written in ``hybridverify.sim``.

Call order, per mode visit: ``enter_mode`` once at entry, then at every control sample
``hold`` (the controller runs once and may update its memory) followed by ``advance`` calls
from that sample's state.  ``advance`` must be pure in (held, t, x, dt): the executor calls it
several times from the same sample, with different dt, to locate a guard crossing by bisection.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal, Protocol, runtime_checkable

import numpy as np

from hybridverify.automata.model import ODE, Case, Mode

__all__ = ["ContinuousSystem", "DiscreteAware", "Quantity", "INITIAL_PSEUDO_MODE"]

#: The mode passed to ``quantities`` while the initial edges are evaluated at t = 0, before any
#: real mode is chosen (problem 4 classifies the start zone this way).
INITIAL_PSEUDO_MODE = Mode(name="<initial>", flow=ODE({}))


@runtime_checkable
class ContinuousSystem(Protocol):
    """What the executor needs from the continuous dynamics.

    Optional extras the executor uses when present:

    - ``robustness_aliases: Mapping[str, str]``: a numeric companion expression for each
      boolean quantity, positive exactly where it is true (``{"in_safety_zone":
      "5.0 - dist_rov"}``), so properties over it get a margin in metres, not +-1;
    - ``state_names: Sequence[str]``: names of the components of x, for counterexamples;
    - ``set_discrete(values, t_ref)`` (see :class:`DiscreteAware`);
    - ``lazy_quantities: Sequence[str]``: quantities ``sample_quantities`` may give as
      deferred entries (a :class:`~hybridverify.automata.executor_env.SampleQuantities`),
      computed only when a guard reads them; they are always trace columns.
    """

    sample_time: float  # control sample period (zero-order hold), e.g. 0.05 s

    def initial_state(self, case: Case) -> np.ndarray:
        """x(0) for a case."""
        ...

    def enter_mode(self, mode: Mode, t: float, x: np.ndarray) -> None:
        """Called once when ``mode`` is entered: reset the controller memory."""
        ...

    def hold(self, mode: Mode, t: float, x: np.ndarray) -> object:
        """The controller sample at t, held constant until the next one; may update memory."""
        ...

    def advance(self, mode: Mode, held: object, t: float, x: np.ndarray,
                dt: float) -> np.ndarray:
        """x(t + dt) under the held control; pure (no memory update)."""
        ...

    def quantities(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, float | bool]:
        """The named quantities guards and properties read (``dist_rov``, ``in_safety_zone``...).

        Must include the value of every declared continuous variable.
        """
        ...

    def assign(self, x: np.ndarray, name: str, value: float) -> np.ndarray:
        """x with the continuous variable ``name`` set to ``value`` (a reset); returns a copy."""
        ...


@runtime_checkable
class DiscreteAware(Protocol):
    """Optional: systems whose flows read discrete variables or timers.

    The executor calls ``set_discrete`` at the start and after every jump with the current
    discrete variables and timers (``t_mode`` included) and the time they refer to; a timer's
    value at time t is ``values[name] + (t - t_ref)``, a discrete variable's is constant.
    """

    def set_discrete(self, values: Mapping[str, float], timers: Mapping[str, float],
                     t_ref: float) -> None:
        ...


@dataclass(frozen=True)
class Quantity:
    """A quantity the simulation layer provides, declared to the loader and the static checks.

    ``kind`` types it for the expression type checker (``"any"``: not checked); ``range`` is
    where the overlap check samples it (a wide default when None).
    """

    name: str
    kind: Literal["number", "boolean", "any"] = "number"
    range: tuple[float, float] | None = None
    unit: str = ""
    description: str = ""
