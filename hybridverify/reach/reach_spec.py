"""Reach specs: the problem (model data) apart from the solver options, validated on load.

Syntax:   spec = load_spec("docking") | load_spec("path/to/file.toml"); spec.with_overrides(...)
File:     TOML with the tables below, declared with hybridverify.schema (ReachFile; the
          spec dataclasses check themselves, so overrides get the same checks); unknown keys
          are errors with the close match suggested, NaN, infinite, negative or inverted
          bounds are errors (InputError at file, table, key and line; CLI exit 2).

    name = "docking"                      # optional, defaults to the file stem
    description = "..."                   # optional
    [model]                               # the dynamics reference (5.5)-(5.8)
    dynamics = "lauv-yaw"                 # or "kinematic" (3 states, turn rate as the control)
                                          #   or "lauv-sway" ([x, y, psi, v, r], sway a state)
    surge = 1.0                           # U, m/s relative to the water
    rov_surge = 0.3                       # u_rov, m/s over ground along the ROV x axis
    rudder_limit_deg = 20.0               # optional; default and maximum: LAUV().fin_limit
    turn_rate_limit = 0.1                 # optional, "kinematic" only (rad/s); default: the
                                          #   steady turn rate of (5.8) at the rudder limit
    sway_limit = 0.1                      # optional, "lauv-sway" only: the operating box
    yaw_rate_limit = 0.3                  #   |v| <= (m/s), |r| <= (rad/s) its channel
                                          #   bounds are taken over (checked on every box)
    [current]                             # nominal + adversarial deviation, ROV frame
    nominal = [0.0, 0.0]                  # [ucx, vcy], m/s
    bound = [0.1, 0.1]                    # half-widths [bx, by] of the box (m/s), or
    # box = [[-0.1, 0.1], [-0.05, 0.1]]   #   an explicit box [[lo, hi], [lo, hi]], or
    # shape = "ball" with bound = [b, b]  #   the disk |dv| <= b
    [target]                              # d = sqrt(x^2 + y^2 + k psi^2) <= radius (5.10)
    k = 0.3
    radius = 0.5
    [horizon]
    T = 5.0                               # s
    semantics = "by"                      # "by" (reach tube, default) or "at" (fixed time)
    [mismatch]                            # optional: residual of the vehicle against
    x = 0.02                              #   (5.5) m/s, (5.6) m/s and (5.8) rad/s^2 (or (5.7),
    y = 0.05                              #   rad/s, for "kinematic"), measured by
    yaw = 0.01                            #   check/conformance.py (a bound MEASURED, not proved)
    # sway = 0.01                         #   "lauv-sway" only: the sway row, m/s^2
    safety_factor = 1.5                   #   times the largest residual seen
    [hold]                                # optional: the law sampled and held (zero-order hold)
    period = 0.05                         # s, the control period
    rudder_step_deg = 1.0                 # declared |delta_k - delta(t)|, checked on the boxes
    [options]                             # how, not what: see ReachOptions
    [library]                             # optional (how): a cached library of certified
    x = [-3.6, 0.6]                       #   cells over these ranges (funnels.py, library.py);
    y = [-1.4, 1.4]                       #   absent: no library, the tube as before
    psi = [-0.6, 0.6]
    r = [-0.1, 0.1]
    cells = [21, 14, 12, 4]
    pole_scales = [0.25, 0.4, 0.6, 1.0]
    transfer_times = [3.0, 5.0, 7.0, 10.0]
    proposals = 2
    prefix_levels = [1.0, -1.0]           # optional: saturating prefixes (prefix.py), rudder
    prefix_durations = [0.1, 0.3, 1.0]    #   levels x durations (s, whole options.step);
    prefix_proposals = 2                  #   () levels = none, the library as before

References: thesis sections 2.3.2.4, 5.4.2; docs/reach.md (model data is kept apart from solver
options, as CORA does).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hybridverify.data_files import builtin_data_files, resolve_data_file
from hybridverify.errors import InputError
from hybridverify.schema import (FieldError, Place, box, choice, construct, flag, integer, load,
                                 number, parse_toml, range_pair, read_toml, string, table,
                                 validate_fields, vector)
from hybridverify.source_map import SourceMap
from hybridverify.reach.strategy import COS_PSI_CLIP, MAX_HEADING_LIMIT_DEG
from hybridverify.vehicles import LAUV

SEMANTICS = ("at", "by")
DYNAMICS = ("lauv-yaw", "kinematic", "lauv-sway")
#: chain order of the strategy of each model kind
CHAIN_ORDER = {"lauv-yaw": 3, "kinematic": 2, "lauv-sway": 3}


@dataclass(frozen=True)
class ModelSpec:
    """The dynamics reference of a reach problem (the file's ``[model]`` table)."""

    dynamics: str = choice("lauv-yaw", DYNAMICS, what="dynamics")
    surge: float = number(1.0, gt=0.0, doc="U, m/s relative to the water")
    rov_surge: float = number(0.3, doc="u_rov, m/s over ground along the ROV x axis")
    rudder_limit: float | None = number(None, optional=True, gt=0.0, what="rudder limit",
                                        key="rudder_limit_deg", convert=math.radians,
                                        doc="rad (the file gives degrees); None: fin limit")
    turn_rate_limit: float | None = number(None, optional=True, gt=0.0,
                                           doc='rad/s, "kinematic" only')
    sway_limit: float | None = number(None, optional=True, gt=0.0, le=1.0,
                                      doc='m/s, "lauv-sway" only: operating box |v|')
    yaw_rate_limit: float | None = number(None, optional=True, gt=0.0, le=1.0,
                                          doc='rad/s, "lauv-sway" only: operating box |r|')

    def __post_init__(self) -> None:
        validate_fields(self)
        for key in ("sway_limit", "yaw_rate_limit"):
            if getattr(self, key) is not None and self.dynamics != "lauv-sway":
                raise FieldError(f"{key} applies to the lauv-sway model only", key=key,
                                 hint=f'remove {key} or set dynamics = "lauv-sway"')
        fin_limit = LAUV().fin_limit
        if self.rudder_limit is not None and not self.rudder_limit <= fin_limit + 1e-12:
            raise FieldError(f"rudder limit must be in (0, {math.degrees(fin_limit):g}] deg",
                             key="rudder_limit", hint="the vehicle's fin limit is the maximum")
        if self.turn_rate_limit is not None and self.dynamics != "kinematic":
            raise FieldError("turn_rate_limit applies to the kinematic model only",
                             key="turn_rate_limit")


@dataclass(frozen=True)
class CurrentSpec:
    """Nominal current plus the adversarial set (box half-widths, or a disk)."""

    nominal: tuple[float, float] = vector((0.0, 0.0), 2, doc="[ucx, vcy], m/s")
    bound: tuple[float, float] = vector((0.1, 0.1), 2, doc="half-widths [bx, by], m/s")
    shape: str = choice("box", ("box", "ball"), what="current shape")

    def __post_init__(self) -> None:
        validate_fields(self)
        if any(b < 0 for b in self.bound):
            raise FieldError(f"current bound {list(self.bound)} is inverted (negative "
                             "half-width)", key="bound", hint="half-widths must be >= 0")
        if self.shape == "ball" and self.bound[0] != self.bound[1]:
            raise FieldError("a ball current bound needs equal entries [b, b]", key="bound")


@dataclass(frozen=True)
class MismatchSpec:
    """Declared bounds of the vehicle's residual against the reach model, per channel (the
    file's ``[mismatch]`` table; the channels of each model kind: dynamics.MISMATCH_CHANNELS).
    They are measured (check/conformance.py), not proved; the tube is proved given them
    (docs/reach.md, "Model mismatch")."""

    x: float = number(0.0, ge=0.0, doc="(5.5) residual, m/s")
    y: float = number(0.0, ge=0.0, doc="(5.6) residual, m/s")
    yaw: float = number(0.0, ge=0.0, doc="(5.8) residual, rad/s^2 ((5.7), rad/s, kinematic)")
    sway: float | None = number(None, optional=True, ge=0.0,
                                doc='sway row residual, m/s^2 ("lauv-sway" only)')
    safety_factor: float = number(1.0, ge=1.0, doc="measured maximum times this")
    measured_by: str = string("", doc="how the bounds were obtained (one line)")

    def __post_init__(self) -> None:
        validate_fields(self)

    def bounds(self, kind: str = "lauv-yaw") -> tuple[float, ...]:
        """The bounds in the channel order of the model kind (dynamics.MISMATCH_CHANNELS)."""
        if kind == "lauv-sway":
            return (float(self.x), float(self.y), float(self.sway or 0.0), float(self.yaw))
        return (float(self.x), float(self.y), float(self.yaw))


@dataclass(frozen=True)
class HoldSpec:
    """The law as the vehicle runs it: sampled every ``period`` and held (the file's
    ``[hold]``); ``rudder_step`` is the declared bound of |delta_k - delta(t)| that the
    certificate checks on every node box (membership.py, step 6)."""

    period: float = number(0.05, gt=0.0, le=0.1, doc="control period (s)")
    rudder_step: float = number(math.radians(1.0), gt=0.0, key="rudder_step_deg",
                                convert=math.radians, what="rudder step",
                                doc="rad (the file gives degrees)")

    def __post_init__(self) -> None:
        validate_fields(self)

    @property
    def control_step(self) -> float:
        return float(self.rudder_step)


@dataclass(frozen=True)
class TargetSpec:
    """The target set d <= radius of (5.10)."""

    k: float = number(0.3, ge=0.0)
    radius: float = number(0.5, gt=0.0)

    def __post_init__(self) -> None:
        validate_fields(self)


@dataclass(frozen=True)
class ReachOptions:
    """Solver options (how the tube is computed); none of them changes the problem."""

    step: float = number(0.1, gt=0.0, le=1.0, doc="enclosure node step (s)")
    strategy_poles: tuple[float, ...] = vector((), doc="() = strategy.default_poles(dynamics)")
    transfer_times: tuple[float, ...] = vector((3.0, 5.0, 7.0, 10.0, 14.0), gt=0.0,
                                               doc="reference candidates (s)")
    heading_limit_deg: float = number(75.0, ge=5.0, lt=90.0,
                                      doc="validity of the chain coordinates")
    slice_times: tuple[float, ...] = vector((), doc="() = 6 times from -T to 0")
    slice_psi: float = number(0.0, doc="rad, the (x, y) slices are taken at this psi")
    slice_r: float = number(0.0, doc="rad/s, and this r")
    slice_v: float | None = number(None, optional=True,
                                   doc='m/s, and this sway v ("lauv-sway" only; default 0)')
    slice_grid: tuple[int, int] = vector((61, 61), 2, integers=True, ge=3, le=1001,
                                         doc="(nx, ny) points of each slice")
    ocp_intervals: int = integer(20, ge=4, le=200,
                                 doc="multiple-shooting intervals of the OCP solves")
    ocp_points: int = integer(9, ge=0, le=60, doc="x positions of the boundary solves")
    ocp: bool = flag(True, doc="compute the optimal-control boundary")

    def __post_init__(self) -> None:
        validate_fields(self)
        # one clip of cos psi in the law and its certifier (strategy.COS_PSI_CLIP): a limit
        # beyond acos(clip) would certify headings where the flown law is clipped
        if not math.cos(math.radians(self.heading_limit_deg)) >= COS_PSI_CLIP:
            most = math.floor(MAX_HEADING_LIMIT_DEG * 1e4) / 1e4
            raise FieldError(f"heading_limit_deg must be at most {most:g} deg, got "
                             f"{self.heading_limit_deg:g}", key="heading_limit_deg",
                             hint=f"set heading_limit_deg <= {most:g}: the steering law clips "
                                  f"cos psi at {COS_PSI_CLIP:g} (strategy.COS_PSI_CLIP)")


@dataclass(frozen=True)
class LibrarySpec:
    """A library of certified cells (the file's optional ``[library]`` table; docs/reach.md,
    "A library of certified cells"): a grid over (x, y, psi, r) and the funnel family whose
    candidates the search proposes per cell (funnels.py, library.py).  How, not what: it only
    adds certified states (the union with the pointwise certificate)."""

    x: tuple[float, float] = range_pair((-3.6, 0.6), doc="m, the x range of the cells")
    y: tuple[float, float] = range_pair((-1.4, 1.4), doc="m")
    psi: tuple[float, float] = range_pair((-0.6, 0.6), gt=-1.5, lt=1.5, doc="rad")
    r: tuple[float, float] = range_pair((-0.1, 0.1), doc="rad/s (ignored by kinematic)")
    cells: tuple[int, int, int, int] = vector((21, 14, 12, 4), 4, integers=True, ge=1, le=400,
                                              doc="cells per axis (x, y, psi, r)")
    pole_scales: tuple[float, ...] = vector((0.25, 0.4, 0.6, 1.0), gt=0.0, le=10.0,
                                            doc="pole sets: scale * the strategy poles")
    transfer_times: tuple[float, ...] = vector((3.0, 5.0, 7.0, 10.0), gt=0.0,
                                               doc="reference candidates (s)")
    proposals: int = integer(2, ge=1, le=8,
                             doc="candidates the search proposes per cell, time, semantics")
    prefix_levels: tuple[float, ...] = vector((), ge=-1.0, le=1.0,
                                              doc="saturating prefixes (prefix.py): rudder "
                                                  "levels, fractions of the limit; () = none")
    prefix_durations: tuple[float, ...] = vector((0.3, 0.6, 1.0, 1.5, 2.0), gt=0.0,
                                                 doc="prefix durations (s), whole node steps")
    prefix_proposals: int = integer(2, ge=1, le=8,
                                    doc="prefixed candidates proposed per cell, time, "
                                        "semantics")

    def __post_init__(self) -> None:
        validate_fields(self)
        if any(v == 0.0 for v in self.prefix_levels):
            raise FieldError("prefix_levels must be nonzero fractions of the rudder limit",
                             key="prefix_levels", hint="e.g. prefix_levels = [1.0, -1.0]")
        if len(self.prefix_levels) > 8 or len(self.prefix_durations) > 12:
            raise FieldError("at most 8 prefix_levels and 12 prefix_durations",
                             key="prefix_levels", hint="fewer prefixes")
        if self.prefix_levels and not self.prefix_durations:
            raise FieldError("prefix_durations needs at least one duration",
                             key="prefix_durations")
        if not self.pole_scales:
            raise FieldError("pole_scales needs at least one scale", key="pole_scales")
        for key in ("x", "y", "psi", "r"):
            lo, hi = getattr(self, key)
            if not hi > lo:
                raise FieldError(f"library {key} range must have lo < hi", key=key)
        if math.prod(self.cells) > 200_000:
            raise FieldError(f"library cells {list(self.cells)} give more than 200000 cells",
                             key="cells", hint="fewer cells per axis")


@dataclass(frozen=True)
class ReachSpec:
    """A reach problem: model data plus options (frozen; use ``with_overrides``)."""

    name: str
    model: ModelSpec = table(ModelSpec)
    current: CurrentSpec = table(CurrentSpec)
    target: TargetSpec = table(TargetSpec)
    horizon: float = number(5.0, gt=0.0, le=60.0, doc="T (s)")
    semantics: str = choice("by", SEMANTICS, what="semantics")
    options: ReachOptions = table(ReachOptions)
    description: str = ""
    source: str | None = None
    mismatch: MismatchSpec | None = table(MismatchSpec, optional=True)
    hold: HoldSpec | None = table(HoldSpec, optional=True)
    library: LibrarySpec | None = table(LibrarySpec, optional=True)

    def __post_init__(self) -> None:
        validate_fields(self)
        o = self.options
        if self.horizon / o.step > 2000:
            raise FieldError(f"options.step must be in (0, 1] s with at most 2000 steps, got "
                             f"{o.step}", key="step")
        order = CHAIN_ORDER[self.model.dynamics]
        if o.strategy_poles and (len(o.strategy_poles) != order
                                 or any(p >= 0 for p in o.strategy_poles)):
            raise FieldError(f"strategy_poles needs {order} negative numbers for "
                             f"{self.model.dynamics}", key="strategy_poles")
        if o.slice_v is not None and self.model.dynamics != "lauv-sway":
            raise FieldError("slice_v applies to the lauv-sway model only", key="slice_v",
                             hint='remove slice_v or set dynamics = "lauv-sway"')
        if (self.mismatch is not None and self.mismatch.sway is not None
                and self.model.dynamics != "lauv-sway"):
            raise FieldError(f"[mismatch] key sway is a channel of the lauv-sway model only "
                             f"(the {self.model.dynamics} channels are x, y, yaw)",
                             key="mismatch_sway",
                             hint='remove sway, or set dynamics = "lauv-sway"')
        if self.hold is not None:
            if self.model.dynamics not in ("lauv-yaw", "lauv-sway"):
                raise FieldError("[hold] is implemented for the lauv-yaw and lauv-sway models "
                                 "only", key="hold",
                                 hint="remove [hold] or use dynamics = \"lauv-yaw\"")
            k = o.step / self.hold.period
            if abs(k - round(k)) > 1e-9 or any(
                    abs(t / self.hold.period - round(t / self.hold.period)) > 1e-9
                    for t in o.transfer_times):
                raise FieldError(f"hold period {self.hold.period:g} s must divide options.step "
                                 "and every transfer time", key="period",
                                 hint="the reference ends at a sample (membership.py, step 6)")
        lib = self.library
        if lib is not None:
            if self.model.dynamics != "lauv-yaw":
                raise FieldError("[library] is implemented for the lauv-yaw model only",
                                 key="library",
                                 hint="remove [library] or use dynamics = \"lauv-yaw\"")
            if max(abs(v) for v in lib.psi) >= math.radians(o.heading_limit_deg):
                raise FieldError("library psi range must lie inside the heading limit "
                                 f"+/-{o.heading_limit_deg:g} deg", key="library_psi")
            for t in lib.prefix_durations if lib.prefix_levels else ():
                if abs(t / o.step - round(t / o.step)) > 1e-9 or not t < self.horizon:
                    raise FieldError(f"library prefix duration {t:g} s must be a whole number "
                                     f"of options.step ({o.step:g} s) below T = "
                                     f"{self.horizon:g} s", key="library_prefix_durations",
                                     hint="the handover falls on a node and a sample "
                                          "(prefix.py)")
            if self.hold is not None and any(
                    abs(t / self.hold.period - round(t / self.hold.period)) > 1e-9
                    for t in lib.transfer_times):
                raise FieldError(f"hold period {self.hold.period:g} s must divide every "
                                 "library transfer time", key="library_transfer_times",
                                 hint="the reference ends at a sample (membership.py, step 6)")
        if any(not (-self.horizon - 1e-9 <= s <= 0) for s in o.slice_times):
            raise FieldError(f"slice_times must lie in [-T, 0] = [{-self.horizon:g}, 0]",
                             key="slice_times")

    def problem_dict(self) -> dict[str, Any]:
        """The model data (what), as plain JSON types."""
        d = {"model": _without_unset(dataclasses.asdict(self.model), _SWAY_KEYS),
             "current": dataclasses.asdict(self.current),
             "target": dataclasses.asdict(self.target),
             "horizon": self.horizon, "semantics": self.semantics}
        # absent tables are absent here too: a pure reduced-model spec keeps its digest
        if self.mismatch is not None:
            d["mismatch"] = _without_unset(dataclasses.asdict(self.mismatch), ("sway",))
        if self.hold is not None:
            d["hold"] = dataclasses.asdict(self.hold)
        return d

    def how_dict(self) -> dict[str, Any]:
        """The solver options (how), with the [library] table only when there is one (so a
        spec without it keeps its digest)."""
        d = {"options": _without_unset(dataclasses.asdict(self.options), ("slice_v",))}
        if self.library is not None:
            lib = dataclasses.asdict(self.library)
            if not self.library.prefix_levels:
                # no prefixes: the table's digest is the one it had before prefixes existed
                lib = {k: v for k, v in lib.items() if not k.startswith("prefix_")}
            d["library"] = lib
        return d

    def to_dict(self) -> dict[str, Any]:
        d = {"name": self.name, "description": self.description, **self.problem_dict(),
             **self.how_dict()}
        return json.loads(json.dumps(d))

    def digest(self) -> str:
        """sha256 of the problem, the options and the vehicle parameters (cache key)."""
        from hybridverify import __version__
        payload = {"problem": self.problem_dict(), **self.how_dict(),
                   "lauv": LAUV().parameters(), "version": __version__, "format": 1}
        text = json.dumps(payload, sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()

    @staticmethod
    def from_dict(d: dict[str, Any]) -> "ReachSpec":
        """Inverse of ``to_dict`` (validated again)."""
        model = dict(d["model"])
        opts = {k: tuple(v) if isinstance(v, list) else v for k, v in d["options"].items()}
        spec = ReachSpec(name=d["name"], description=d.get("description", ""),
                         model=ModelSpec(**model),
                         current=CurrentSpec(nominal=tuple(d["current"]["nominal"]),
                                             bound=tuple(d["current"]["bound"]),
                                             shape=d["current"]["shape"]),
                         target=TargetSpec(**d["target"]), horizon=d["horizon"],
                         semantics=d["semantics"], options=ReachOptions(**opts),
                         mismatch=MismatchSpec(**d["mismatch"]) if d.get("mismatch") else None,
                         hold=HoldSpec(**d["hold"]) if d.get("hold") else None,
                         library=_library_from_dict(d.get("library")))
        return spec

    def with_overrides(self, *, semantics: str | None = None,
                       current_nominal: tuple[float, float] | None = None,
                       current_bound: tuple[float, float] | None = None,
                       horizon: float | None = None, rov_surge: float | None = None,
                       k: float | None = None, radius: float | None = None,
                       surge: float | None = None) -> "ReachSpec":
        """A validated copy with the given problem values replaced (CLI overrides)."""
        try:
            return self._replaced(semantics, current_nominal, current_bound, horizon,
                                  rov_surge, k, radius, surge)
        except (FieldError, TypeError) as exc:
            raise InputError(getattr(exc, "message", str(exc)), file=self.source,
                             location="override", hint=getattr(exc, "hint", None)) from None

    def _replaced(self, semantics: str | None, current_nominal: Any, current_bound: Any,
                  horizon: float | None, rov_surge: float | None, k: float | None,
                  radius: float | None, surge: float | None) -> "ReachSpec":
        spec = self
        if semantics is not None:
            spec = dataclasses.replace(spec, semantics=semantics)
        cur = spec.current
        if current_nominal is not None:
            cur = dataclasses.replace(cur, nominal=tuple(float(v) for v in current_nominal))
        if current_bound is not None:
            cur = dataclasses.replace(cur, bound=tuple(float(v) for v in current_bound))
        spec = dataclasses.replace(spec, current=cur)
        if horizon is not None:
            spec = dataclasses.replace(spec, horizon=float(horizon))
        mod = spec.model
        if rov_surge is not None:
            mod = dataclasses.replace(mod, rov_surge=float(rov_surge))
        if surge is not None:
            mod = dataclasses.replace(mod, surge=float(surge))
        spec = dataclasses.replace(spec, model=mod)
        tgt = spec.target
        if k is not None:
            tgt = dataclasses.replace(tgt, k=float(k))
        if radius is not None:
            tgt = dataclasses.replace(tgt, radius=float(radius))
        return dataclasses.replace(spec, target=tgt)


#: the keys of the lauv-sway model: left out of the problem dict when unset, so that the
#: specs of the other kinds keep their digests
_SWAY_KEYS = ("sway_limit", "yaw_rate_limit")


def _without_unset(d: dict[str, Any], keys: tuple[str, ...]) -> dict[str, Any]:
    return {k: v for k, v in d.items() if not (k in keys and v is None)}


def _library_from_dict(d: Any) -> LibrarySpec | None:
    if not d:
        return None
    return LibrarySpec(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


# -- the file --------------------------------------------------------------------------------
@dataclass(frozen=True, kw_only=True)
class CurrentTable:
    """The file's ``[current]``: ``bound`` half-widths, or an explicit ``box``."""

    nominal: tuple[float, float] = vector((0.0, 0.0), 2)
    bound: tuple[float, float] | None = vector(None, 2, optional=True)
    box: tuple[tuple[float, float], tuple[float, float]] | None = box(None, 2, optional=True)
    shape: str = string("box")

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.box is not None and self.bound is not None:
            raise FieldError("give either `bound` or `box`, not both")

    def spec(self) -> dict[str, Any]:
        """CurrentSpec's values: an asymmetric box is its centre (added to the nominal) plus
        a symmetric box."""
        if self.box is None:
            return {"nominal": self.nominal, "bound": self.bound or (0.1, 0.1),
                    "shape": self.shape}
        (xl, xh), (yl, yh) = self.box
        return {"nominal": (self.nominal[0] + 0.5 * (xl + xh), self.nominal[1] + 0.5 * (yl + yh)),
                "bound": (0.5 * (xh - xl), 0.5 * (yh - yl)), "shape": self.shape}


@dataclass(frozen=True, kw_only=True)
class HorizonTable:
    """The file's ``[horizon]`` (checked as ReachSpec.horizon and .semantics)."""

    T: float = number(5.0)
    semantics: str = string("by")


@dataclass(frozen=True, kw_only=True)
class ReachFile:
    """A reach spec file, table by table (the module docstring shows the format)."""

    name: str | None = string(None, optional=True)
    description: str = string("")
    model: ModelSpec = table(ModelSpec)
    current: CurrentTable = table(CurrentTable)
    target: TargetSpec = table(TargetSpec)
    horizon: HorizonTable = table(HorizonTable)
    mismatch: MismatchSpec | None = table(MismatchSpec, optional=True)
    hold: HoldSpec | None = table(HoldSpec, optional=True)
    options: ReachOptions = table(ReachOptions)
    library: LibrarySpec | None = table(LibrarySpec, optional=True)


def builtin_names() -> list[str]:
    """Names of the specs shipped in hybridverify/data/reach."""
    return sorted(builtin_data_files("reach spec"))


#: the specs this process has parsed and validated, by (resolved path, SHA-256 of the text
#: parsed): a file read again with the same text gives the same frozen ReachSpec, a changed
#: text misses (docs/simulation.md, "Per-process memos"); least recently used first
_PARSED: dict[tuple[str, str], ReachSpec] = {}
PARSED_SPECS = 16


def load_spec(path_or_name: str | Path) -> ReachSpec:
    """Load and validate a reach spec from a TOML path or a built-in name ("docking").

    The file is read every time; its parse and validation are kept per text digest in a
    process (:data:`_PARSED`), so a run that loads the same spec again gets the same object."""
    path = resolve_data_file(path_or_name, "reach spec").path
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        text = None                  # read_toml below raises the located InputError
    if text is None:
        data, lines = read_toml(path, what="the reach spec")
        return parse_spec(data, file=str(path), default_name=path.stem, lines=lines)
    key = (str(path), hashlib.sha256(text.encode("utf-8")).hexdigest())
    spec = _PARSED.pop(key, None)
    if spec is None:
        # the body of schema.read_toml, on the text just hashed (so the key is that of what
        # was parsed, even if the file changes meanwhile)
        data, lines = parse_toml(text, file=str(path)), SourceMap(text)
        spec = parse_spec(data, file=str(path), default_name=path.stem, lines=lines)
    _PARSED[key] = spec
    while len(_PARSED) > PARSED_SPECS:
        del _PARSED[next(iter(_PARSED))]
    return spec


#: Where a ReachSpec field sits in the file: (table, key).
_FILE_PLACE = {"horizon": ("horizon", "T"), "semantics": ("horizon", "semantics"),
               "step": ("options", "step"), "strategy_poles": ("options", "strategy_poles"),
               "slice_times": ("options", "slice_times"), "hold": ("hold", None),
               "slice_v": ("options", "slice_v"),
               "period": ("hold", "period"), "library_psi": ("library", "psi"),
               "library": ("library", None),
               "library_transfer_times": ("library", "transfer_times"),
               "mismatch_sway": ("mismatch", "sway"),
               "library_prefix_durations": ("library", "prefix_durations")}


def parse_spec(data: dict, *, file: str | None = None, default_name: str = "reach",
               lines: Any = None) -> ReachSpec:
    """Build a ReachSpec from parsed TOML, with every check of the module docstring
    (``lines``: the file's :class:`~hybridverify.source_map.SourceMap`)."""
    place = Place(file=file, source=lines)
    f = load(ReachFile, data, place)
    current = construct(CurrentSpec, f.current.spec(), place.child("current"),
                        data.get("current", {}))
    try:
        return ReachSpec(name=f.name if f.name is not None else default_name,
                         description=f.description, model=f.model, current=current,
                         target=f.target, horizon=f.horizon.T, semantics=f.horizon.semantics,
                         options=f.options, source=file, mismatch=f.mismatch, hold=f.hold,
                         library=f.library)
    except FieldError as exc:
        table_name, key = _FILE_PLACE.get(exc.key or "", ("", None))
        at = place.child(table_name) if table_name else place
        raise at.error(exc.message, key, exc.hint) from None
