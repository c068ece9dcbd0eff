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

Outputs: :class:`CampaignSpec`.  The tables are declared with :mod:`hybridverify.schema`
(:class:`CampaignFile`), so everything is validated before any run starts: unknown keys (with
the close match suggested), NaN or infinite bounds, inverted ranges, a grid that does not name
every varied dimension all raise :class:`~hybridverify.errors.InputError` at file, table, key
and line.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from hybridverify.data_files import builtin_data_files, resolve_data_file
from hybridverify.errors import did_you_mean
from hybridverify.schema import (FieldError, Place, choice, custom, integer, load, mapping,
                                 number, range_pair, read_toml, string, table)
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


# -- the file's tables, declared (hybridverify.schema) ---------------------------------------
def _varied(*, ge: float | None = None, what: str | None = None) -> Any:
    """A varied value: a range [low, high], or a number that fixes it (absent: the base
    case's value); ``ge``: the least value both ends may take."""
    return range_pair(None, scalar=True, optional=True, ge=ge, what=what)


def _case_ref(value: Any, what: str) -> int | str | None:
    if value is None or (isinstance(value, (int, str)) and not isinstance(value, bool)):
        return value
    raise FieldError(f"`{what}` must be a case number or name, got {value!r}")


def _derivatives(value: Any, what: str) -> tuple[str, ...]:
    if value == "all":
        return tuple(HYDRODYNAMIC_DERIVATIVES)
    if not isinstance(value, list) or not all(isinstance(d, str) for d in value):
        raise FieldError('`derivatives` must be a list of names or "all"')
    for d in value:
        if d not in HYDRODYNAMIC_DERIVATIVES:
            raise FieldError(f"unknown hydrodynamic derivative `{d}`",
                             hint=did_you_mean(d, HYDRODYNAMIC_DERIVATIVES)
                             or "see hybridverify.vehicles.lauv.HYDRODYNAMIC_DERIVATIVES")
    if len(set(value)) != len(value):
        raise FieldError("a derivative is listed twice")
    return tuple(value)


@dataclass(frozen=True, kw_only=True)
class CampaignTable:
    """``[campaign]``."""

    name: str | None = string(None, optional=True, nonempty=True)
    description: str = string("")
    base_case: int | str | None = custom("case", _case_ref, None)


@dataclass(frozen=True, kw_only=True)
class StartTable:
    """``[start]``: AUV start in the ROV frame (m) and heading (deg)."""

    x: tuple[float, float] | None = _varied()
    y: tuple[float, float] | None = _varied()
    z: tuple[float, float] | None = _varied()
    heading_deg: tuple[float, float] | None = _varied()


@dataclass(frozen=True, kw_only=True)
class CurrentTable:
    """``[current]``: components (ucx, vcy, wcz) or polar (speed, direction_deg), m/s."""

    ucx: tuple[float, float] | None = _varied()
    vcy: tuple[float, float] | None = _varied()
    wcz: tuple[float, float] | None = _varied()
    speed: tuple[float, float] | None = _varied(ge=0.0, what="current `speed`")
    direction_deg: tuple[float, float] | None = _varied()

    def __post_init__(self) -> None:
        given = {k for k in CURRENT_KEYS if getattr(self, k) is not None}
        polar = {"speed", "direction_deg"} & given
        if polar and {"ucx", "vcy"} & given:
            raise FieldError("give the horizontal current either as components (ucx, vcy) or "
                             "polar (speed, direction_deg), not both")
        if polar and polar != {"speed", "direction_deg"}:
            missing = ({"speed", "direction_deg"} - polar).pop()
            raise FieldError(f"a polar current needs both `speed` and `direction_deg`; "
                             f"`{missing}` is missing")


@dataclass(frozen=True, kw_only=True)
class RovTable:
    """``[rov]``: ROV surge over ground (m/s)."""

    surge: tuple[float, float] | None = _varied(ge=0.0, what="ROV `surge`")


