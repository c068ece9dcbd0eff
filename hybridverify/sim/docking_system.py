"""The docking problems' continuous side: LAUV + ROV closed loops driven by a supervisor.

:class:`DockingSystem` implements the automaton executor's
:class:`~hybridverify.automata.system.ContinuousSystem` protocol.  A mode's flow names a
maneuver of :data:`hybridverify.control.registry.MANEUVERS`; on entry the maneuver is built
from its parameters, at every control sample it gives references to the LAUV autopilots
(regulation layer), and the ROV runs its own controller.  The plant is the joint 6-DOF model.

The quantities that guards and properties read are listed in :data:`DOCKING_QUANTITIES`.
Positions are in the ROV body frame (5.46); the dock entry is its origin, the ROV body the box
x in [0, L], |y| <= W/2, |z| <= H/2 ahead of it.

Case data (``[[case]] data`` of a problem file, Table 6.1): ``auv_position`` [x, y, z],
``auv_attitude`` [phi, theta, psi], ``surge`` and ``final_surge`` (over ground, as the thesis
writes them), ``rov_surge``, ``current`` [ucx, vcy, wcz] (earth-fixed), optionally
``rov_mode`` (hold | surge | heading), ``rov_heading``, ``initial_surge`` (through the water),
``current_change`` = { time, current, ramp } (the current ramps linearly to a new value: a gust
the pre-dive measurement did not see; the reach tube is computed from ``current``).

Maneuver parameters may name case values: a string ``"$name"`` is replaced by the case's
value, e.g. ``surge = "$final_surge_rel"``.  Available: ``surge_rel``, ``final_surge_rel``
(speeds relative to the ROV), ``surge``, ``final_surge``, ``rov_surge``, ``y_dock`` (the
offset-compensated dock axis (6.12)).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import partial
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from hybridverify.automata.executor_env import Deferred, SampleQuantities
from hybridverify.automata.model import Automaton, Case, Mode
from hybridverify.automata.system import Quantity
from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.control.maneuver import ManeuverContext
from hybridverify.control.planning import MotionPlan, PlanParams, plan_docking
from hybridverify.control.registry import PARAMS, make_maneuver
from hybridverify.control.roundabout import RoundaboutParams, zone_flags
from hybridverify.control.roundabout_path import roundabout_path_clearance
from hybridverify.control.rov_control import ROVController, ROVMotion
from hybridverify.control.start_zones import (PORT, STARBOARD, los_path_clearance,
                                              turning_circle_clearance)
from hybridverify.vehicles.kinematics import wrap_angle
from hybridverify.errors import InputError
from hybridverify.schema import (FieldError, Place, choice, declared_keys, flag, load, number,
                                 string, strings, table, validate_fields, vector)
from hybridverify.sim.plant import AUV_ETA, AUV_NU, ROV_ETA, ROV_NU, Current, Plant
from hybridverify.sim.sample_step import (DEFERRED_NAMES, CompiledSample, deferred_columns,
                                          mode_reads, property_reads, sample_reads)
from hybridverify.tube_view import TubeView
from hybridverify.vehicles.kinematics import J1, to_rov_frame
from hybridverify.vehicles.lauv import LAUV
from hybridverify.vehicles.rov import ROV

_N = "number"
_B = "boolean"
DOCKING_QUANTITIES: dict[str, Quantity] = {q.name: q for q in [
    Quantity("x_rel", _N, (-80.0, 40.0), "m", "AUV x in the ROV frame"),
    Quantity("y_rel", _N, (-50.0, 50.0), "m", "AUV y in the ROV frame"),
    Quantity("z_rel", _N, (-30.0, 30.0), "m", "AUV z in the ROV frame"),
    Quantity("psi_rel", _N, (-math.pi, math.pi), "rad", "AUV heading in the ROV frame"),
    Quantity("r", _N, (-1.0, 1.0), "rad/s", "AUV yaw rate"),
    Quantity("dist_dock", _N, (0.0, 100.0), "m", "distance to the dock centre"),
    Quantity("dist_rov", _N, (0.0, 100.0), "m", "horizontal distance to the ROV (safety zone)"),
    Quantity("dock_offset", _N, (0.0, 50.0), "m", "distance from the dock axis, sqrt(y^2+z^2)"),
    Quantity("closing_speed", _N, (-3.0, 3.0), "m/s", "AUV speed along the dock axis relative "
             "to the ROV (4.27)"),
    Quantity("body_clearance", _N, (-2.0, 100.0), "m", "distance from the LAUV hull (nose, "
             "centre and tail points, radius auv_radius) to the ROV body outside the dock bore"),
    Quantity("in_safety_zone", _B, None, "", "inside D, radius safety_radius (4.28)"),
    Quantity("in_avoidance_zone", _B, None, "", "collision-avoidance zone (section 5.8)"),
    Quantity("in_los_zone", _B, None, "", "line-of-sight zone (section 5.8)"),
    Quantity("inside_brs", _B, None, "", "inside the backward reach tube (section 5.4)"),
    Quantity("brs_margin", _N, (-10.0, 10.0), "m", "signed margin of the reach-tube query"),
    Quantity("maneuver_done", _B, None, "", "the active maneuver reports completion"),
    Quantity("in_final_approach", _B, None, "", "the mode is a final-approach mode"),
    Quantity("zone_allowed", _B, None, "", "the mode may be inside the safety zone"),
    Quantity("latched", _B, None, "", "the mode is a docked mode"),
    Quantity("latch_margin", _N, (-100.0, 1.0), "m", "docking margin (4.23)-(4.25), negative "
             "until latched"),
    Quantity("exempt_margin", _N, (-1e3, 1e3), "m", "+1 km in exempt modes, -1 km elsewhere: "
             "the robustness of a mode-class flag, so that `exempt or p` has p's margin"),
    Quantity("dock_radius", _N, (0.0, 1.0), "m", "dock acceptance radius"),
    Quantity("accept_angle", _N, (0.0, 1.6), "rad", "dock acceptance angle"),
    Quantity("k_minspeed", _N, (0.0, 1.0), "m/s", "minimum closing speed K_minspeed (4.27)"),
    Quantity("safety_radius", _N, (0.0, 20.0), "m", "radius of the safety zone D"),
    Quantity("X_prop", _N, (-20.0, 20.0), "N", "held propeller force"),
    Quantity("delta_R", _N, (-0.35, 0.35), "rad", "held rudder angle"),
    Quantity("delta_S", _N, (-0.35, 0.35), "rad", "held stern-plane angle"),
    # start zones by the turning circle (hybridverify.control.start_zones, docs/maneuvers.md)
    Quantity("turn_clearance_port", _N, (-20.0, 100.0), "m", "clearance to D of one "
             "full-rudder turn to port, drift included (negative: it crosses D)"),
    Quantity("turn_clearance_starboard", _N, (-20.0, 100.0), "m", "clearance to D of one "
             "full-rudder turn to starboard, drift included (negative: it crosses D)"),
    Quantity("los_path_clearance", _N, (-20.0, 100.0), "m", "clearance to D of the predicted "
             "line-of-sight path from the pose to the plan's first waypoint (negative: it "
             "enters D).  The path quantities are computed only where a guard or a property reads them"),
    Quantity("roundabout_path_clearance", _N, (-200.0, 100.0), "m", "clearance to D of the "
             "predicted path of the problem's roundabout mode from the pose, drift included, "
             "and on as the line-of-sight path (hybridverify.control.roundabout_path; "
             "negative: it enters D)"),
]}

#: The quantities of :mod:`hybridverify.control.start_zones` that cost a path prediction.
PATH_QUANTITIES = ("los_path_clearance", "turn_clearance_port", "turn_clearance_starboard",
                   "roundabout_path_clearance")


@dataclass(frozen=True)
class DockSettings:
    """Problem-level settings from ``[automaton.metadata]`` (declared, with defaults).

    ``accept_angle_deg`` and ``k_minspeed`` are the funnel dock's acceptance angle and the
    minimum closing speed of (4.23)-(4.25); see the problem files for the choice.
    """

    dock_radius: float = number(0.5, ge=0.0, doc="dock acceptance radius (m)")
    accept_angle_deg: float = number(40.0, gt=0.0, le=90.0, doc="dock acceptance angle (deg)")
    k_minspeed: float = number(0.15, ge=0.0, doc="K_minspeed of (4.27) (m/s)")
    safety_radius: float = number(5.0, ge=0.0, doc="radius of the safety zone D (m)")
    auv_radius: float = number(0.075, ge=0.0, doc="LAUV hull radius (m)")
    final_approach_modes: tuple[str, ...] = strings(())
    zone_allowed_modes: tuple[str, ...] = strings(())
    docked_modes: tuple[str, ...] = strings(("docked",))
    abort_modes: tuple[str, ...] = strings(())
    use_reach_cone: bool = flag(False, doc="fly the final leg along the reach-tube cone")
    plan: PlanParams = table(PlanParams)

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.dock_radius <= self.auv_radius:
            raise FieldError("`dock_radius` must exceed the hull radius `auv_radius`",
                             key="dock_radius")

    @classmethod
    def from_metadata(cls, metadata: Mapping[str, Any], file: str | None) -> "DockSettings":
        """The settings of a problem file's ``[automaton.metadata]`` (InputError located)."""
        return load(cls, dict(metadata or {}),
                    Place(file=file, table="automaton", parent=None).child("metadata"))

    def check_modes(self, automaton: Automaton) -> None:
        """Every mode named in the settings exists (InputError otherwise)."""
        known = {m.name for m in automaton.modes}
        place = Place(file=automaton.source, table="automaton").child("metadata")
        for name in ("final_approach_modes", "zone_allowed_modes", "docked_modes",
                     "abort_modes"):
            for mode in getattr(self, name):
                if mode not in known:
                    from hybridverify.errors import did_you_mean
                    raise place.error(f"`{name}` names unknown mode `{mode}`", name,
                                      did_you_mean(mode, known))


