"""The strategy a tube claim states is the one its certificate hashes (steps 1-3 of
checker/tube_claims.py): the spec against the hashed reach-spec file, every model and law number
against the spec and the vehicle parameters, the disturbance terms against the spec's current.

Syntax:   problems = spec_file_problems(spec, ctx); law, gains, channels = checked_law(data, ctx,
          problems)      # problems: a list the found mismatches are appended to
"""

from __future__ import annotations

import math

from flint import arb

from hybridverify.certificates.checker.chain_envelope import gains_from_poles
from hybridverify.certificates.checker.claim_kinds import Context, as_float
from hybridverify.certificates.checker.input_files import hashed_toml
from hybridverify.certificates.checker.tube_cells import ChainLaw, step_ball
from hybridverify.certificates.checker.tube_spec import (COS_PSI_CLIP, SEMANTICS, SPEC_KEYS,
                                                         full_spec_problems, range_problems)
from hybridverify.vehicles.linear import steering_rate_model

#: The checker's own copy of the built-in pole choice (docs/reach.md, "The fixed strategy").
DEFAULT_POLES = {"lauv-yaw": [-0.5, -0.8, -1.2], "kinematic": [-0.5, -0.8]}
TERMS = ("current", "mismatch", "hold")


def close(a: float, b: float, rel: float = 1e-12) -> bool:
    """|a - b| <= rel max(1, |a|, |b|)."""
    return abs(a - b) <= rel * max(1.0, abs(a), abs(b))


def _steady_turn_rate(a: float, c: float, b: float, delta: float) -> float:
    """The steady yaw rate of (5.8) at the rudder |delta|: a r + c r|r| + b delta = 0."""
    g = abs(b * delta)
    if c == 0:
        return g / -a
    return (a + math.sqrt(a * a + 4.0 * -c * g)) / (2.0 * -c)


def transfer_steps(transfer_times: list, step: float) -> list[int]:
    """The node counts k of the transfer candidates, in candidate order (after "feedback"):
    the flown reference ends at k h (reach/tube.py), k = round(t / h) >= 1."""
    return sorted({max(1, int(round(as_float(t, "transfer time") / step)))
                   for t in transfer_times})


def spec_file_problems(spec: dict, ctx: Context) -> list[str]:
    """The spec against the hashed reach-spec file of the certificate (its explicit keys)."""
    item = (ctx.inputs or {}).get("reach_spec")
    if not item:
        return ["the certificate hashes no reach spec for its tube claim"]
    toml, why = hashed_toml(item, ctx.base_dirs)
    if toml is None:
        return [f"the reach spec cannot be compared with the claim's: {why}"]
    out = full_spec_problems(spec, toml)      # every key the claim relies on, with defaults
    covered = {(t, SPEC_KEYS[(t, k)][0]) for t, k in SPEC_KEYS}
    flat = dict(((t, k), v) for t in ("options",) for k, v in spec.get(t, {}).items())
    for table, body in toml.items():          # the other keys the file writes (options)
        if not isinstance(body, dict):
            continue
        for key, val in body.items():
            if (table, key) in covered or (table, key) == ("current", "box"):
                continue
            if (table, key) not in flat:
                out.append(f"the hashed reach spec's {table}.{key} is not in the claim's spec")
                continue
            mine = flat[(table, key)]
            if isinstance(val, list):
                ok = isinstance(mine, list) and len(mine) == len(val) and all(
                    float(x) == float(y) for x, y in zip(mine, val))
            elif isinstance(val, (int, float)) and not isinstance(val, bool):
                ok = isinstance(mine, (int, float)) and float(mine) == float(val)
            else:
                ok = mine == val
            if not ok:
                out.append(f"spec {table}.{key} = {mine!r}, the hashed reach spec says {val!r}")
    return out


