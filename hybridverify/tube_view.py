"""What the layers below and above the reach layer may ask of a reach tube (docs/reach.md).

Syntax:   def use(tube: TubeView): ok, margin = tube.inside([x, y, psi, r]); tube.lauv_surge
          isinstance(tube, TubeView)      # runtime-checkable: the members exist
Members:  membership (``inside``, ``inside_many``: (inside, margin), margin > 0 inside, times t in
          [-T, 0], ``semantics`` "by" or "at"), the certified strategy (``policy``), the cone
          axis (``cone_heading``, section 5.5), the certified slices (``slices``), the boundary
          data for plots (``ocp_boundary``, ``certified_boundary``), the speeds the tube was
          computed for (``lauv_surge`` through the water, ``rov_surge``), its time horizon T
          (``horizon``) and the distance beyond which no state is inside (``reach_radius``).

A leaf module (stdlib and numpy only): control and sim sit below the reach layer, so they type
their tube with :class:`TubeView` instead of importing ``hybridverify.reach.tube.Tube``, which
satisfies it.  The boundary data are plain frozen dataclasses, the same for every caller.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np


@runtime_checkable
class PolicyView(Protocol):
    """A certified strategy: the rudder command at a state, ``s`` seconds after its start."""

    def control(self, state: Any, s: float) -> float: ...


@runtime_checkable
class SliceView(Protocol):
    """Certified margins on an (x, y) grid at one time t: inside <=> margin > 0."""

    @property
    def t(self) -> float: ...

    @property
    def xs(self) -> np.ndarray: ...

    @property
    def ys(self) -> np.ndarray: ...

    @property
    def margin(self) -> np.ndarray: ...     # (len(xs), len(ys))

    @property
    def inside(self) -> np.ndarray: ...     # margin > 0


class BoundaryTrajectory(Protocol):
    """One optimal-control boundary solve: times, states (N+1, n), controls, side +1/-1."""

    times: np.ndarray
    states: np.ndarray
    controls: np.ndarray
    side: int
    y0: float


@dataclass(frozen=True)
class OcpBoundary:
    """The optimal-control (outer-estimate) boundary of the t = -T slice (section 5.4).

    For each swept x0 with both solves, the upper and lower initial y0 (same length as
    ``x0``); ``solutions``: every boundary solve, with its trajectory and controls.  Empty
    arrays when the tube was computed without boundary solves.
    """

    x0: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    solutions: tuple[BoundaryTrajectory, ...] = ()

    @property
    def size(self) -> int:
        """Number of x0 columns with both an upper and a lower solve."""
        return int(self.x0.size)


@dataclass(frozen=True)
class CertifiedBoundary:
    """Per x column of the certified slice at time ``t``, the extreme inside y.

    ``x``, ``upper`` and ``lower`` have one entry per column with an inside point (the
    certified inner approximation, section 5.4).
    """

    t: float
    x: np.ndarray
    upper: np.ndarray
    lower: np.ndarray

    @property
    def size(self) -> int:
        """Number of x columns with an inside point."""
        return int(self.x.size)


@runtime_checkable
class TubeView(Protocol):
    """The typed view of a reach tube (see the module docstring).

    ``hybridverify.reach.tube.Tube`` satisfies it; a test fake needs only these members.
    """

    @property
    def horizon(self) -> float: ...        # T (s): times t lie in [-T, 0]

    @property
    def semantics(self) -> str: ...        # "by" (reach tube) or "at" (fixed time)

    @property
    def lauv_surge(self) -> float: ...     # LAUV surge through the water U (m/s)

    @property
    def rov_surge(self) -> float: ...      # ROV surge u_rov (m/s)

    @property
    def reach_radius(self) -> float: ...   # m from the dock beyond which nothing is inside

    @property
    def cone_heading(self) -> float | None: ...   # rad, ROV frame, towards the dock

    @property
    def slices(self) -> Sequence[SliceView]: ...

    @property
    def slice_psi(self) -> float: ...      # rad, the heading every (x, y) slice is taken at

    @property
    def slice_r(self) -> float: ...        # rad/s, and the yaw rate

    def inside(self, state: Any, t: float | None = None, semantics: str | None = None
               ) -> tuple[bool, float]: ...

    def inside_many(self, states: Any, times: Any = None, semantics: str | None = None
                    ) -> tuple[np.ndarray, np.ndarray]: ...

    def policy(self, state: Any, t: float | None = None, semantics: str | None = None
               ) -> PolicyView | None: ...

    def ocp_boundary(self) -> OcpBoundary: ...

    def certified_boundary(self, t: float | None = None) -> CertifiedBoundary: ...

    def summary(self) -> dict[str, Any]: ...
