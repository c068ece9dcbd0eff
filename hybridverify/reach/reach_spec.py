"""Reach specs: the problem (model data) apart from the solver options, validated on load.

Syntax:   spec = load_spec("docking") | load_spec("path/to/file.toml"); spec.with_overrides(...)
File:     TOML with the tables below; unknown keys are errors with the close match suggested,
          NaN, infinite, negative or inverted bounds are errors (InputError, CLI exit 2).

    name = "docking"                      # optional, defaults to the file stem
    description = "..."                   # optional
    [model]                               # the dynamics reference (5.5)-(5.8)
    dynamics = "lauv-yaw"                 # or "kinematic" (3 states, turn rate as the control)
    surge = 1.0                           # U, m/s relative to the water
    rov_surge = 0.3                       # u_rov, m/s over ground along the ROV x axis
    rudder_limit_deg = 20.0               # optional; default and maximum: LAUV().fin_limit
    turn_rate_limit = 0.1                 # optional, "kinematic" only (rad/s); default: the
                                          #   steady turn rate of (5.8) at the rudder limit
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
    [options]                             # how, not what: see ReachOptions

References: thesis sections 2.3.2.4, 5.4.2; docs/reach.md ("Specs keep the model data
... apart from the solver options", as CORA does).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hybridverify.data import builtin_files, looks_like_path
from hybridverify.errors import InputError, check_unknown_keys, did_you_mean
from hybridverify.vehicles import LAUV

SEMANTICS = ("at", "by")
DYNAMICS = ("lauv-yaw", "kinematic")


@dataclass(frozen=True)
class ModelSpec:
    """The dynamics reference of a reach problem."""

    dynamics: str = "lauv-yaw"
    surge: float = 1.0
    rov_surge: float = 0.3
    rudder_limit: float | None = None      # rad; None: the vehicle's fin limit
    turn_rate_limit: float | None = None   # rad/s, "kinematic" only


@dataclass(frozen=True)
class CurrentSpec:
    """Nominal current plus the adversarial set (box half-widths, or a disk)."""

    nominal: tuple[float, float] = (0.0, 0.0)
    bound: tuple[float, float] = (0.1, 0.1)
    shape: str = "box"


@dataclass(frozen=True)
class TargetSpec:
    """The target set d <= radius of (5.10)."""

    k: float = 0.3
    radius: float = 0.5


@dataclass(frozen=True)
class ReachOptions:
    """Solver options (how the tube is computed); none of them changes the problem."""

    step: float = 0.1                          # enclosure node step (s)
    strategy_poles: tuple[float, ...] = ()     # () = strategy.default_poles(dynamics)
    transfer_times: tuple[float, ...] = (3.0, 5.0, 7.0, 10.0, 14.0)  # reference candidates (s)
    heading_limit_deg: float = 75.0            # validity of the chain coordinates
    slice_times: tuple[float, ...] = ()        # () = 6 times from -T to 0
    slice_psi: float = 0.0                     # rad, the (x, y) slices are taken at this psi
    slice_r: float = 0.0                       # rad/s, and this r
    slice_grid: tuple[int, int] = (61, 61)     # (nx, ny) points of each slice
    ocp_intervals: int = 20                    # multiple-shooting intervals of the OCP solves
    ocp_points: int = 9                        # x positions of the boundary solves
    ocp: bool = True                           # compute the optimal-control boundary


@dataclass(frozen=True)
class ReachSpec:
    """A reach problem: model data plus options (frozen; use ``with_overrides``)."""

    name: str
    model: ModelSpec = field(default_factory=ModelSpec)
    current: CurrentSpec = field(default_factory=CurrentSpec)
    target: TargetSpec = field(default_factory=TargetSpec)
    horizon: float = 5.0
    semantics: str = "by"
    options: ReachOptions = field(default_factory=ReachOptions)
    description: str = ""
    source: str | None = None

    def problem_dict(self) -> dict[str, Any]:
        """The model data (what), as plain JSON types."""
        return {"model": dataclasses.asdict(self.model),
                "current": dataclasses.asdict(self.current),
                "target": dataclasses.asdict(self.target),
                "horizon": self.horizon, "semantics": self.semantics}

    def to_dict(self) -> dict[str, Any]:
        d = {"name": self.name, "description": self.description, **self.problem_dict(),
             "options": dataclasses.asdict(self.options)}
        return json.loads(json.dumps(d))

    def digest(self) -> str:
        """sha256 of the problem, the options and the vehicle parameters (cache key)."""
        from hybridverify import __version__
        payload = {"problem": self.problem_dict(), "options": dataclasses.asdict(self.options),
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
                         semantics=d["semantics"], options=ReachOptions(**opts))
        validate(spec)
        return spec

    def with_overrides(self, *, semantics: str | None = None,
                       current_nominal: tuple[float, float] | None = None,
                       current_bound: tuple[float, float] | None = None,
                       horizon: float | None = None, rov_surge: float | None = None,
                       k: float | None = None, radius: float | None = None,
                       surge: float | None = None) -> "ReachSpec":
        """A validated copy with the given problem values replaced (CLI overrides)."""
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
        spec = dataclasses.replace(spec, target=tgt)
        validate(spec, file=self.source, overrides=True)
        return spec


# -- loading -------------------------------------------------------------------------------
_TOP = ("name", "description", "model", "current", "target", "horizon", "options")
_MODEL = ("dynamics", "surge", "rov_surge", "rudder_limit_deg", "turn_rate_limit")
_CURRENT = ("nominal", "bound", "box", "shape")
_TARGET = ("k", "radius")
_HORIZON = ("T", "semantics")
_OPTIONS = tuple(f.name for f in dataclasses.fields(ReachOptions))


def builtin_names() -> list[str]:
    """Names of the specs shipped in hybridverify/data/reach."""
    return sorted(builtin_files("reach"))


def _resolve(path_or_name: str | Path) -> Path:
    p = Path(path_or_name)
    if looks_like_path(path_or_name):
        if not p.is_file():
            raise InputError("no such reach spec file", file=str(p),
                             hint="give a path to a .toml file or one of: "
                                  + ", ".join(builtin_names()))
        return p
    names = builtin_names()
    if str(path_or_name) not in names:
        raise InputError(f"unknown reach spec `{path_or_name}`",
                         hint=did_you_mean(str(path_or_name), names)
                         or "built-in specs: " + ", ".join(names))
    return builtin_files("reach")[str(path_or_name)]


def load_spec(path_or_name: str | Path) -> ReachSpec:
    """Load and validate a reach spec from a TOML path or a built-in name ("docking")."""
    path = _resolve(path_or_name)
    file = str(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise InputError("not a text file (not UTF-8)", file=file,
                         hint="give a reach spec in TOML") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=file) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", file=file) from None
    return parse_spec(data, file=file, default_name=path.stem)


def _table(data: dict, key: str, allowed: tuple[str, ...], file: str | None) -> dict:
    t = data.get(key, {})
    if not isinstance(t, dict):
        raise InputError(f"`{key}` must be a table", file=file, location=key)
    check_unknown_keys(t, allowed, file=file, location=f"[{key}]")
    return t


def _num(t: dict, key: str, default, file, loc) -> float | None:
    if key not in t:
        return default
    v = t[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise InputError(f"`{key}` must be a number, got {v!r}", file=file, location=loc)
    return float(v)


def _pair(t: dict, key: str, default, file, loc) -> tuple[float, float]:
    if key not in t:
        return default
    v = t[key]
    if (not isinstance(v, list) or len(v) != 2
            or any(isinstance(x, bool) or not isinstance(x, (int, float)) for x in v)):
        raise InputError(f"`{key}` must be a list of two numbers, got {v!r}", file=file,
                         location=loc)
    return (float(v[0]), float(v[1]))


def parse_spec(data: dict, *, file: str | None = None, default_name: str = "reach"
               ) -> ReachSpec:
    """Build a ReachSpec from parsed TOML, with every check of the module docstring."""
    check_unknown_keys(data, _TOP, file=file, location="top level")
    name = data.get("name", default_name)
    desc = data.get("description", "")
    if not isinstance(name, str) or not isinstance(desc, str):
        raise InputError("`name` and `description` must be strings", file=file)
    m = _table(data, "model", _MODEL, file)
    dyn = m.get("dynamics", "lauv-yaw")
    if dyn not in DYNAMICS:
        raise InputError(f"unknown dynamics `{dyn}`", file=file, location="[model] dynamics",
                         hint=did_you_mean(str(dyn), DYNAMICS) or "one of " + ", ".join(DYNAMICS))
    rud = _num(m, "rudder_limit_deg", None, file, "[model] rudder_limit_deg")
    model = ModelSpec(dynamics=dyn, surge=_num(m, "surge", 1.0, file, "[model] surge"),
                      rov_surge=_num(m, "rov_surge", 0.3, file, "[model] rov_surge"),
                      rudder_limit=None if rud is None else math.radians(rud),
                      turn_rate_limit=_num(m, "turn_rate_limit", None, file,
                                           "[model] turn_rate_limit"))
    c = _table(data, "current", _CURRENT, file)
    nominal = _pair(c, "nominal", (0.0, 0.0), file, "[current] nominal")
    shape = c.get("shape", "box")
    if shape not in ("box", "ball"):
        raise InputError(f"unknown current shape `{shape}`", file=file,
                         location="[current] shape", hint=did_you_mean(str(shape), ("box", "ball"))
                         or "`box` or `ball`")
    if "box" in c and "bound" in c:
        raise InputError("give either `bound` or `box`, not both", file=file, location="[current]")
    if "box" in c:
        box = c["box"]
        if (not isinstance(box, list) or len(box) != 2
                or any(not isinstance(r, list) or len(r) != 2 for r in box)):
            raise InputError("`box` must be [[lo, hi], [lo, hi]]", file=file,
                             location="[current] box")
        for axis, (lo, hi) in zip("xy", box):
            for v in (lo, hi):
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise InputError(f"box bound on {axis} must be a finite number, got {v!r}",
                                     file=file, location="[current] box")
            if lo > hi:
                raise InputError(f"inverted box on {axis}: lo {lo} > hi {hi}", file=file,
                                 location="[current] box", hint="write [lo, hi] with lo <= hi")
        # an asymmetric box is its centre (added to the nominal) plus a symmetric box
        nominal = (nominal[0] + 0.5 * (box[0][0] + box[0][1]),
                   nominal[1] + 0.5 * (box[1][0] + box[1][1]))
        bound = (0.5 * (box[0][1] - box[0][0]), 0.5 * (box[1][1] - box[1][0]))
    else:
        bound = _pair(c, "bound", (0.1, 0.1), file, "[current] bound")
    current = CurrentSpec(nominal=nominal, bound=bound, shape=shape)
    t = _table(data, "target", _TARGET, file)
    target = TargetSpec(k=_num(t, "k", 0.3, file, "[target] k"),
                        radius=_num(t, "radius", 0.5, file, "[target] radius"))
    hz = _table(data, "horizon", _HORIZON, file)
    horizon = _num(hz, "T", 5.0, file, "[horizon] T")
    semantics = hz.get("semantics", "by")
    o = _table(data, "options", _OPTIONS, file)
    defaults = ReachOptions()
    kw: dict[str, Any] = {}
    for f in dataclasses.fields(ReachOptions):
        if f.name not in o:
            continue
        v, dv = o[f.name], getattr(defaults, f.name)
        loc = f"[options] {f.name}"
        if isinstance(dv, bool):
            if not isinstance(v, bool):
                raise InputError(f"`{f.name}` must be true or false", file=file, location=loc)
        elif isinstance(dv, tuple):
            if not isinstance(v, list) or any(isinstance(x, bool) or not isinstance(x, (int, float))
                                              for x in v):
                raise InputError(f"`{f.name}` must be a list of numbers", file=file, location=loc)
            v = tuple(int(x) if isinstance(dv, tuple) and f.name == "slice_grid" else float(x)
                      for x in v)
        elif isinstance(dv, int):
            if isinstance(v, bool) or not isinstance(v, int):
                raise InputError(f"`{f.name}` must be an integer", file=file, location=loc)
        else:
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                raise InputError(f"`{f.name}` must be a number", file=file, location=loc)
            v = float(v)
        kw[f.name] = v
    spec = ReachSpec(name=name, description=desc, model=model, current=current, target=target,
                     horizon=horizon, semantics=semantics, options=ReachOptions(**kw),
                     source=file)
    validate(spec, file=file)
    return spec


def validate(spec: ReachSpec, *, file: str | None = None, overrides: bool = False) -> None:
    """Raise InputError for NaN/inf, negative, inverted or out-of-range values."""
    file = file or spec.source
    where = "override" if overrides else None

    def fin(value: float, loc: str) -> None:
        if not math.isfinite(value):
            raise InputError(f"{loc} must be finite, got {value}", file=file, location=where)

    m, c, t, o = spec.model, spec.current, spec.target, spec.options
    for v, loc in ((m.surge, "surge"), (m.rov_surge, "rov_surge"), (spec.horizon, "horizon T"),
                   (t.k, "k"), (t.radius, "radius"), (o.step, "step"),
                   (o.heading_limit_deg, "heading_limit_deg"), (o.slice_psi, "slice_psi"),
                   (o.slice_r, "slice_r")):
        fin(v, loc)
    for v in (*c.nominal, *c.bound, *o.strategy_poles, *o.transfer_times, *o.slice_times):
        fin(v, "current, pole, transfer and slice values")
    if m.surge <= 0:
        raise InputError(f"surge must be positive, got {m.surge}", file=file, location=where)
    if spec.semantics not in SEMANTICS:
        raise InputError(f"unknown semantics `{spec.semantics}`", file=file, location=where,
                         hint=did_you_mean(spec.semantics, SEMANTICS) or "`at` or `by`")
    if any(b < 0 for b in c.bound):
        raise InputError(f"current bound {list(c.bound)} is inverted (negative half-width)",
                         file=file, location=where, hint="half-widths must be >= 0")
    if c.shape == "ball" and c.bound[0] != c.bound[1]:
        raise InputError("a ball current bound needs equal entries [b, b]", file=file,
                         location=where)
    if not (0 < spec.horizon <= 60):
        raise InputError(f"horizon must be in (0, 60] s, got {spec.horizon}", file=file,
                         location=where)
    if t.k < 0 or t.radius <= 0:
        raise InputError(f"target needs k >= 0 and radius > 0, got k={t.k}, "
                         f"radius={t.radius}", file=file, location=where)
    fin_limit = LAUV().fin_limit
    if m.rudder_limit is not None:
        fin(m.rudder_limit, "rudder_limit_deg")
        if not (0 < m.rudder_limit <= fin_limit + 1e-12):
            raise InputError(f"rudder limit must be in (0, {math.degrees(fin_limit):g}] deg",
                             file=file, location=where, hint="the vehicle's fin limit is the maximum")
    if m.turn_rate_limit is not None:
        fin(m.turn_rate_limit, "turn_rate_limit")
        if m.dynamics != "kinematic":
            raise InputError("turn_rate_limit applies to the kinematic model only", file=file,
                             location=where)
        if m.turn_rate_limit <= 0:
            raise InputError("turn_rate_limit must be positive", file=file, location=where)
    if not (0 < o.step <= 1.0) or spec.horizon / o.step > 2000:
        raise InputError(f"options.step must be in (0, 1] s with at most 2000 steps, got "
                         f"{o.step}", file=file, location=where)
    order = 3 if m.dynamics == "lauv-yaw" else 2
    if o.strategy_poles and (len(o.strategy_poles) != order
                             or any(p >= 0 for p in o.strategy_poles)):
        raise InputError(f"strategy_poles needs {order} negative numbers for {m.dynamics}",
                         file=file, location=where)
    if any(tt <= 0 for tt in o.transfer_times):
        raise InputError("transfer_times must be positive", file=file, location=where)
    if not (5.0 <= o.heading_limit_deg < 90.0):
        raise InputError("heading_limit_deg must be in [5, 90)", file=file, location=where)
    if any(not (-spec.horizon - 1e-9 <= s <= 0) for s in o.slice_times):
        raise InputError(f"slice_times must lie in [-T, 0] = [{-spec.horizon:g}, 0]", file=file,
                         location=where)
    if len(o.slice_grid) != 2 or min(o.slice_grid) < 3 or max(o.slice_grid) > 1001:
        raise InputError("slice_grid must be [nx, ny] with 3 <= n <= 1001", file=file,
                         location=where)
    if not (4 <= o.ocp_intervals <= 200) or not (0 <= o.ocp_points <= 60):
        raise InputError("ocp_intervals must be in [4, 200] and ocp_points in [0, 60]",
                         file=file, location=where)
