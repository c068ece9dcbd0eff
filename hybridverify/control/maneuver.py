"""The maneuver layer's interface (section 5.3): context in, references and events out.

A maneuver (section 5.2) reads a :class:`ManeuverContext`, everything known at one control
sample, expressed both in the earth frame and in the ROV body frame (5.45)-(5.47) where the
dock is, and returns a :class:`ManeuverOutput`: :class:`References` for the regulation layer in
the *earth* frame (heading psi = psi in the ROV frame + ROV heading, depth, surge relative to
the water) and status signals a supervisor can read (``done`` and per-maneuver values such as
the waypoint index or the cross-track error).

Moving frame and currents.  The water, seen from the ROV frame, drifts with the velocity
``drift`` = -(nu_rov + omega_rov x p) (the ROV's own water-relative velocity, reversed), so the
LAUV's velocity in the ROV frame is its water-relative velocity plus the drift.  To fly at a
given speed S *relative to the ROV* along a unit direction G of the ROV frame, the LAUV needs
the water-relative velocity S G - drift (:func:`velocity_command`).

Sign conventions (SNAME, NED): x forward, y to starboard, z down; headings are measured from +x
towards +y; positive rudder turns the LAUV to port (r < 0) (:mod:`hybridverify.vehicles.lauv`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields as dataclass_fields
from typing import Any, Protocol, runtime_checkable

import numpy as np

from hybridverify.control.autopilot import LAUVAutopilot, References
from hybridverify.control.planning import ConeProvider, MotionPlan
from hybridverify.tube_view import TubeView
from hybridverify.vehicles.kinematics import J1, to_rov_frame, wrap_angle
from hybridverify.vehicles.lauv import LAUV

# Layout of the joint 24-state of the simulation layer: [eta_auv, nu_auv, eta_rov, nu_rov]
# (hybridverify.sim.plant; control sits below sim, so the slices are repeated here and a test
# checks that they agree).
_AUV_ETA = slice(0, 6)
_AUV_NU = slice(6, 12)
_ROV_ETA = slice(12, 18)
_ROV_NU = slice(18, 24)

SURGE_FRAMES = ("rov", "water")


@dataclass(frozen=True, eq=False)
class ManeuverContext:
    """Everything a maneuver may read at one control sample.

    Earth frame: ``eta_auv``, ``nu_auv`` (water-relative body velocity), ``eta_rov``,
    ``nu_rov``, ``current_earth``.  ROV frame: ``pose`` (the AUV pose (5.46)-(5.47)),
    ``velocity`` (the AUV velocity relative to the ROV frame, in ROV axes), ``current_rov``
    and ``drift`` (horizontal velocity of the water relative to the ROV frame at the AUV).
    ``plan``: the motion plan (section 5.5), if any; ``cone``: a reach tube with a
    ``cone_heading``, if the plan uses it; ``tube``: the problem's reach tube, if any (a
    :class:`~hybridverify.tube_view.TubeView`: control sits below the reach layer).
    """

    t: float
    eta_auv: np.ndarray
    nu_auv: np.ndarray
    eta_rov: np.ndarray
    nu_rov: np.ndarray
    current_earth: np.ndarray
    pose: np.ndarray
    velocity: np.ndarray
    current_rov: np.ndarray
    drift: np.ndarray
    plan: MotionPlan | None = None
    cone: ConeProvider | None = None
    tube: TubeView | None = None

    @classmethod
    def of_fields(cls, **values: Any) -> "ManeuverContext":
        """The context with every field given (the same object as ``ManeuverContext(**values)``,
        made without the frozen dataclass's per-field ``object.__setattr__``: one is made at
        every control sample, docs/simulation.md)."""
        if values.keys() != _CONTEXT_FIELDS:
            return cls(**values)
        ctx = object.__new__(cls)
        ctx.__dict__.update(values)
        return ctx

    @classmethod
    def from_vehicles(cls, t: float, eta_auv: Sequence[float], nu_auv: Sequence[float],
                      eta_rov: Sequence[float], nu_rov: Sequence[float],
                      current: Sequence[float] = (0.0, 0.0, 0.0), *,
                      plan: MotionPlan | None = None,
                      cone: ConeProvider | None = None,
                      tube: TubeView | None = None) -> "ManeuverContext":
        """Build the context from the two vehicles' states and the known earth current."""
        eta_auv = np.asarray(eta_auv, dtype=float)
        nu_auv = np.asarray(nu_auv, dtype=float)
        eta_rov = np.asarray(eta_rov, dtype=float)
        nu_rov = np.asarray(nu_rov, dtype=float)
        cur = np.asarray(current, dtype=float)
        for name, arr, n in (("eta_auv", eta_auv, 6), ("nu_auv", nu_auv, 6),
                             ("eta_rov", eta_rov, 6), ("nu_rov", nu_rov, 6),
                             ("current", cur, 3)):
            if arr.shape != (n,) or not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be {n} finite numbers, got {arr!r}")
        R_rov = J1(eta_rov[3:6])
        R_auv = J1(eta_auv[3:6])
        pose = to_rov_frame(eta_auv, eta_rov)
        omega = nu_rov[3:6]
        # ground velocities differ by J1 nu only: the current cancels (4.2), (4.15)
        rel_ground = R_auv @ nu_auv[:3] - R_rov @ nu_rov[:3]
        velocity = R_rov.T @ rel_ground - np.cross(omega, pose[:3])
        drift = -(nu_rov[:3] + np.cross(omega, pose[:3]))
        return cls(t=float(t), eta_auv=eta_auv, nu_auv=nu_auv, eta_rov=eta_rov, nu_rov=nu_rov,
                   current_earth=cur, pose=pose, velocity=velocity, current_rov=R_rov.T @ cur,
                   drift=drift[:2].copy(), plan=plan, cone=cone, tube=tube)

    @classmethod
    def from_state(cls, t: float, x: Sequence[float], current: Sequence[float] = (0.0,) * 3,
                   *, plan: MotionPlan | None = None,
                   cone: ConeProvider | None = None,
                   tube: TubeView | None = None) -> "ManeuverContext":
        """Build the context from the simulation's joint 24-state [eta_auv, nu_auv, eta_rov,
        nu_rov]."""
        x = np.asarray(x, dtype=float)
        if x.shape != (24,):
            raise ValueError(f"joint state must have 24 entries, got shape {x.shape}")
        return cls.from_vehicles(t, x[_AUV_ETA], x[_AUV_NU], x[_ROV_ETA], x[_ROV_NU], current,
                                 plan=plan, cone=cone, tube=tube)

    # -- convenience ---------------------------------------------------------------------
    @property
    def position(self) -> np.ndarray:
        """AUV position in the ROV frame (5.46)."""
        return self.pose[:3]

    @property
    def xy(self) -> np.ndarray:
        return self.pose[:2].copy()

    @property
    def psi(self) -> float:
        """AUV heading in the ROV frame (5.47)."""
        return float(self.pose[5])

    @property
    def rov_heading(self) -> float:
        return float(self.eta_rov[5])

    def earth_heading(self, psi_rov_frame: float) -> float:
        """Earth heading for a heading in the ROV frame: psi + psi_rov (level ROV), wrapped."""
        return wrap_angle(psi_rov_frame + self.rov_heading)

    def earth_depth(self, z_rov_frame: float) -> float:
        """Earth depth for a depth in the ROV frame, taken level: z_rov + z.

        Not (5.45) with the ROV's roll and pitch: holding station against a strong current
        the ROV pitches by several degrees (about 8 deg at 0.8 m/s), and the tilted frame
        would turn that into depth commands of x sin(theta), metres at 50 m from the dock.
        At the dock (x = 0) the two agree to second order in the tilt.
        """
        return float(self.eta_rov[2] + float(z_rov_frame))