@dataclass(frozen=True, kw_only=True)
class CurrentChange:
    """``current_change`` of a case: the current ramps linearly to a new value (a gust)."""

    time: float = number(ge=0.0, doc="start of the ramp (s)")
    current: tuple[float, float, float] = vector(n=3, doc="the new current [ucx, vcy, wcz]")
    ramp: float = number(0.0, ge=0.0, doc="duration of the ramp (s); 0: a step")

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class CaseData:
    """A docking case's ``data`` (Table 6.1); see the module docstring."""

    auv_position: tuple[float, float, float] = vector(n=3, doc="[x, y, z], earth frame (m)")
    auv_attitude: tuple[float, float, float] = vector((0.0, 0.0, 0.0), 3,
                                                      doc="[phi, theta, psi] (rad)")
    surge: float = number(1.5, ge=0.0, doc="approach speed over ground (m/s)")
    final_surge: float = number(1.0, ge=0.0, doc="final-approach speed over ground (m/s)")
    rov_surge: float = number(0.0, ge=0.0, doc="ROV speed over ground (m/s)")
    current: tuple[float, float, float] = vector((0.0, 0.0, 0.0), 3,
                                                 doc="[ucx, vcy, wcz], earth-fixed (m/s)")
    current_change: CurrentChange | None = table(CurrentChange, optional=True)
    rov_mode: str | None = choice(None, ("hold", "surge", "heading"), optional=True,
                                  what="rov_mode", doc="default: surge if rov_surge > 0")
    rov_heading: float = number(0.0, doc="ROV heading (rad)")
    initial_surge: float | None = number(None, optional=True, ge=0.0,
                                         doc="through the water (m/s); default: surge")
    note: str = string("")

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.final_surge <= self.rov_surge:
            raise FieldError(f"final_surge {self.final_surge} must exceed rov_surge "
                             f"{self.rov_surge}: the LAUV must close on the dock (4.27)",
                             key="final_surge")