@dataclass(frozen=True, kw_only=True)
class EventsTable:
    """``[events]``: the abort command's time (s)."""

    abort_at: tuple[float, float] | None = _varied(ge=0.0, what="`abort_at` (s)")


@dataclass(frozen=True, kw_only=True)
class HydrodynamicsTable:
    """``[hydrodynamics]``: derivatives scaled by factors in [1 - range, 1 + range]."""

    derivatives: tuple[str, ...] = custom("derivatives", _derivatives, ())
    range: float = number(0.2, gt=0.0, le=MAX_HYDRO_RANGE,
                          hint="a fraction of the nominal value: 0.2 is +/-20 %")


@dataclass(frozen=True, kw_only=True)
class SamplerTable:
    """``[sampler]``."""

    method: str = choice("sobol", METHODS, what="sampler")
    seed: int = integer(0, ge=0, le=2**32 - 1)
    samples: int = integer(64, ge=1, le=MAX_SAMPLES)
    grid: dict[str, int] = mapping(integer(ge=1, le=10_000),
                                   hint="a table of levels, e.g. { x = 7, y = 5 }")


@dataclass(frozen=True, kw_only=True)
class FalsifyTable:
    """``[falsify]``."""

    budget: int = integer(60, ge=1, le=100_000)


@dataclass(frozen=True, kw_only=True)
class CampaignFile:
    """A campaign spec file, table by table (the module docstring shows the format)."""

    campaign: CampaignTable = table(CampaignTable)
    start: StartTable = table(StartTable)
    current: CurrentTable = table(CurrentTable)
    rov: RovTable = table(RovTable)
    events: EventsTable = table(EventsTable)
    hydrodynamics: HydrodynamicsTable = table(HydrodynamicsTable)
    sampler: SamplerTable = table(SamplerTable)
    falsify: FalsifyTable = table(FalsifyTable)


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
    return builtin_data_files("campaign spec")


def resolve_spec(name_or_path: str | Path) -> Path:
    """A spec file as given, or the file of a built-in campaign name."""
    return resolve_data_file(name_or_path, "campaign spec").path


def load_spec(name_or_path: str | Path) -> CampaignSpec:
    """Read and validate a campaign spec file (or a built-in campaign by name)."""
    path = resolve_spec(name_or_path)
    data, source = read_toml(path, what="the campaign spec")
    return parse_spec(data, source=str(path), default_name=path.stem, lines=source)


def _ranges(t: Any, keys: tuple[str, ...]) -> dict[str, Range]:
    return {k: Range(*getattr(t, k)) for k in keys if getattr(t, k) is not None}


def parse_spec(data: Mapping[str, Any], *, source: str | None = None,
               default_name: str = "campaign", lines: Any = None) -> CampaignSpec:
    """Validate a parsed TOML document into a :class:`CampaignSpec` (``lines``: the
    file's :class:`~hybridverify.source_map.SourceMap`, read again when not given)."""
    place = Place(file=source, source=lines)
    f = load(CampaignFile, data, place)
    spec = CampaignSpec(
        name=f.campaign.name or default_name, description=f.campaign.description,
        source=source, base_case=f.campaign.base_case, start=_ranges(f.start, START_KEYS),
        current=_ranges(f.current, CURRENT_KEYS),
        rov_surge=Range(*f.rov.surge) if f.rov.surge is not None else None,
        abort_at=Range(*f.events.abort_at) if f.events.abort_at is not None else None,
        derivatives=f.hydrodynamics.derivatives, hydro_range=f.hydrodynamics.range,
        method=f.sampler.method, seed=f.sampler.seed, samples=f.sampler.samples,
        grid=f.sampler.grid, falsify_budget=f.falsify.budget)
    from hybridverify.campaign.space import dimension_names
    names = dimension_names(spec)
    for k in spec.grid:
        if k not in names:
            raise place.child("sampler").child("grid").error(
                f"grid names `{k}`, which the spec does not vary", k,
                did_you_mean(k, names) or "varied: " + ", ".join(names))
    return spec
