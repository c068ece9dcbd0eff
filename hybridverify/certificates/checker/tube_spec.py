"""The checker's own copy of the reach-spec format: defaults and ranges of every key a tube
claim relies on, and the full spec a hashed reach-spec file states (file + defaults).

Syntax:   problems = full_spec_problems(spec, toml)   # spec: the claim's; toml: the parsed file
          problems = range_problems(spec, fin_limit)
Why its own copy (docs/certificates.md, "The tube checker", step 1): a key the file does not
write takes its default, so comparing only the written keys leaves the defaults free (a heading
limit of 435 deg, a rudder limit above the fin's, other poles).  The values here re-state
hybridverify/reach/reach_spec.py (docs/reach.md); they are not imported from it, so a change
there that the checker has not been told of makes verify fail, never pass silently.
"""

from __future__ import annotations

import math
from typing import Any

#: The law's clip of cos psi (docs/reach.md, "The fixed strategy"): the checker's own copy.
COS_PSI_CLIP = 1e-3
SEMANTICS = ("at", "by")
DYNAMICS = ("lauv-yaw", "kinematic")
SHAPES = ("box", "ball")
#: Reach-spec keys a case overrides (check/tubes.py): the scenario's, not the file's (tied to
#: the case's data by checker/tube_cases.py).
CASE_KEYS = {("model", "surge"), ("model", "rov_surge"), ("current", "nominal")}
#: (table, spec key) -> (file key, default, how the file value becomes the spec's).
_DEG = math.radians
SPEC_KEYS: dict[tuple[str, str], tuple[str, Any, Any]] = {
    ("model", "dynamics"): ("dynamics", "lauv-yaw", None),
    ("model", "surge"): ("surge", 1.0, None),
    ("model", "rov_surge"): ("rov_surge", 0.3, None),
    ("model", "rudder_limit"): ("rudder_limit_deg", None, _DEG),
    ("model", "turn_rate_limit"): ("turn_rate_limit", None, None),
    ("current", "nominal"): ("nominal", [0.0, 0.0], None),
    ("current", "bound"): ("bound", [0.1, 0.1], None),
    ("current", "shape"): ("shape", "box", None),
    ("target", "k"): ("k", 0.3, None),
    ("target", "radius"): ("radius", 0.5, None),
    ("horizon", "T"): ("T", 5.0, None),
    ("horizon", "semantics"): ("semantics", "by", None),
    ("options", "step"): ("step", 0.1, None),
    ("options", "strategy_poles"): ("strategy_poles", [], None),
    ("options", "transfer_times"): ("transfer_times", [3.0, 5.0, 7.0, 10.0, 14.0], None),
    ("options", "heading_limit_deg"): ("heading_limit_deg", 75.0, None),
    ("options", "slice_psi"): ("slice_psi", 0.0, None),
    ("options", "slice_r"): ("slice_r", 0.0, None),
    ("mismatch", "x"): ("x", 0.0, None),
    ("mismatch", "y"): ("y", 0.0, None),
    ("mismatch", "yaw"): ("yaw", 0.0, None),
    ("mismatch", "safety_factor"): ("safety_factor", 1.0, None),
    ("mismatch", "measured_by"): ("measured_by", "", None),
    ("hold", "period"): ("period", 0.05, None),
    ("hold", "rudder_step"): ("rudder_step_deg", 1.0, _DEG),
}


def _spec_value(spec: dict, table: str, key: str) -> Any:
    if table == "horizon":
        return spec.get("horizon") if key == "T" else spec.get("semantics")
    body = spec.get(table)
    if not isinstance(body, dict) or key not in body:
        raise ValueError(f"the claim's spec has no {table}.{key}")
    return body[key]


def _same(mine: Any, want: Any) -> bool:
    """Exact equality (TOML and JSON floats round-trip); numbers compared as floats."""
    if isinstance(want, list) or isinstance(mine, list):
        return (isinstance(mine, list) and isinstance(want, list) and len(mine) == len(want)
                and all(_same(a, b) for a, b in zip(mine, want)))
    num = (int, float)
    if isinstance(want, num) and not isinstance(want, bool):
        return isinstance(mine, num) and not isinstance(mine, bool) and float(mine) == float(want)
    return mine == want and type(mine) is type(want)


def file_spec(toml: dict) -> dict[tuple[str, str], Any]:
    """Every (table, spec key) of SPEC_KEYS the file states, its value or the default, as the
    spec holds it (degrees converted to rad; an explicit current ``box`` as its centre added
    to the nominal and its half-widths); tables [mismatch] and [hold] only when present."""
    out: dict[tuple[str, str], Any] = {}
    for (table, key), (fkey, default, conv) in SPEC_KEYS.items():
        if table in ("mismatch", "hold") and table not in toml:
            continue
        body = toml.get(table, {})
        val = body.get(fkey, default) if isinstance(body, dict) else default
        if conv is not None and val is not None:
            val = conv(float(val))
        out[(table, key)] = val
    cur = toml.get("current", {})
    if isinstance(cur, dict) and "box" in cur:
        (xl, xh), (yl, yh) = cur["box"]
        nom = cur.get("nominal", [0.0, 0.0])
        out[("current", "nominal")] = [nom[0] + 0.5 * (xl + xh), nom[1] + 0.5 * (yl + yh)]
        out[("current", "bound")] = [0.5 * (xh - xl), 0.5 * (yh - yl)]
    return out


