"""Campaign specs: the TOML file that declares what a campaign varies (``--over SPEC``).

Syntax (every table and key optional unless said; a range is ``[low, high]``, a number fixes
the value, a missing key keeps the base case's value)::

    [campaign]
    name = "problem3-behind"          # defaults to the file name
    description = "..."
    base_case = 1                     # the case that supplies everything not varied

    [start]                           # AUV start in the ROV frame at t = 0 (the ROV starts at
    x = [-70.0, -10.0]                # the origin with heading 0, so this is also the earth
    y = [-20.0, 20.0]                 # frame of the case data), metres
    z = 0.0
    heading_deg = [-30.0, 30.0]       # AUV heading psi in the ROV frame, degrees

    [current]                         # earth-fixed current, m/s: components ...
    ucx = [-0.4, 0.4]
    vcy = [-0.4, 0.4]
    wcz = 0.0
    # ... or polar (horizontal): speed = [0.0, 0.4], direction_deg = [-180.0, 180.0]
    # (the direction the water flows to, from the ROV's x axis)

    [rov]
    surge = [0.2, 0.4]                # ROV surge over ground, m/s

    [events]                          # optional, for automata with the input event abort_cmd
    abort_at = [10.0, 80.0]           # the abort command's time, s (as `simulate --abort-at`)

    [hydrodynamics]                   # optional: multiply hydrodynamic derivatives by factors
    derivatives = ["Y_v", "N_r"]      # or "all" (hybridverify.vehicles.lauv names)
    range = 0.2                       # each factor in [1 - range, 1 + range]

    [sampler]
    method = "sobol"                  # sobol | lhs | grid
    seed = 1
    samples = 256                     # sobol, lhs
    grid = { x = 7, y = 5 }           # grid: levels of each varied dimension

    [falsify]
    budget = 60                       # new runs the optimizer may spend

Outputs: :class:`CampaignSpec`.  Everything is validated before any run starts: unknown keys
(with the close match suggested), NaN or infinite bounds, inverted ranges, a grid that does not
name every varied dimension all raise :class:`~hybridverify.errors.InputError`.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from hybridverify.data import builtin_files, looks_like_path
from hybridverify.errors import InputError, check_unknown_keys, did_you_mean
from hybridverify.vehicles.lauv import HYDRODYNAMIC_DERIVATIVES

METHODS = ("sobol", "lhs", "grid")
TABLES = ("campaign", "start", "current", "rov", "events", "hydrodynamics", "sampler",
          "falsify")
START_KEYS = ("x", "y", "z", "heading_deg")
CURRENT_KEYS = ("ucx", "vcy", "wcz", "speed", "direction_deg")
MAX_SAMPLES = 1_000_000
MAX_HYDRO_RANGE = 0.5


@dataclass(frozen=True)
class Range:
    """A closed interval [low, high]; ``low == high`` fixes the value."""

    low: float
    high: float

    @property
    def varied(self) -> bool:
        return self.high > self.low

    def to_list(self) -> list[float]:
        return [self.low, self.high]


@dataclass(frozen=True)
class CampaignSpec:
    """A validated campaign spec (see the module docstring for the file format)."""

    name: str
    description: str = ""
    source: str | None = None
    base_case: int | str | None = None
    start: dict[str, Range] = field(default_factory=dict)      # x, y, z, heading_deg
    current: dict[str, Range] = field(default_factory=dict)    # ucx, vcy, wcz | speed, dir
    rov_surge: Range | None = None
    abort_at: Range | None = None
    derivatives: tuple[str, ...] = ()
    hydro_range: float = 0.2
    method: str = "sobol"
    seed: int = 0
    samples: int = 64
    grid: dict[str, int] = field(default_factory=dict)
    falsify_budget: int = 60

    @property
    def polar_current(self) -> bool:
        return "speed" in self.current or "direction_deg" in self.current

    def to_dict(self) -> dict[str, Any]:
        """Plain data (for the manifest and the summary)."""
        d = asdict(self)
        d["start"] = {k: v.to_list() for k, v in self.start.items()}
        d["current"] = {k: v.to_list() for k, v in self.current.items()}
        d["rov_surge"] = self.rov_surge.to_list() if self.rov_surge else None
        d["abort_at"] = self.abort_at.to_list() if self.abort_at else None
        d["derivatives"] = list(self.derivatives)
        return d

    def digest(self) -> str:
        """sha256 of the spec's content (the source path excluded)."""
        d = self.to_dict()
        d.pop("source", None)
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()