_CONTEXT_FIELDS = frozenset(f.name for f in dataclass_fields(ManeuverContext))


@dataclass(frozen=True)
class ManeuverOutput:
    """References for the regulation layer (earth frame) plus events and signals.

    ``done``: the maneuver reached its goal (the completion event of section 5.3).
    ``signals``: named floats a supervisor or a trace can read (``waypoint_index``,
    ``cross_track_error``, ``sigma``, zone flags, ...).
    """

    references: References
    done: bool = False
    signals: Mapping[str, float] = field(default_factory=dict)


class ManeuverBase:
    """What the registered maneuvers share: their parameters and the vehicle they fly.

    Subclasses name their parameter dataclass in ``params_type`` and keep any memory in
    attributes that ``reset`` (called on construction too) initializes.
    """

    name = ""
    signal_names: tuple[str, ...] = ()
    params_type: type | None = None

    def __init__(self, params=None, vehicle: LAUV | None = None) -> None:
        self.params = params if params is not None else self.params_type()
        self.vehicle = vehicle or LAUV()
        self.reset()

    def reset(self) -> None:
        """Forget internal state before a new activation (none by default)."""


@runtime_checkable
class Maneuver(Protocol):
    """A basic maneuver (section 5.2) with a dedicated controller (section 5.3)."""

    name: str

    def reset(self) -> None:
        """Forget internal state (waypoint index, chosen side, ...) before a new activation."""

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        """References and events at one control sample."""