def full_spec_problems(spec: dict, toml: dict) -> list[str]:
    """The claim's spec against the file + defaults, key by key (the case keys excepted)."""
    out = []
    for table in ("mismatch", "hold"):
        if (table in toml) != bool(spec.get(table)):
            has, hasnt = ("the hashed reach spec", "the claim's spec") if table in toml else \
                ("the claim's spec", "the hashed reach spec")
            out.append(f"{has} has [{table}], {hasnt} has none")
    for (table, key), want in file_spec(toml).items():
        if (table, key) in CASE_KEYS or (table in ("mismatch", "hold") and not spec.get(table)):
            continue
        mine = _spec_value(spec, table, key)
        if not _same(mine, want):
            out.append(f"spec {table}.{key} = {mine!r}, the hashed reach spec (with the "
                       f"format's defaults) gives {want!r}")
    return out


def _num(spec: dict, table: str, key: str) -> float:
    v = _spec_value(spec, table, key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"spec {table}.{key} must be a finite number")
    return float(v)


def range_problems(spec: dict, fin_limit: float) -> list[str]:
    """The format's ranges (reach_spec.py, re-stated), on the claim's spec itself."""
    out = []
    dyn = _spec_value(spec, "model", "dynamics")
    if dyn not in DYNAMICS:
        out.append(f"unknown dynamics {dyn!r} (not one of {DYNAMICS})")
    if _spec_value(spec, "horizon", "semantics") not in SEMANTICS:
        out.append(f"unknown semantics {spec.get('semantics')!r} (not one of {SEMANTICS})")
    if _spec_value(spec, "current", "shape") not in SHAPES:
        out.append(f"unknown current shape {spec['current']['shape']!r}")
    checks = [
        ("model", "surge", lambda v: v > 0, "> 0"),
        ("target", "k", lambda v: v >= 0, ">= 0"),
        ("target", "radius", lambda v: v > 0, "> 0"),
        ("horizon", "T", lambda v: 0 < v <= 60, "in (0, 60]"),
        ("options", "step", lambda v: 0 < v <= 1, "in (0, 1]"),
        ("options", "heading_limit_deg", lambda v: 5 <= v < 90, "in [5, 90)"),
    ]
    for table, key, ok, what in checks:
        if not ok(_num(spec, table, key)):
            out.append(f"spec {table}.{key} = {_spec_value(spec, table, key)!r} must be {what}")
    _num(spec, "model", "rov_surge")
    nominal = _spec_value(spec, "current", "nominal")
    bound = _spec_value(spec, "current", "bound")
    if not (isinstance(nominal, list) and len(nominal) == 2 and isinstance(bound, list)
            and len(bound) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                        and math.isfinite(v) for v in [*nominal, *bound])):
        raise ValueError("spec current nominal and bound must be two finite numbers each")
    if any(v < 0 for v in bound):
        out.append(f"spec current.bound {bound} must be >= 0")
    if spec["current"]["shape"] == "ball" and bound[0] != bound[1]:
        out.append("a ball current bound needs equal entries")
    rudder = _spec_value(spec, "model", "rudder_limit")
    if rudder is not None and not (0 < _num(spec, "model", "rudder_limit")
                                   <= fin_limit * (1 + 1e-12)):
        out.append(f"spec model.rudder_limit = {rudder!r} rad must be in (0, fin limit "
                   f"{fin_limit!r} rad] of the certificate's vehicle")
    trl = _spec_value(spec, "model", "turn_rate_limit")
    if trl is not None and not (dyn == "kinematic" and _num(spec, "model", "turn_rate_limit") > 0):
        out.append("spec model.turn_rate_limit must be > 0 and for the kinematic model only")
    if spec["horizon"] / _num(spec, "options", "step") > 2000:
        out.append("at most 2000 node steps")
    times = _spec_value(spec, "options", "transfer_times")
    if not all(isinstance(t, (int, float)) and math.isfinite(t) and t > 0 for t in times):
        out.append("spec options.transfer_times must be > 0")
    poles = _spec_value(spec, "options", "strategy_poles")
    order = 3 if dyn == "lauv-yaw" else 2
    if poles and (len(poles) != order or not all(isinstance(p, (int, float)) and p < 0
                                                  for p in poles)):
        out.append(f"spec options.strategy_poles needs {order} negative numbers")
    for key in ("slice_psi", "slice_r"):
        _num(spec, "options", key)
    if spec.get("mismatch"):
        for key in ("x", "y", "yaw"):
            if not _num(spec, "mismatch", key) >= 0:
                out.append(f"spec mismatch.{key} must be >= 0")
        if not _num(spec, "mismatch", "safety_factor") >= 1:
            out.append("spec mismatch.safety_factor must be >= 1")
    if spec.get("hold"):
        if not 0 < _num(spec, "hold", "period") <= 0.1:
            out.append("spec hold.period must be in (0, 0.1] s")
        if not _num(spec, "hold", "rudder_step") > 0:
            out.append("spec hold.rudder_step must be > 0")
    return out