def builtin_specs() -> dict[str, Path]:
    """Built-in campaign name -> file (``hybridverify/data/campaigns/*.toml``)."""
    return builtin_files("campaigns")


def resolve_spec(name_or_path: str | Path) -> Path:
    """A spec file as given, or the file of a built-in campaign name."""
    p = Path(name_or_path)
    if looks_like_path(name_or_path):
        if not p.is_file():
            raise InputError("campaign spec not found", file=str(p),
                             hint="give a .toml file or a built-in campaign name")
        return p
    names = builtin_specs()
    if str(name_or_path) in names:
        return names[str(name_or_path)]
    hint = did_you_mean(str(name_or_path), names) or (
        "built-in campaigns: " + ", ".join(names) if names else None)
    raise InputError(f"no campaign spec file or built-in campaign named `{name_or_path}`",
                     hint=hint)


def load_spec(name_or_path: str | Path) -> CampaignSpec:
    """Read and validate a campaign spec file (or a built-in campaign by name)."""
    path = resolve_spec(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", file=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the campaign spec: {exc}", file=str(path)) from None
    return parse_spec(data, source=str(path), default_name=path.stem)


def _range(value: Any, where: str, key: str, file: str | None) -> Range:
    if isinstance(value, bool):
        value = None
    if isinstance(value, (int, float)):
        low = high = float(value)
    elif (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)):
        low, high = float(value[0]), float(value[1])
    else:
        raise InputError(f"`{key}` must be a number or a range [low, high], got {value!r}",
                         file=file, location=where, hint=f"for example {key} = [-1.0, 1.0]")
    if not (math.isfinite(low) and math.isfinite(high)):
        raise InputError(f"`{key}` bounds must be finite, got {value!r}", file=file,
                         location=where)
    if high < low:
        raise InputError(f"`{key}` range is inverted: [{low}, {high}]", file=file,
                         location=where, hint=f"write {key} = [{high}, {low}]")
    return Range(low, high)


def _table(data: Mapping[str, Any], name: str, file: str | None) -> dict[str, Any]:
    value = data.get(name, {})
    if not isinstance(value, Mapping):
        raise InputError(f"`{name}` must be a table", file=file, location=f"[{name}]")
    return dict(value)