def _clip(value: float, low: float, high: float) -> float:
    return float(min(max(value, low), high))


def velocity_command(direction: Sequence[float], speed: float, drift: Sequence[float], *,
                     frame: str = "rov", compensate_drift: bool = True,
                     max_surge: float = 2.0,
                     fallback_heading: float = 0.0) -> tuple[float, float]:
    """(heading in the ROV frame, surge through the water) to fly along ``direction``.

    ``frame = "rov"``: ``speed`` is the speed wanted relative to the ROV frame.  With
    ``compensate_drift`` the water-relative velocity is S G - drift, so the motion relative to
    the ROV is exactly along G (the heading crabs into the drift); without it the heading is
    G itself (pure pursuit) and the surge is S - drift . G.  ``frame = "water"``: ``speed`` is
    the surge through the water; with ``compensate_drift`` the heading crabs by
    asin(-drift_perp / speed).  The surge is clipped to [0, max_surge] (when clipped, the
    motion relative to the ROV leaves G a little).  A zero direction (the goal on the vehicle)
    keeps ``fallback_heading`` and the speed; a zero water velocity to fly (S G = drift) keeps
    the direction's heading at zero surge.
    """
    if frame not in SURGE_FRAMES:
        raise ValueError(f"unknown surge frame {frame!r}; expected one of {SURGE_FRAMES}")
    # plain floats: this runs at every control sample
    gx, gy = float(direction[0]), float(direction[1])
    wx, wy = float(drift[0]), float(drift[1])
    ng = math.hypot(gx, gy)
    speed = float(speed)
    if ng < 1e-12:
        return float(fallback_heading), _clip(speed, 0.0, max_surge)
    gx, gy = gx / ng, gy / ng
    psi_g = math.atan2(gy, gx)
    if frame == "rov":
        if compensate_drift:
            vx, vy = speed * gx - wx, speed * gy - wy
            nv = math.hypot(vx, vy)
            if nv < 1e-9:
                return psi_g, 0.0
            return math.atan2(vy, vx), min(nv, max_surge)
        return psi_g, _clip(speed - (wx * math.cos(psi_g) + wy * math.sin(psi_g)), 0.0,
                            max_surge)
    # water frame
    surge = _clip(speed, 0.0, max_surge)
    if not compensate_drift or surge <= 1e-9:
        return psi_g, surge
    w_perp = -gy * wx + gx * wy
    crab = math.asin(max(-1.0, min(1.0, -w_perp / surge)))
    return wrap_angle(psi_g + crab), surge