CASE_KEYS = declared_keys(CaseData)


def case_place(case: Case, automaton_cases: Sequence[Case] | None, file: str | None) -> Place:
    """Where a case's ``data`` table is in its file (for messages)."""
    index = next((i for i, c in enumerate(automaton_cases or ()) if c.name == case.name), None)
    if index is None:
        return Place(fixed=f"[[case]] {case.name} data")
    return Place(file=file).element("case", index, case.name).child("data")


@dataclass(frozen=True)
class Scenario:
    """A case's initial states, speeds, current and ROV motion (Table 6.1)."""

    auv_position: np.ndarray
    auv_attitude: np.ndarray
    surge: float
    final_surge: float
    rov_surge: float
    current: np.ndarray
    rov_motion: ROVMotion
    initial_surge: float
    change: tuple[float, float, np.ndarray] | None = None   # (time, ramp, new current)

    def current_model(self) -> Current:
        """The current as a function of time: constant, or ramping to ``change``."""
        if self.change is None:
            return Current(self.current)
        t0, ramp, new = self.change
        old = self.current

        def value(t: float) -> np.ndarray:
            a = 0.0 if t <= t0 else (1.0 if ramp <= 0 or t >= t0 + ramp else (t - t0) / ramp)
            return old + a * (new - old)
        return Current(value)

    @classmethod
    def from_case(cls, case: Case, file: str | None = None,
                  overrides: Mapping[str, Any] | None = None,
                  cases: Sequence[Case] | None = None) -> "Scenario":
        """The scenario of a case (``overrides``: case data given on the command line;
        ``cases``: the automaton's cases, to find the case's line in ``file``)."""
        data = {**case.data, **(overrides or {})}
        place = case_place(case, cases, file)
        d = load(CaseData, data, place)
        mode = d.rov_mode or ("surge" if d.rov_surge > 0 else "hold")
        try:
            motion = ROVMotion(mode=mode, surge=d.rov_surge, heading=d.rov_heading)
        except ValueError as exc:
            raise place.error(str(exc), "rov_mode",
                              "rov_mode is one of hold, surge, heading") from None
        change = None
        if d.current_change is not None:
            ch = d.current_change
            change = (ch.time, ch.ramp, np.array(ch.current, dtype=float))
        return cls(np.array(d.auv_position, dtype=float), np.array(d.auv_attitude, dtype=float),
                   d.surge, d.final_surge, d.rov_surge, np.array(d.current, dtype=float), motion,
                   d.surge if d.initial_surge is None else d.initial_surge, change)

    def rov_frame_current(self) -> np.ndarray:
        """The current in the ROV's initial body frame (the plan's frame)."""
        return J1([0.0, 0.0, self.rov_motion.start_heading]).T @ self.current