def _int(value: Any, key: str, where: str, file: str | None, minimum: int,
         maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum \
            or (maximum is not None and value > maximum):
        bound = f"between {minimum} and {maximum}" if maximum is not None else f">= {minimum}"
        raise InputError(f"`{key}` must be an integer {bound}, got {value!r}", file=file,
                         location=where)
    return int(value)


def parse_spec(data: Mapping[str, Any], *, source: str | None = None,
               default_name: str = "campaign") -> CampaignSpec:
    """Validate a parsed TOML document into a :class:`CampaignSpec`."""
    f = source
    check_unknown_keys(dict(data), TABLES, file=f, location="top level")
    camp = _table(data, "campaign", f)
    check_unknown_keys(camp, ("name", "description", "base_case"), file=f,
                       location="[campaign]")
    name = camp.get("name", default_name)
    description = camp.get("description", "")
    if not isinstance(name, str) or not name or not isinstance(description, str):
        raise InputError("`name` and `description` must be strings", file=f,
                         location="[campaign]")
    base_case = camp.get("base_case")
    if base_case is not None and (isinstance(base_case, bool)
                                  or not isinstance(base_case, (int, str))):
        raise InputError(f"`base_case` must be a case number or name, got {base_case!r}",
                         file=f, location="[campaign]")

    start_t = _table(data, "start", f)
    check_unknown_keys(start_t, START_KEYS, file=f, location="[start]")
    start = {k: _range(start_t[k], "[start]", k, f) for k in START_KEYS if k in start_t}

    cur_t = _table(data, "current", f)
    check_unknown_keys(cur_t, CURRENT_KEYS, file=f, location="[current]")
    current = {k: _range(cur_t[k], "[current]", k, f) for k in CURRENT_KEYS if k in cur_t}
    polar = {"speed", "direction_deg"} & set(current)
    if polar and {"ucx", "vcy"} & set(current):
        raise InputError("give the horizontal current either as components (ucx, vcy) or "
                         "polar (speed, direction_deg), not both", file=f,
                         location="[current]")
    if polar and polar != {"speed", "direction_deg"}:
        missing = ({"speed", "direction_deg"} - polar).pop()
        raise InputError(f"a polar current needs both `speed` and `direction_deg`; `{missing}`"
                         " is missing", file=f, location="[current]")
    if "speed" in current and current["speed"].low < 0:
        raise InputError("`speed` must be non-negative", file=f, location="[current]")

    rov_t = _table(data, "rov", f)
    check_unknown_keys(rov_t, ("surge",), file=f, location="[rov]")
    rov_surge = _range(rov_t["surge"], "[rov]", "surge", f) if "surge" in rov_t else None
    if rov_surge is not None and rov_surge.low < 0:
        raise InputError("ROV `surge` must be non-negative", file=f, location="[rov]")

    ev = _table(data, "events", f)
    check_unknown_keys(ev, ("abort_at",), file=f, location="[events]")
    abort_at = _range(ev["abort_at"], "[events]", "abort_at", f) if "abort_at" in ev else None
    if abort_at is not None and abort_at.low < 0:
        raise InputError("`abort_at` must be non-negative (seconds)", file=f,
                         location="[events]")

    hyd = _table(data, "hydrodynamics", f)
    check_unknown_keys(hyd, ("derivatives", "range"), file=f, location="[hydrodynamics]")
    derivs_raw = hyd.get("derivatives", [])
    if derivs_raw == "all":
        derivatives = tuple(HYDRODYNAMIC_DERIVATIVES)
    elif isinstance(derivs_raw, list) and all(isinstance(d, str) for d in derivs_raw):
        for d in derivs_raw:
            if d not in HYDRODYNAMIC_DERIVATIVES:
                raise InputError(f"unknown hydrodynamic derivative `{d}`", file=f,
                                 location="[hydrodynamics] derivatives",
                                 hint=did_you_mean(d, HYDRODYNAMIC_DERIVATIVES)
                                 or "see hybridverify.vehicles.lauv.HYDRODYNAMIC_DERIVATIVES")
        if len(set(derivs_raw)) != len(derivs_raw):
            raise InputError("a derivative is listed twice", file=f,
                             location="[hydrodynamics] derivatives")
        derivatives = tuple(derivs_raw)
    else:
        raise InputError('`derivatives` must be a list of names or "all"', file=f,
                         location="[hydrodynamics]")
    hrange = hyd.get("range", 0.2)
    if isinstance(hrange, bool) or not isinstance(hrange, (int, float)) \
            or not math.isfinite(hrange) or not 0 < hrange <= MAX_HYDRO_RANGE:
        raise InputError(f"`range` must be a fraction in (0, {MAX_HYDRO_RANGE}], got "
                         f"{hrange!r}", file=f, location="[hydrodynamics]",
                         hint="0.2 is +/-20 %")

    smp = _table(data, "sampler", f)
    check_unknown_keys(smp, ("method", "seed", "samples", "grid"), file=f,
                       location="[sampler]")
    method = smp.get("method", "sobol")
    if method not in METHODS:
        raise InputError(f"unknown sampler `{method}`", file=f, location="[sampler] method",
                         hint=did_you_mean(str(method), METHODS)
                         or "one of " + ", ".join(METHODS))
    seed = _int(smp.get("seed", 0), "seed", "[sampler]", f, 0, 2**32 - 1)
    samples = _int(smp.get("samples", 64), "samples", "[sampler]", f, 1, MAX_SAMPLES)
    grid_t = smp.get("grid", {})
    if not isinstance(grid_t, Mapping):
        raise InputError("`grid` must be a table of levels, e.g. { x = 7, y = 5 }", file=f,
                         location="[sampler]")
    grid = {str(k): _int(v, f"grid.{k}", "[sampler]", f, 1, 10_000) for k, v in grid_t.items()}

    fal = _table(data, "falsify", f)
    check_unknown_keys(fal, ("budget",), file=f, location="[falsify]")
    budget = _int(fal.get("budget", 60), "budget", "[falsify]", f, 1, 100_000)

    spec = CampaignSpec(name=name, description=description, source=source,
                        base_case=base_case, start=start, current=current,
                        rov_surge=rov_surge, abort_at=abort_at, derivatives=derivatives,
                        hydro_range=float(hrange), method=method, seed=seed,
                        samples=samples, grid=grid, falsify_budget=budget)
    from hybridverify.campaign.space import dimension_names
    names = dimension_names(spec)
    for k in grid:
        if k not in names:
            raise InputError(f"grid names `{k}`, which the spec does not vary", file=f,
                             location="[sampler] grid",
                             hint=did_you_mean(k, names) or "varied: " + ", ".join(names))
    return spec
