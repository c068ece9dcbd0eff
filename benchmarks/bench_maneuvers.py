"""Maneuver-layer figures on the full 6-DOF LAUV next to the ROV (docs/maneuvers.md).

Run:  .venv/bin/python benchmarks/bench_maneuvers.py

Prints one figure per line, ``name: value unit``:

* cross-track settling on a 50 m straight track with a 0.3 m/s cross current (ROV holding
  station, and ROV moving at 0.3 m/s along the track): time until |eps| < 0.2 m for good,
  largest and final |eps|; the thesis' literal water-relative side slip for comparison;
* roundabout: the closest approach to the ROV from the starts of Table 6.1 P4 cases 3 and 4
  (and their variants), roundabout and the LOS leg after it;
* docking with the maneuvers sequenced by hand (no supervisor), Table 6.1 problems 1-3 and
  P4 case 1, with and without the (6.12) offset compensation where there is a cross current.
"""

from __future__ import annotations

import math
import sys
import time
import tomllib
from pathlib import Path

import numpy as np

from hybridverify.control import (FollowTrackManeuver, FollowTrackParams, LOSManeuver,
                                  LOSParams, ManeuverChain, PlanParams, RoundaboutManeuver,
                                  RoundaboutParams, Waypoint, make_maneuver,
                                  maneuver_controller, plan_docking)
from hybridverify.control.autopilot import LAUVAutopilot
from hybridverify.control.rov_control import ROVController, ROVMotion
from hybridverify.sim.closed_loop import simulate
from hybridverify.sim.plant import Current, Plant, initial_state
from hybridverify.vehicles.kinematics import J1

AUTOPILOT = LAUVAutopilot()
PLANT = Plant()
ROOT = Path(__file__).resolve().parents[1]


def tables() -> list[dict]:
    path = ROOT / "hybridverify/data/reference/thesis-tables.toml"
    return tomllib.loads(path.read_text())["case"]


def emit(name: str, value: float, unit: str) -> None:
    print(f"{name}: {value:.4g} {unit}")


def run(maneuver, auv, *, surge0=1.5, rov_surge=0.0, current=(0.0, 0.0, 0.0), duration=120.0,
        plan=None, cone=None, stop=None):
    rov = ROVController(motion=ROVMotion(mode="surge" if rov_surge else "hold",
                                         surge=rov_surge))
    x, y, z, psi = auv
    x0 = initial_state([x, y, z, 0.0, 0.0, psi], [surge0, 0, 0, 0, 0, 0])
    ctl = maneuver_controller(AUTOPILOT, maneuver, tuple(current), plan=plan, cone=cone)
    tr = simulate(PLANT, ctl, rov, x0, duration, current=Current(tuple(current)), stop=stop)
    return tr, tr.auv_in_rov_frame()


def first(mask: np.ndarray) -> int | None:
    idx = np.nonzero(mask)[0]
    return int(idx[0]) if len(idx) else None


def cross_track() -> None:
    for label, rov_surge, mode in (("hold", 0.0, "rov_frame"), ("rov_moving", 0.3, "rov_frame"),
                                   ("water_sideslip", 0.0, "water")):
        params = FollowTrackParams(waypoints=(Waypoint(-60.0, 0.0), Waypoint(-10.0, 0.0)),
                                   sideslip=mode, surge=1.2, watch_radius=0.5)
        tr, _ = run(FollowTrackManeuver(params), (-60.0, 0.0, 0.0, 0.0), rov_surge=rov_surge,
                    current=(0.0, 0.3, 0.0), duration=70.0)
        end = first(tr.signals["done"] > 0) or len(tr.t)
        eps = tr.signals["cross_track_error"][:end]
        t = tr.t[:end]
        outside = np.nonzero(np.abs(eps) >= 0.2)[0]
        settle = t[0] if len(outside) == 0 else (math.inf if outside[-1] == end - 1
                                                 else t[outside[-1] + 1])
        emit(f"cross_track_{label}_settle_below_0.2m", settle, "s")
        emit(f"cross_track_{label}_max_error", float(np.max(np.abs(eps))), "m")
        emit(f"cross_track_{label}_final_error", float(abs(eps[-1])), "m")