@dataclass
class _Memory:
    maneuver: Any = None
    done: bool = False
    signals: dict = field(default_factory=dict)
    inputs: np.ndarray = field(default_factory=lambda: np.zeros(8))


_AUTOPILOTS: dict[LAUV, LAUVAutopilot] = {}
_PLANTS: dict[Plant, Plant] = {}


def _shared(plant: Plant) -> Plant:
    """One plant per vehicle pair in a process, so its CasADi functions are built once."""
    if plant not in _PLANTS:
        if len(_PLANTS) >= 16:
            _PLANTS.clear()
        _PLANTS[plant] = plant
    return _PLANTS[plant]


def _autopilot(lauv: LAUV) -> LAUVAutopilot:
    """The autopilots of a vehicle, shared by the runs of a process (their designs at each
    scheduled speed are computed once, not once per run)."""
    if lauv not in _AUTOPILOTS:
        if len(_AUTOPILOTS) >= 16:      # perturbed vehicles of a search: keep a few
            _AUTOPILOTS.clear()
        _AUTOPILOTS[lauv] = LAUVAutopilot(lauv)
    return _AUTOPILOTS[lauv]


class DockingSystem:
    """LAUV + ROV + maneuvers as the continuous side of a docking supervisor."""

    state_names = tuple(
        [f"auv_{n}" for n in ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")]
        + [f"rov_{n}" for n in ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q",
                                "r")])

    def __init__(self, automaton: Automaton, *, tube: TubeView | None = None,
                 lauv: LAUV | None = None,
                 rov: ROV | None = None, sample_time: float = 0.05, substeps: int = 4,
                 overrides: Mapping[str, Any] | None = None,
                 compiled: bool | None = None) -> None:
        self.automaton = automaton
        self.settings = DockSettings.from_metadata(automaton.metadata, automaton.source)
        self.settings.check_modes(automaton)
        self.tube = tube
        self.lauv = lauv or LAUV()
        self.rov = rov or ROV()
        self.sample_time = float(sample_time)
        self.plant = _shared(Plant(self.lauv, self.rov, substeps))
        self.autopilot = _autopilot(self.lauv)
        self.overrides = dict(overrides or {})
        self.robustness_aliases = {
            "in_safety_zone": "safety_radius - dist_rov",
            "inside_brs": "brs_margin",
            "latched": "latch_margin",
            "zone_allowed": "exempt_margin",
            "in_final_approach": "exempt_margin",
        }
        self._mem = _Memory()
        # beyond this distance from the dock no state is in the tube: the query is skipped
        self._tube_reach = tube.reach_radius if tube is not None else 0.0
        self._tube_first: int | None = None   # the candidate that certified the last query
        self._mode_flags: dict[str, tuple[float, bool, bool, bool]] = {}   # _mode_flags()
        self.scenario: Scenario | None = None
        self.plan: MotionPlan | None = None
        self._roundabout: RoundaboutParams | None = None   # per case (_roundabout_params)
        # the start-zone predictions: only in the modes that read them (properties: in all);
        # a guard on an input event reads them only at the event (the executor then asks
        # :meth:`quantities`, the samples between ask :meth:`sample_quantities`)
        everywhere = property_reads(automaton) & set(PATH_QUANTITIES)
        self._path_reads_everywhere = everywhere
        self._path_reads_at_event, self._path_reads = (
            {mode: (names & set(PATH_QUANTITIES)) | everywhere
             for mode, names in mode_reads(automaton, event_edges=events).items()}
            for events in (True, False))
        # the compiled per-sample path (sim/sample_step.py); None: the reference Python step.
        # By default only for the nominal vehicles: a perturbed model would need its own
        # compiled functions for every run.
        if compiled is None:
            compiled = self.lauv == LAUV() and self.rov == ROV()
        self.compiled = (CompiledSample(self.autopilot, self.plant, self.rov,
                                        self.settings.dock_radius) if compiled else None)
        self.reads = sample_reads(automaton)
        self.deferred_names = DEFERRED_NAMES

    # -- case set-up --------------------------------------------------------------------
    def initial_state(self, case: Case) -> np.ndarray:
        sc = Scenario.from_case(case, self.automaton.source, self.overrides,
                                self.automaton.cases)
        self.scenario = sc
        self._roundabout = None
        self.current = sc.current_model()
        self.rov_controller = ROVController(self.rov, sc.rov_motion)
        p = self.settings.plan
        plan_params = PlanParams(**{**{f.name: getattr(p, f.name) for f in fields(PlanParams)},
                                    "surge": sc.surge - sc.rov_surge,
                                    "final_surge": sc.final_surge - sc.rov_surge})
        cone = self.tube if (self.settings.use_reach_cone and self.tube is not None) else None
        self.plan = plan_docking(plan_params, sc.rov_frame_current(), cone)
        self.cone = cone
        self._mem = _Memory()
        self._holds: list[tuple[float, np.ndarray]] = []   # for sim/docking_rates.py
        eta_auv = np.concatenate([sc.auv_position, sc.auv_attitude])
        nu_auv = np.zeros(6)
        nu_auv[0] = sc.initial_surge
        psi_r = sc.rov_motion.start_heading
        eta_rov = np.array([*sc.rov_motion.start, 0.0, 0.0, psi_r])
        R_rov = J1(eta_rov[3:6])
        v_ground = np.array([sc.rov_surge * math.cos(psi_r), sc.rov_surge * math.sin(psi_r), 0.0]) \
            if sc.rov_motion.mode == "surge" else np.zeros(3)
        nu_rov = np.concatenate([R_rov.T @ (v_ground - sc.current), np.zeros(3)])
        return np.concatenate([eta_auv, nu_auv, eta_rov, nu_rov])

    def _case_values(self) -> dict[str, float]:
        sc = self.scenario
        assert sc is not None and self.plan is not None
        return {"surge": sc.surge, "final_surge": sc.final_surge, "rov_surge": sc.rov_surge,
                "surge_rel": sc.surge - sc.rov_surge,
                "final_surge_rel": sc.final_surge - sc.rov_surge,
                "y_dock": float(self.plan.dock.y)}

    def _params(self, mode: Mode) -> dict[str, Any]:
        values = self._case_values()
        out = {}
        for key, value in mode.flow.params.items():
            if isinstance(value, str) and value.startswith("$"):
                name = value[1:]
                if name not in values:
                    raise InputError(f"unknown case value `{value}`", file=self.automaton.source,
                                     location=f"[[mode]] {mode.name} params `{key}`",
                                     hint="available: " + ", ".join("$" + v for v in values))
                value = values[name]
            out[key] = value
        return out

    # -- protocol -----------------------------------------------------------------------
    def enter_mode(self, mode: Mode, t: float, x: np.ndarray) -> None:
        maneuver = make_maneuver(mode.flow.name, self._params(mode), vehicle=self.lauv)
        maneuver.reset()
        self._mem = _Memory(maneuver=maneuver, inputs=self._mem.inputs)

    def hold(self, mode: Mode, t: float, x: np.ndarray) -> np.ndarray:
        if self.compiled is None:
            return self.reference_hold(mode, t, x)
        mem = self._mem
        cur = self.current(t)
        comp = self.compiled
        f = comp.frames(x, cur, t)
        ctx = ManeuverContext.of_fields(t=float(t), eta_auv=x[AUV_ETA], nu_auv=x[AUV_NU],
                                        eta_rov=x[ROV_ETA], nu_rov=x[ROV_NU], current_earth=cur,
                                        pose=f.pose, velocity=f.velocity,
                                        current_rov=f.current_rov, drift=f.drift,
                                        plan=self.plan, cone=self.cone, tube=self.tube)
        out = mem.maneuver.references(ctx)
        p_d, psi_d, v_d, r_d = self.rov_controller.motion.reference(t)
        e_psi = wrap_angle(psi_d - x[ROV_ETA][5])
        held = comp.control(x, out.references, p_d, v_d, r_d, e_psi, cur)
        mem.done = bool(out.done)
        mem.signals = out.signals
        mem.inputs = held
        self._holds.append((t, held))          # for the inter-sample bounds
        return held

    def reference_hold(self, mode: Mode, t: float, x: np.ndarray) -> np.ndarray:
        """The controller sample in plain Python (numpy): the model the compiled path of
        :meth:`hold` is tested against (``tests/sim/test_sample_step.py``)."""
        mem = self._mem
        cur = self.current(t)
        ctx = ManeuverContext.from_state(t, x, cur, plan=self.plan, cone=self.cone,
                                         tube=self.tube)
        out = mem.maneuver.references(ctx)
        u_auv, sig = self.autopilot.inputs(list(x[AUV_ETA]), list(x[AUV_NU]), out.references)
        u_rov = self.rov_controller.thrust(t, x[ROV_ETA], x[ROV_NU], cur)
        held = np.concatenate([[float(v) for v in u_auv], u_rov])
        mem.done = bool(out.done)
        mem.signals = {**{k: float(v) for k, v in sig.items()},
                       **{k: float(v) for k, v in out.signals.items()}}
        mem.inputs = held
        self._holds.append((t, held))
        return held

    def between_samples(self, trace: Any) -> Any:
        """What is known between the trace samples (sim/docking_rates.py)."""
        from hybridverify.sim.docking_rates import between_samples
        return between_samples(self, trace, self._holds)

    def advance(self, mode: Mode, held: np.ndarray, t: float, x: np.ndarray,
                dt: float) -> np.ndarray:
        if self.compiled is None:
            return self.plant.advance(x, held, self.current, t, dt)
        return self.compiled.advance(x, held, self.current, t, dt)

    def assign(self, x: np.ndarray, name: str, value: float) -> np.ndarray:
        raise InputError(f"the docking system has no resettable continuous variable `{name}`",
                         file=self.automaton.source, hint="reset a discrete variable or timer")

    def _body_distance(self, px: float, py: float, pz: float, dock_radius: float) -> float:
        """Distance from a point to the ROV body: the box x in [0, L], |y| <= W/2, |z| <= H/2
        with the dock, a cylinder of radius ``dock_radius`` along +x, bored through it.
        Negative inside the material."""
        L, W, H = self.rov.size
        radial = math.hypot(py, pz)
        if radial < dock_radius and px <= L:
            if px <= 0.0:   # in front of the entry: the nearest material is the entry's rim
                return math.hypot(px, dock_radius - radial)
            return dock_radius - radial   # inside the dock tube
        dx = max(0.0 - px, 0.0, px - L)
        dy = max(abs(py) - W / 2, 0.0)
        dz = max(abs(pz) - H / 2, 0.0)
        outside = math.sqrt(dx * dx + dy * dy + dz * dz)
        if outside == 0.0:  # inside the box: negative depth of penetration
            outside = -min(px, L - px, W / 2 - abs(py), H / 2 - abs(pz), radial - dock_radius)
        return outside

    def quantities(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, float | bool]:
        return self._quantities(mode, t, x, (), self._path_reads_at_event)

    #: the path predictions (:data:`PATH_QUANTITIES`) are given to the executor as deferred
    #: entries at the samples: computed only when a guard gets to read them
    #: (automata/executor_env.py), their trace columns as if computed at every point
    lazy_quantities = PATH_QUANTITIES + ("inside_brs", "brs_margin")

    def sample_quantities(self, mode: Mode, t: float, x: np.ndarray) -> dict[str, float | bool]:
        """:meth:`quantities` at a trace point of a run, for the executor's guards: the costly
        ones of :data:`~hybridverify.sim.sample_step.DEFERRED` (the tube query, the zone
        classification) only when the mode's guards, resets or invariant read them, else
        placeholders; :meth:`deferred_columns` then gives their columns over the whole trace
        in one vectorised pass, equal to what :meth:`quantities` gives point by point."""
        return self._quantities(mode, t, x, self.reads.get(mode.name, ()), self._path_reads,
                                deferred=True)

    def deferred_columns(self, quantities: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The columns of the deferred quantities over a trace (see :meth:`sample_quantities`)."""
        goal = self.plan.first.xy if self.plan is not None else np.array([-40.0, 0.0])
        return deferred_columns(quantities, self.tube, self._tube_reach, goal,
                                self.settings.safety_radius)

    def _quantities(self, mode: Mode, t: float, x: np.ndarray, defer,
                    path_reads: Mapping[str, frozenset[str]], deferred: bool = False
                    ) -> dict[str, float | bool]:
        s = self.settings
        if self.compiled is not None:
            f = self.compiled.frames(x, self.current(t), t)
            pose = f.pose
            closing = float(f.v_rel[0])
            outside = f.body
        else:
            eta_rov = x[ROV_ETA]
            pose = to_rov_frame(x[AUV_ETA], eta_rov)
            R_rov = J1(eta_rov[3:6])
            R_auv = J1(x[AUV_ETA][3:6])
            v_rel = R_rov.T @ (R_auv @ x[AUV_NU][:3] - R_rov @ x[ROV_NU][:3])
            axis = R_rov.T @ R_auv[:, 0]
            closing = float(v_rel[0])
            # the hull as three points on the body axis (nose, centre, tail), each with its
            # radius
            half = 0.5 * self.lauv.length
            px, py, pz = float(pose[0]), float(pose[1]), float(pose[2])
            outside = min(self._body_distance(px + k * axis[0], py + k * axis[1],
                                              pz + k * axis[2], s.dock_radius)
                          for k in (half, 0.0, -half))
        px, py, pz, _, _, psi_rel = pose.tolist()     # Python floats, as float(pose[i])
        dist_rov = math.hypot(px, py)
        offset = math.hypot(py, pz)
        if "zones" in defer:
            zones = {"in_avoidance_zone": False, "in_los_zone": False}
        else:
            goal = self.plan.first.xy if self.plan is not None else np.array([-40.0, 0.0])
            zones = zone_flags(pose[:2], goal, s.safety_radius)
        tube_entries: dict[str, Deferred] | None = None
        if "tube" in defer:
            inside, margin = False, math.nan
        elif deferred and self.tube is not None and dist_rov <= self._tube_reach:
            inside, margin = False, math.nan      # (keys dropped below: entries instead)
            tube_entries = self._tube_entries(np.array([px, py, psi_rel, x[AUV_NU][5]]))
        elif self.tube is not None and dist_rov <= self._tube_reach:
            inside, margin = self.tube.inside(np.array([px, py, psi_rel, x[AUV_NU][5]]))
        elif self.tube is not None:   # beyond any state the tube can contain: skip the query
            inside, margin = False, self._tube_reach - dist_rov
        else:
            inside, margin = False, -1.0
        flags = self._mode_flags.get(mode.name)
        if flags is None:
            flags = self._mode_flags[mode.name] = _mode_flags(s, mode.name)
        accept, latched, zone_allowed, in_final = flags
        if latched:
            latch_margin = min(s.dock_radius - offset, accept - abs(psi_rel),
                               closing - s.k_minspeed)
        else:
            latch_margin = -math.sqrt(px * px + offset * offset) - 1e-3
        inputs = self._mem.inputs
        q: dict[str, float | bool] = {
            "x_rel": px, "y_rel": py, "z_rel": pz, "psi_rel": psi_rel,
            "r": float(x[AUV_NU][5]),
            "dist_dock": math.sqrt(px * px + py * py + pz * pz), "dist_rov": dist_rov,
            "dock_offset": offset, "closing_speed": closing,
            "body_clearance": outside - s.auv_radius,
            "in_safety_zone": dist_rov < s.safety_radius,
            "in_avoidance_zone": bool(zones["in_avoidance_zone"]),
            "in_los_zone": bool(zones["in_los_zone"]),
            "inside_brs": bool(inside), "brs_margin": float(margin),
            "maneuver_done": self._mem.done,
            "in_final_approach": in_final,
            "zone_allowed": zone_allowed,
            "exempt_margin": 1e3 if zone_allowed else -1e3,
            "latched": latched, "latch_margin": float(latch_margin),
            "dock_radius": s.dock_radius, "accept_angle": accept, "k_minspeed": s.k_minspeed,
            "safety_radius": s.safety_radius,
            "X_prop": float(inputs[0]), "delta_R": float(inputs[1]),
            "delta_S": float(inputs[2]),
        }
        entries = self._start_zone_entries(x, pose, s.safety_radius,
                                           path_reads.get(mode.name, self._path_reads_everywhere))
        if deferred:
            del q["inside_brs"], q["brs_margin"]
            if "tube" not in defer:
                entries.update(tube_entries or {"inside_brs": Deferred.known(bool(inside)),
                                                "brs_margin": Deferred.known(float(margin))})
            return SampleQuantities(q, entries)
        q.update(dict.fromkeys(PATH_QUANTITIES))
        q.update({name: entry() for name, entry in entries.items()})
        return q

    def _tube_entries(self, state: np.ndarray) -> dict[str, Deferred]:
        """``inside_brs`` and ``brs_margin`` of one state as deferred entries: the margin by
        the tube's query, the decision alone by its cheaper form when the tube has one
        (``decide_inside``, the same decision; the candidate that certified the last sample
        is tried first)."""
        tube = self.tube
        margin = Deferred(lambda: float(tube.inside(state)[1]))
        decide = getattr(tube, "decide_inside", None)

        def inside() -> bool:
            if margin.done or decide is None:
                return bool(margin() > 0)
            decided, self._tube_first = decide(state, self._tube_first)
            return bool(decided)
        return {"inside_brs": Deferred(inside), "brs_margin": margin}

    def _start_zone_entries(self, x: np.ndarray, pose: np.ndarray, safety_radius: float,
                            reads: frozenset[str]) -> dict[str, Deferred]:
        """The clearances to D of the full-rudder turns and of the predicted LOS path, those
        in ``reads`` (what a guard or property of the mode reads; the others are None: each
        costs a prediction), as deferred entries (each computed on its first call)."""
        if not reads or self.plan is None:
            return {}
        out: dict[str, Deferred] = {}
        u = float(x[AUV_NU][0])
        psi = float(pose[5])
        position = (float(pose[0]), float(pose[1]))
        drift = -x[ROV_NU][:2]   # the water past the ROV, in ROV axes (docs/maneuvers.md)
        for name, side in (("turn_clearance_port", PORT), ("turn_clearance_starboard", STARBOARD)):
            if name in reads:
                out[name] = Deferred(partial(turning_circle_clearance, position, psi, u, side,
                                             safety_radius, drift=drift))
        if "los_path_clearance" in reads:
            first = self.plan.first
            out["los_path_clearance"] = Deferred(partial(
                los_path_clearance, position, psi, u, first.xy,
                first.surge if first.surge is not None else u, drift, safety_radius,
                max_surge=self.lauv.max_speed))
        if "roundabout_path_clearance" in reads:
            first = self.plan.first
            out["roundabout_path_clearance"] = Deferred(partial(
                roundabout_path_clearance, position, psi, u, first.xy, drift,
                self._roundabout_params(),
                los_speed=first.surge if first.surge is not None else u,
                max_surge=self.lauv.max_speed))
        return out

    def _roundabout_params(self) -> RoundaboutParams:
        """The parameters of the automaton's roundabout mode (the first whose maneuver is
        ``roundabout``), for ``roundabout_path_clearance``; made once per case."""
        if self._roundabout is not None:
            return self._roundabout
        for mode in self.automaton.modes:
            if getattr(mode.flow, "name", None) == "roundabout":
                self._roundabout = RoundaboutParams(**self._params(mode))
                return self._roundabout
        raise InputError("`roundabout_path_clearance` predicts the roundabout, and no mode "
                         "flies it", file=self.automaton.source,
                         hint="add a mode with maneuver = \"roundabout\", or drop the guard")


def _mode_flags(s: DockSettings, mode: str) -> tuple[float, bool, bool, bool]:
    """(acceptance angle in rad, latched, zone allowed, in the final approach) of a mode: what
    the quantities of its samples read from the settings (made once per mode)."""
    latched = mode in s.docked_modes
    zone_allowed = mode in s.zone_allowed_modes or mode in s.final_approach_modes or latched
    return math.radians(s.accept_angle_deg), latched, zone_allowed, mode in s.final_approach_modes


CASE_VALUES = ("surge", "final_surge", "rov_surge", "surge_rel", "final_surge_rel", "y_dock")


def validate_maneuver_params(automaton: Automaton) -> None:
    """Every mode's maneuver parameters are valid (InputError naming file and mode).

    ``"$name"`` placeholders must name a case value; they are checked with a stand-in number.
    """
    from hybridverify.errors import did_you_mean
    for index, mode in enumerate(automaton.modes):   # in file order (the loader keeps it)
        flow = mode.flow
        if not hasattr(flow, "params") or flow.name not in PARAMS:
            continue
        if f"mode:{mode.name}" in (automaton.locations or {}):   # read from a file
            place = Place(file=automaton.source).element("mode", index, mode.name).child("params")
        else:
            place = Place(fixed=f"[[mode]] {mode.name} params")
        raw = {}
        for key, value in flow.params.items():
            if isinstance(value, str) and value.startswith("$"):
                if value[1:] not in CASE_VALUES:
                    raise place.error(f"unknown case value `{value}` for `{key}`", key,
                                      did_you_mean(value[1:], CASE_VALUES) or
                                      "available: " + ", ".join("$" + v for v in CASE_VALUES))
                value = 1.0
            raw[key] = value
        load(PARAMS[flow.name], raw, place, what=f"parameters of maneuver `{flow.name}`")


def loader_registry() -> tuple[dict[str, type], dict[str, Quantity], Any]:
    """The maneuvers and quantities a docking problem file may name, and the builder of its
    ``[envelope]`` table (:mod:`hybridverify.sim.docking_envelope`), for the loader."""
    from hybridverify.sim.docking_envelope import build_docking_envelope
    return dict(PARAMS), dict(DOCKING_QUANTITIES), build_docking_envelope
