"""The campaign's input space: which inputs vary, their bounds, and the mapping from the unit
cube (where samplers and the optimizer work) to the inputs of one run.

A *point* is a plain ``dict`` of every input column, rounded to a fixed resolution (0.1 mm,
1e-4 degree, 1e-5 m/s, 1e-6 for factors) so that the results file, the run key and the
``hybridverify simulate`` command line all carry exactly the values that were simulated.

Inputs: x, y, z (m, ROV frame at t = 0 = earth frame, the ROV starts at the origin heading 0),
heading_deg (AUV heading), ucx, vcy, wcz (m/s, earth-fixed current; or speed and direction_deg,
converted to ucx and vcy), rov_surge (m/s), optionally abort_at (s, the time of the input
event ``abort_cmd``) and one factor ``k_<derivative>`` per perturbed hydrodynamic derivative.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from hybridverify.automata.envelope import EnvelopeDim, round_input
from hybridverify.automata.model import Automaton, Case
from hybridverify.campaign.campaign_spec import CampaignSpec, Range
from hybridverify.errors import InputError
from hybridverify.sim.docking_system import Scenario

BASE_COLUMNS = ("x", "y", "z", "heading_deg", "ucx", "vcy", "wcz", "rov_surge")
UNITS = {"x": "m", "y": "m", "z": "m", "heading_deg": "deg", "ucx": "m/s", "vcy": "m/s",
         "wcz": "m/s", "speed": "m/s", "direction_deg": "deg", "rov_surge": "m/s",
         "abort_at": "s"}
ABORT_EVENT = "abort_cmd"


def _order(spec: CampaignSpec) -> list[str]:
    cur = ["speed", "direction_deg", "wcz"] if spec.polar_current else ["ucx", "vcy", "wcz"]
    events = ["abort_at"] if spec.abort_at is not None else []
    return ["x", "y", "z", "heading_deg", *cur, "rov_surge", *events,
            *[f"k_{d}" for d in spec.derivatives]]


def _spec_ranges(spec: CampaignSpec) -> dict[str, Range]:
    out: dict[str, Range] = {**spec.start, **spec.current}
    if spec.rov_surge is not None:
        out["rov_surge"] = spec.rov_surge
    if spec.abort_at is not None:
        out["abort_at"] = spec.abort_at
    for d in spec.derivatives:
        out[f"k_{d}"] = Range(1.0 - spec.hydro_range, 1.0 + spec.hydro_range)
    return out


def dimension_names(spec: CampaignSpec) -> list[str]:
    """Names of the inputs a spec varies, in sampling order."""
    ranges = _spec_ranges(spec)
    return [n for n in _order(spec) if n in ranges and ranges[n].varied]


#: One varied input (name, lo, hi, unit): the envelope's type, one for both searches.
Dimension = EnvelopeDim
#: A point's rounding, the envelope's (no "-0.0" in files and command lines).
_round = round_input


@dataclass(frozen=True)
class Space:
    """The varied dimensions and the fixed values of one campaign (over one base case)."""

    dims: tuple[Dimension, ...]
    fixed: dict[str, float]
    columns: tuple[str, ...]
    derivatives: tuple[str, ...] = ()
    polar: bool = False
    base_attitude: tuple[float, float] = (0.0, 0.0)     # roll, pitch of the base case (rad)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        return [d.name for d in self.dims]

    def point(self, u: Sequence[float]) -> dict[str, float]:
        """The inputs of the unit-cube point ``u`` (one coordinate per varied dimension)."""
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        if u.shape != (len(self.dims),):
            raise ValueError(f"expected {len(self.dims)} coordinates, got {u.shape}")
        p = dict(self.fixed)
        for d, ui in zip(self.dims, u):
            p[d.name] = _round(d.name, d.lo + float(ui) * (d.hi - d.lo))
        if self.polar:
            a = math.radians(p["direction_deg"])
            p["ucx"] = _round("ucx", p["speed"] * math.cos(a))
            p["vcy"] = _round("vcy", p["speed"] * math.sin(a))
        return {c: p[c] for c in self.columns}

    def unit(self, point: Mapping[str, Any]) -> np.ndarray:
        """The unit-cube coordinates of a point (the inverse of :meth:`point`)."""
        out = []
        for d in self.dims:
            span = d.hi - d.lo
            out.append(0.0 if span <= 0 else (float(point[d.name]) - d.lo) / span)
        return np.clip(np.array(out, dtype=float), 0.0, 1.0)

    def case_data(self, point: Mapping[str, float]) -> dict[str, Any]:
        """The case-data overrides of a point (``with_overrides``), as `simulate` sets them."""
        psi = math.radians(point["heading_deg"])
        surge = float(point["rov_surge"])
        return {"auv_position": [float(point["x"]), float(point["y"]), float(point["z"])],
                "auv_attitude": [self.base_attitude[0], self.base_attitude[1], psi],
                "current": [float(point["ucx"]), float(point["vcy"]), float(point["wcz"])],
                "rov_surge": surge, "rov_mode": "surge" if surge > 0 else "hold"}

    def case_events(self, point: Mapping[str, float]) -> list[tuple[str, float]]:
        """The input events of a point (the abort command, as `simulate --abort-at` adds it)."""
        if "abort_at" in self.columns:
            return [(ABORT_EVENT, float(point["abort_at"]))]
        return []

    def factors(self, point: Mapping[str, float]) -> dict[str, float]:
        """Hydrodynamic derivative -> factor (only the perturbed ones, none when all 1)."""
        f = {d: float(point[f"k_{d}"]) for d in self.derivatives}
        return {} if all(v == 1.0 for v in f.values()) else f

    def to_dict(self) -> dict[str, Any]:
        return {"dims": [[d.name, d.lo, d.hi, d.unit] for d in self.dims],
                "fixed": dict(sorted(self.fixed.items())), "columns": list(self.columns),
                "derivatives": list(self.derivatives), "polar": self.polar,
                "base_attitude": list(self.base_attitude)}

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.to_dict(), sort_keys=True).encode()).hexdigest()


def build_space(spec: CampaignSpec, automaton: Automaton, base: Case) -> Space:
    """The space of ``spec`` around the base case (InputError for inputs the case rejects)."""
    sc = Scenario.from_case(base, automaton.source)
    base_values = {"x": float(sc.auv_position[0]), "y": float(sc.auv_position[1]),
                   "z": float(sc.auv_position[2]),
                   "heading_deg": math.degrees(float(sc.auv_attitude[2])),
                   "ucx": float(sc.current[0]), "vcy": float(sc.current[1]),
                   "wcz": float(sc.current[2]), "rov_surge": float(sc.rov_surge)}
    base_values["speed"] = math.hypot(base_values["ucx"], base_values["vcy"])
    base_values["direction_deg"] = math.degrees(math.atan2(base_values["vcy"],
                                                           base_values["ucx"]))
    ranges = _spec_ranges(spec)
    if spec.rov_surge is not None and spec.rov_surge.high >= sc.final_surge:
        raise InputError(f"ROV surge up to {spec.rov_surge.high} m/s reaches the base case's "
                         f"final_surge {sc.final_surge} m/s: the LAUV could not close on the "
                         "dock (4.27)", file=spec.source, location="[rov] surge",
                         hint=f"keep the ROV surge below {sc.final_surge}")
    if spec.abort_at is not None and ABORT_EVENT not in automaton.events:
        raise InputError(f"`abort_at` needs an automaton with the input event `{ABORT_EVENT}`",
                         file=spec.source, location="[events]",
                         hint="problem5 declares it")
    order = _order(spec)
    dims, fixed = [], {}
    for name in order:
        r = ranges.get(name)
        if r is not None and r.varied:
            dims.append(Dimension(name, r.low, r.high, UNITS.get(name, "")))
        elif r is not None:
            fixed[name] = _round(name, r.low)
        elif name.startswith("k_"):
            fixed[name] = 1.0
        else:
            fixed[name] = _round(name, base_values[name])
    columns = list(BASE_COLUMNS)
    if spec.polar_current:
        columns += ["speed", "direction_deg"]     # ucx and vcy follow from them
    if spec.abort_at is not None:
        columns.append("abort_at")
    columns += [f"k_{d}" for d in spec.derivatives]
    return Space(dims=tuple(dims), fixed=fixed, columns=tuple(columns),
                 derivatives=tuple(spec.derivatives), polar=spec.polar_current,
                 base_attitude=(float(sc.auv_attitude[0]), float(sc.auv_attitude[1])))


def run_key(problem: str, case: int | str | None, point: Mapping[str, float]) -> str:
    """The key of one run: a hash of its problem, base case and (rounded) inputs."""
    payload = {"problem": problem, "case": str(case),
               "inputs": {k: float(v) for k, v in sorted(point.items())}}
    return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()[:16]