def expected_disturbances(spec: dict, order: int, U: float, b: float):
    """The terms a spec declares, as the checker derives them (docs/certificates.md, "The tube
    checker"): lateral [(term, input G, bound)] in the order current y (e1), mismatch y (e1),
    mismatch yaw (U e_n: the residual of the last equation times xi_n's factor U cos psi, at
    most U), hold (U |b| e_n for "lauv-yaw", U e_n for "kinematic": the held control's error
    Delta), along [(term, bound)]: current x, mismatch x, hold 0; and the hold (period, Delta)
    or None.  Absent tables give zero bounds."""
    cur = spec["current"]
    ball = cur["shape"] == "ball"
    by = float(cur["bound"][0] if ball else cur["bound"][1])
    mis = spec.get("mismatch") or {}
    mx, my, myaw = (float(mis.get(k, 0.0)) for k in ("x", "y", "yaw"))
    hold = spec.get("hold")
    held = None if not hold else (float(hold["period"]), float(hold["rudder_step"]))
    e1 = [1.0] + [0.0] * (order - 1)
    last = [0.0] * (order - 1)
    gain_hold = U * abs(b) if spec["model"]["dynamics"] == "lauv-yaw" else U
    lateral = [("current", e1, by), ("mismatch", e1, my), ("mismatch", last + [U], myaw),
               ("hold", last + [gain_hold], 0.0 if held is None else held[1])]
    along = [("current", float(cur["bound"][0])), ("mismatch", mx), ("hold", 0.0)]
    return lateral, along, held