def turn_away_heading(psi: float, psi_desired: float, position: Sequence[float],
                      obstacle: Sequence[float] = (0.0, 0.0),
                      threshold: float = math.pi / 2) -> float:
    """A heading command that makes a large turn on the side away from the obstacle.

    The heading autopilot turns the shorter way.  When the turn still to go exceeds
    ``threshold`` and the shorter way swings the bow towards the obstacle, command an
    intermediate heading a quarter turn ahead on the other side instead, so the LAUV turns
    away from the ROV (its turning circle is about 9 m across at full rudder).
    """
    e = wrap_angle(psi_desired - psi)
    if abs(e) <= threshold:
        return float(psi_desired)
    rel = np.asarray(obstacle, dtype=float)[:2] - np.asarray(position, dtype=float)[:2]
    cross = math.cos(psi) * rel[1] - math.sin(psi) * rel[0]   # > 0: obstacle to starboard
    if abs(cross) < 1e-9:
        return float(psi_desired)
    safe = -1.0 if cross > 0 else 1.0
    if safe * e > 0:
        return float(psi_desired)
    return wrap_angle(psi + safe * math.pi / 2)


def heading_references(ctx: ManeuverContext, psi_rov_frame: float, depth_rov_frame: float,
                       surge_water: float) -> References:
    """References in the earth frame from ROV-frame heading and depth (section 5.11)."""
    return References(psi=ctx.earth_heading(psi_rov_frame), depth=ctx.earth_depth(depth_rov_frame),
                      surge=float(surge_water))


class ManeuverChain:
    """Maneuvers run one after the other, each until it reports ``done``.

    A stand-in for the supervisor (which another layer provides) for tests and benchmarks:
    it adds the signal ``stage`` (index of the active maneuver) and ``done`` once the last one
    is done.
    """

    name = "chain"

    def __init__(self, maneuvers: Sequence[Maneuver]) -> None:
        if not maneuvers:
            raise ValueError("a maneuver chain needs at least one maneuver")
        self.maneuvers = list(maneuvers)
        self.stage = 0
        names: list[str] = ["stage"]
        for m in self.maneuvers:
            for key in getattr(m, "signal_names", ()):
                if key not in names:
                    names.append(key)
        self.signal_names = tuple(names)

    def reset(self) -> None:
        self.stage = 0
        for m in self.maneuvers:
            m.reset()

    @property
    def active(self) -> Maneuver:
        return self.maneuvers[self.stage]

    def references(self, ctx: ManeuverContext) -> ManeuverOutput:
        out = self.active.references(ctx)
        while out.done and self.stage < len(self.maneuvers) - 1:
            self.stage += 1
            out = self.active.references(ctx)
        signals = dict(out.signals)
        signals["stage"] = float(self.stage)
        return ManeuverOutput(out.references, out.done and self.stage == len(self.maneuvers) - 1,
                              signals)


CurrentSource = Sequence[float] | Callable[[float], Sequence[float]]


def maneuver_controller(autopilot: LAUVAutopilot, maneuver: Maneuver,
                        current: CurrentSource = (0.0, 0.0, 0.0), *,
                        plan: MotionPlan | None = None, cone: ConeProvider | None = None,
                        ) -> Callable[[float, np.ndarray], tuple[np.ndarray, dict[str, float]]]:
    """An AUV controller for ``hybridverify.sim.simulate``: maneuver -> autopilot -> inputs.

    The maneuver's signals are merged into the autopilot's, with ``done`` as 0/1.  When the
    maneuver declares ``signal_names``, exactly those keys are emitted at every sample (NaN
    where the active maneuver does not define one), so that trace columns stay aligned.
    """
    names = tuple(getattr(maneuver, "signal_names", ()))
    current_fn = current if callable(current) else (lambda t, c=tuple(current): c)

    def control(t: float, x: np.ndarray) -> tuple[np.ndarray, dict[str, float]]:
        ctx = ManeuverContext.from_state(t, x, current_fn(t), plan=plan, cone=cone)
        out = maneuver.references(ctx)
        inputs, signals = autopilot.inputs(list(ctx.eta_auv), list(ctx.nu_auv), out.references)
        sig = {k: float(v) for k, v in signals.items()}
        if names:
            sig.update({k: float(out.signals.get(k, math.nan)) for k in names})
        else:
            sig.update({k: float(v) for k, v in out.signals.items()})
        sig["done"] = 1.0 if out.done else 0.0
        return np.array([float(v) for v in inputs]), sig

    return control