def roundabout() -> None:
    plan = plan_docking(PlanParams(surge=1.2, final_surge=0.7))
    starts = {"p4c3": ((20.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
              "p4c3_facing_rov": ((20.0, 0.0, 0.0, math.pi), (0.0, 0.0, 0.0)),
              "p4c4": ((10.0, 10.0, 0.0, math.pi), (0.0, 0.0, 0.0)),
              "p4c4_psi0": ((10.0, 10.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
              "p4c3_vcy-0.7": ((20.0, 0.0, 0.0, 0.0), (0.0, -0.7, 0.0))}
    for label, (auv, current) in starts.items():
        chain = ManeuverChain([RoundaboutManeuver(RoundaboutParams()),
                               LOSManeuver(LOSParams(waypoints=(plan.first,), surge=1.2))])
        tr, rel = run(chain, auv, rov_surge=0.3, current=current, plan=plan)
        dist = np.hypot(rel[:, 0], rel[:, 1])
        hand = first(tr.signals["stage"] > 0)
        done = first(tr.signals["done"] > 0) or len(tr.t) - 1
        emit(f"roundabout_{label}_min_distance", float(dist[:hand].min()), "m")
        emit(f"roundabout_{label}_then_los_min_distance", float(dist[:done + 1].min()), "m")
        emit(f"roundabout_{label}_handover_time", float(tr.t[hand]), "s")
        emit(f"roundabout_{label}_handover_x", float(rel[hand, 0]), "m")


def docking() -> None:
    cases = {(c["problem"], c["case"]): c for c in tables()}

    def stop(t, x):
        return t > 0 and (J1(x[15:18]).T @ (x[0:3] - x[12:15]))[0] >= 0.0

    runs = [(p, c, k) for (p, c) in [(1, 1), (1, 2), (1, 3), (2, 1), (2, 2), (2, 3), (3, 1),
                                     (3, 2), (3, 3), (3, 4), (5, 2)]
            for k in ((2.0, 0.0) if cases[(p, c)]["current"][1] else (2.0,))]
    for p, c, k in runs:
        case = cases[(p, c)]
        rs = case["rov_surge"]
        plan = plan_docking(PlanParams(surge=case["surge"] - rs,
                                       final_surge=case["final_surge"] - rs, offset_gain=k),
                            tuple(case["current"]))
        chain = ManeuverChain([make_maneuver("los", {"waypoints": "approach"}),
                               make_maneuver("follow_track", {"waypoints": "final"})])
        x, y, z = case["auv_position"]
        tr, rel = run(chain, (x, y, z, case["auv_attitude"][2]), surge0=case["surge"],
                      rov_surge=rs, current=tuple(case["current"]), duration=200.0, plan=plan,
                      stop=stop)
        label = f"dock_p{p}c{c}" + (f"_k{k:g}" if case["current"][1] else "")
        reached = rel[-1, 0] >= 0.0
        emit(f"{label}_time", float(tr.t[-1]) if reached else math.inf, "s")
        emit(f"{label}_distance", float(math.hypot(rel[-1, 1], rel[-1, 2])), "m")
        emit(f"{label}_heading_rel_rov",
             math.degrees(math.remainder(tr.eta_auv[-1, 5] - tr.eta_rov[-1, 5], 2 * math.pi)),
             "deg")
    case = cases[(4, 1)]
    x, y, z = case["auv_position"]
    tr, rel = run(make_maneuver("direct_dock", {"surge": case["final_surge"] - 0.3}),
                  (x, y, z, 0.0), rov_surge=0.3, current=tuple(case["current"]), duration=10.0,
                  stop=stop)
    emit("dock_p4c1_direct_time", float(tr.t[-1]), "s")
    emit("dock_p4c1_direct_distance", float(math.hypot(rel[-1, 1], rel[-1, 2])), "m")


def main() -> None:
    t0 = time.perf_counter()
    cross_track()
    roundabout()
    docking()
    emit("bench_wall_time", time.perf_counter() - t0, "s")


if __name__ == "__main__":
    main()