def checked_law(data: dict, ctx: Context, problems: list[str]) -> tuple[ChainLaw, list, list]:
    """The model and law numbers, each checked against the spec and the vehicle (2-3)."""
    spec, model, strat, tm = data["spec"], data["model"], data["strategy"], data["time"]
    dyn = spec["model"]["dynamics"]
    U = as_float(model["surge"], "surge")
    a, c, b = steering_rate_model(ctx.vehicle, U)
    problems += range_problems(spec, ctx.vehicle.fin_limit)
    rudder = spec["model"]["rudder_limit"]
    rudder = ctx.vehicle.fin_limit if rudder is None else as_float(rudder, "rudder limit")
    if not 0 < rudder <= ctx.vehicle.fin_limit * (1 + 1e-12):   # the vehicle's fin bounds it
        problems.append(f"the rudder limit {rudder!r} rad is not in (0, the vehicle's fin limit "
                        f"{ctx.vehicle.fin_limit!r} rad]")
    if dyn == "lauv-yaw":
        limit = rudder
    elif dyn == "kinematic":
        trl = spec["model"]["turn_rate_limit"]
        limit = _steady_turn_rate(a, c, b, rudder) if trl is None else as_float(trl, "limit")
    else:
        raise ValueError(f"unknown dynamics {dyn!r}")
    order = 3 if dyn == "lauv-yaw" else 2
    expect = {"dynamics": dyn, "surge": spec["model"]["surge"],
              "rov_surge": spec["model"]["rov_surge"], "a": a, "c": c, "b": b,
              "control_limit": limit, "current_nominal": spec["current"]["nominal"],
              "k": spec["target"]["k"], "radius": spec["target"]["radius"]}
    for key, val in expect.items():
        got = model[key]
        ok = got == val if isinstance(val, str) else (
            [float(x) for x in got] == [float(x) for x in val] if isinstance(val, list)
            else close(as_float(got, key), float(val)))
        if not ok:
            problems.append(f"model {key} = {got!r}, the spec and vehicle give {val!r}")
    opts = spec["options"]
    poles = [float(x) for x in (opts["strategy_poles"] or DEFAULT_POLES[dyn])]
    if [float(x) for x in strat["poles"]] != poles:
        problems.append(f"strategy poles {strat['poles']} are not the spec's {poles}")
    gains = [as_float(g, "gain") for g in strat["gains"]]
    own_gains = gains_from_poles(poles)
    if len(gains) != order or not all(close(g, w) for g, w in zip(gains, own_gains)):
        problems.append(f"strategy gains {gains} are not those of the poles {poles} "
                        f"({own_gains})")
    lim = as_float(strat["heading_limit"], "heading limit")
    if lim != math.radians(opts["heading_limit_deg"]):
        problems.append("the heading limit is not the spec's")
    # the chain coordinates need 0 < lim < pi/2 (psi = asin(sin psi), cos psi > 0 on every
    # box; docs/certificates.md, "The tube checker", step 4), and the law's clip must never act
    # on a valid box: cos(lim) >= the checker's own clip (the document's is compared with it)
    if not (arb(lim) > 0 and arb(lim) < arb.pi() / 2):
        problems.append(f"the heading limit {lim!r} rad is not in (0, pi/2)")
    clip = as_float(strat["cos_psi_clip"], "cos clip")
    if clip != COS_PSI_CLIP:
        problems.append(f"the law's cos clip {clip!r} is not the flown law's {COS_PSI_CLIP!r}")
    if not arb(lim).cos() >= arb(COS_PSI_CLIP):
        problems.append(f"cos(heading limit) < the law's cos clip {COS_PSI_CLIP}: the clip "
                        "would act on a valid box, so the certified law is not the one flown")
    step = as_float(tm["step"], "step")
    if not (close(step, opts["step"]) and close(as_float(tm["horizon"], "horizon"),
                                                  spec["horizon"])
            and tm["semantics"] == spec["semantics"] and tm["semantics"] in SEMANTICS):
        problems.append("time step, horizon or semantics are not the spec's")
    count = max(1, int(math.ceil(as_float(tm["horizon"], "horizon") / step - 1e-9)))
    sfs = transfer_steps(opts["transfer_times"], step)
    cands = strat["candidates"]
    if cands != ["feedback"] + [f"transfer {k * step:g} s" for k in sfs]:
        problems.append(f"candidates {cands} are not those of the spec's transfer times")
    # disturbance terms per channel (step 1), re-derived from the spec (docs/certificates.md)
    want_lat, want_along, hold = expected_disturbances(spec, order, U, b)
    dist = data["disturbances"]
    got_lat, got_along = dist["lateral"], dist["along"]
    for t in list(got_lat) + list(got_along):
        bnd = as_float(t["bound"], "disturbance bound")
        if not (bnd >= 0 and math.isfinite(bnd)):
            raise ValueError("a disturbance bound must be finite and >= 0")
    if [t["term"] for t in got_lat] != [t for t, _, _ in want_lat] or \
            [t["term"] for t in got_along] != [t for t, _ in want_along]:
        problems.append(f"the disturbance terms must be, in order, lateral "
                        f"{[t for t, _, _ in want_lat]} and along {[t for t, _ in want_along]}")
    else:
        for chan, got, want in (("lateral", got_lat, want_lat), ("along", got_along,
                                                                 [(t, None, v) for t, v in
                                                                  want_along])):
            for g, (term, G, bnd) in zip(got, want):
                if not close(as_float(g["bound"], "disturbance bound"), bnd):
                    problems.append(f"{chan} {term} bound {g['bound']} is not the one the spec "
                                    f"gives ({bnd})")
                if G is not None:
                    gi = [as_float(x, "input") for x in g["input"]]
                    if len(gi) != order or not all(close(x, y) for x, y in zip(gi, G)):
                        problems.append(f"{chan} {term} input {gi} is not {G} (the channel the "
                                        "spec's term enters)")
    if (dist.get("sample_time") is None) != (hold is None) or (
            hold is not None and not close(as_float(dist["sample_time"], "sample time"),
                                           hold[0])):
        problems.append(f"the stated sample time {dist.get('sample_time')!r} is not the spec's "
                        f"hold period {None if hold is None else hold[0]!r}")
    channels = [(G, bnd) for _, G, bnd in want_lat]
    bx = 0.0
    for _, v in want_along:
        bx += v
    sl = data["slices"]
    if not (sl["psi"] == opts["slice_psi"] and sl["r"] == opts["slice_r"]):
        problems.append("the slices' psi and r are not the spec's")
    if not abs(arb(as_float(sl["psi"], "slice psi"))) < arb(lim):
        problems.append(f"the slices' psi {sl['psi']!r} is not strictly inside the heading "
                        f"limit {lim!r} rad")
    nominal = model["current_nominal"]
    law = ChainLaw(order=order, U=U, u_rov=as_float(model["rov_surge"], "rov surge"),
                   a=a, c=c, b=b, limit=limit, ucx=float(nominal[0]), vcy=float(nominal[1]),
                   bx=bx, k=float(model["k"]), rho=float(model["radius"]),
                   heading_limit=lim, psi0=float(sl["psi"]), r0=float(sl["r"]), step=step,
                   count=count, hold_period=None if hold is None else hold[0],
                   rudder_step=0.0 if hold is None else hold[1])
    if hold is not None:
        if order != 3:
            problems.append("a hold is checkable for the lauv-yaw model only")
        if not arb(hold[0]) <= arb(step_ball(step).lower()):   # every grid step in the ball
            problems.append(f"the hold period {hold[0]:g} s exceeds the node step {step:g} s")
    # the cells are derived with the checker's own gains (the document's were only compared)
    return law, (own_gains if len(own_gains) == order else gains), channels
