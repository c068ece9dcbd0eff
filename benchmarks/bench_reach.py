"""Reach tube figures (issue 4: backward reach sets under adversarial currents).

Prints one figure per line, `name: value unit`:
- the built-in tube (`docking`) computed from scratch on one core (target <= 5 s);
- the time of one membership query (target <= 1 ms) and of a batch query per state;
- the adversarial search: worst closest-approach distance found from states called inside,
  against rho (target: no counterexample);
- the conservatism: certified area over the optimal-control outer estimate (4 states), and the
  share of the grid-DP inside set that the certificate calls inside (reduced kinematic model);
- the cone axis heading without current and under the 0.4 m/s lateral current of figure 5.3
  (the cone turns against the current: its far end lies upstream, on the -y side);
- the zero-order hold and the model mismatch (issue 13): the held tube (docking_6dof without
  [mismatch]) and the full docking_6dof tube at problem 4 case 5's setting, their build and
  query times and slice areas; the adversarial 6-DOF evaluation (200 inside states, 12 current
  histories each: constant corners, random bang-bang, random uniform piecewise-constant) of the
  LAUV flying the held certified strategy, for the held tube and for the continuous-time
  docking tube that problem 4 reads; the conformance measurement of the [mismatch] table;
- the 4-state grid cross-check (issue 14 item 2, `dp4_cross_check`): the semi-Lagrangian DP of
  the game (5.5)-(5.10) on DOCKING_GRID4 and on it halved, its halving error, and per semantics
  and current (none, +/-0.1 m/s box) at the tube's stored times the share of the DP inside set
  the tube certifies and the tube-inside samples the DP puts outside beyond its error.

- the library of certified cells (issue 14 item 1, docs/reach.md "A library of certified
  cells"): build time (from scratch, and loaded from the cache with every pair re-certified),
  single-state query median and 99th percentile, and the coverage before/after: the area of
  the stored slices and the fraction of sampled operating-box states called inside, both
  semantics, with no current and with the +/-0.1 m/s box; the adversarial search from the
  library-inside states of smallest margin.
  The library's coverage of the 4-state DP inside set, before/after (`library_dp4`).
- the saturating prefixes (docs/reach.md "Saturating prefixes"): the same figures for the
  library with `prefix_levels` (`library_prefixed_*`, `library_dp4_*_prefixed`): build and
  load times, query times, coverage, states lost (inside before and not after: must be 0),
  the adversarial search from the prefixed states of smallest margin.

- the sway tube (issue 13 item 3, `sway_figures`, docs/reach.md "Sway as a state"): build,
  query and per-state slice times, slice areas at psi = 0 and -0.2 with and without
  [mismatch] / [hold], and the adversarial 6-DOF evaluation from 200 states it calls inside.

Run: python benchmarks/bench_reach.py               (everything)
     python benchmarks/bench_reach.py sway          (the sway tube only)
     python benchmarks/bench_reach.py dp4           (the 4-state cross-check only)
     python benchmarks/bench_reach.py library       (the library figures only)
     python benchmarks/bench_reach.py library_dp4   (the library against the 4-state DP)
     python benchmarks/bench_reach.py library_prefixed   (the prefixed library's figures only)
"""

from __future__ import annotations

import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import math  # noqa: E402
import sys  # noqa: E402

import numpy as np  # noqa: E402

from hybridverify.reach import compute_tube, load_spec  # noqa: E402
from hybridverify.reach.dp import solve_grid_dp  # noqa: E402
from hybridverify.reach.tube import Tube  # noqa: E402
from hybridverify.reach.validate import adversarial_search  # noqa: E402


def line(name: str, value, unit: str = "") -> None:
    if isinstance(value, float):
        value = f"{value:.6g}"
    print(f"{name}: {value} {unit}".rstrip(), flush=True)


def main() -> None:
    spec = load_spec("docking")
    best = float("inf")
    tube = None
    for _ in range(3):
        t0 = time.perf_counter()
        tube = compute_tube(spec, cache=False)
        best = min(best, time.perf_counter() - t0)
    line("reach_tube_compute_time", best, "s")
    state = np.array([-1.0, 0.1, 0.05, 0.0])
    for _ in range(50):
        tube.inside(state, -5.0)
    n = 2000
    t0 = time.perf_counter()
    for _ in range(n):
        tube.inside(state, -5.0)
    line("reach_query_time", (time.perf_counter() - t0) / n * 1e3, "ms")
    far = np.array([-2.5, 1.2, 0.3, 0.02])
    t0 = time.perf_counter()
    for _ in range(n):
        tube.inside(far, -5.0)
    line("reach_query_time_outside", (time.perf_counter() - t0) / n * 1e3, "ms")
    rng = np.random.default_rng(0)
    S = np.column_stack([rng.uniform(-3.5, 0.4, 10000), rng.uniform(-1.5, 0.8, 10000),
                         rng.uniform(-0.3, 0.3, 10000), rng.uniform(-0.05, 0.05, 10000)])
    t0 = time.perf_counter()
    tube.inside_many(S, -5.0)
    line("reach_batch_query_time_per_state", (time.perf_counter() - t0) / len(S) * 1e3, "ms")

    for name in ("docking", "docking_lateral04"):
        tb = Tube(load_spec(name))
        ins, mar = tb.inside_many(S, -5.0)
        idx = np.where(ins)[0]
        hardest = idx[np.argsort(mar[idx])][:20]
        spread = rng.choice(idx, size=min(20, idx.size), replace=False)
        rep = adversarial_search(tb, S[np.concatenate([hardest, spread])], -5.0)
        line(f"adversarial_worst_distance_{name}", rep.worst_distance, "m")
        line(f"adversarial_rho_{name}", rep.rho, "m")
        line(f"adversarial_counterexamples_{name}", rep.counterexamples, f"of {len(rep.results)}")

    line("certified_over_outer_area_docking", tube.conservatism()["ratio"], "")
    lat = compute_tube(load_spec("docking_lateral04"), cache=False)
    line("certified_over_outer_area_lateral04", lat.conservatism()["ratio"], "")
    kin = Tube(load_spec("docking_kinematic"))
    t0 = time.perf_counter()
    sol = solve_grid_dp(kin.model, kin.horizon)
    dp_time = time.perf_counter() - t0
    K = np.column_stack([rng.uniform(-3.5, 0.4, 20000), rng.uniform(-1.2, 1.2, 20000),
                         rng.uniform(-0.5, 0.5, 20000)])
    kin_in, _ = kin.inside_many(K, -5.0)
    v = sol.value_at(K)
    dp_in = v <= 0
    line("dp_grid_time", dp_time, "s")
    line("dp_coverage_kinematic", float((kin_in & dp_in).sum() / max(dp_in.sum(), 1)), "")
    line("dp_max_value_on_certified", float(v[kin_in].max()), "m")
    line("dp_grid_error", sol.grid_error, "m")

    line("cone_heading_no_current", math.degrees(tube.cone_heading), "deg")
    line("cone_heading_lateral04", math.degrees(lat.cone_heading), "deg")
    line("certified_cone_heading_lateral04", math.degrees(lat.certified_cone_heading), "deg")
    b = lat.ocp_boundary()
    far_mid = 0.5 * (b.upper[0] + b.lower[0])
    line("cone_far_end_y_lateral04", far_mid, "m")
    line("cone_turns_against_current", bool(far_mid < 0 and lat.cone_heading > 0), "")
    hold_and_mismatch()


def _slice_area(tube, psi: float = -0.29) -> float:
    xs, ys = np.linspace(-4.5, 0.7, 105), np.linspace(-2.5, 2.5, 101)
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    S = np.stack([X.ravel(), Y.ravel(), np.full(X.size, psi), np.zeros(X.size)], 1)
    ins, _ = tube.inside_many(S, -tube.horizon)
    return float(ins.sum() * (xs[1] - xs[0]) * (ys[1] - ys[0]))


def hold_and_mismatch() -> None:
    import dataclasses

    from hybridverify.check.conformance import adversarial_6dof, measure_mismatch
    case5 = dict(current_nominal=(0.0, 0.3), surge=math.hypot(1.0, 0.3))
    start = np.array([-2.0, 0.0, -0.29, 0.0])
    full = load_spec("docking_6dof")
    specs = {"continuous": load_spec("docking").with_overrides(**case5),
             "held": dataclasses.replace(full, mismatch=None).with_overrides(**case5),
             "held_mismatch": full.with_overrides(**case5)}
    tubes = {}
    for name, spec in specs.items():
        t0 = time.perf_counter()
        tb = compute_tube(spec, cache=False)
        line(f"tube_{name}_compute_time", time.perf_counter() - t0, "s")
        tubes[name] = tb
        for _ in range(50):
            tb.inside(start, -5.0)
        t0 = time.perf_counter()
        for _ in range(1000):
            tb.inside(start, -5.0)
        line(f"tube_{name}_query_time", (time.perf_counter() - t0), "ms")
        line(f"tube_{name}_slice_area_psi-0.29", _slice_area(tb), "m^2")
        line(f"tube_{name}_case5_margin", tb.inside(start, -5.0)[1], "m")
    for name in ("held", "continuous"):
        t0 = time.perf_counter()
        res = adversarial_6dof(tubes[name], count=200, seed=3)
        for key in ("states", "histories_per_state", "traces", "docked", "missed", "collided",
                    "claim_violations"):
            line(f"adversarial_6dof_{name}_{key}", res[key], "")
        line(f"adversarial_6dof_{name}_worst_dock_distance", res["worst_dock_distance"], "m")
        line(f"adversarial_6dof_{name}_worst_tube_distance", res["worst_tube_distance"], "m")
        line(f"adversarial_6dof_{name}_time", time.perf_counter() - t0, "s")
    t0 = time.perf_counter()
    res = measure_mismatch(full, count=40, histories=4,
                           safety_factor=full.mismatch.safety_factor)
    for ch, r, b, d in zip(res["channels"], res["max_residual"], res["bound"],
                           full.mismatch.bounds()):
        line(f"mismatch_{ch}_max_residual", r, "")
        line(f"mismatch_{ch}_declared", d, "")
    for ch, r in zip(res["sway"]["channels"], res["sway"]["max_residual"]):
        line(f"mismatch_5state_{ch}_max_residual", r, "")
    line("mismatch_traces", res["traces"], "")
    line("mismatch_time", time.perf_counter() - t0, "s")


#: The operating box of the coverage figures (x, y, psi, r): the default [library] ranges.
OPERATING_BOX = ((-3.6, 0.6), (-1.4, 1.4), (-0.6, 0.6), (-0.1, 0.1))

LIBRARY_TABLE = """
[library]
x = [-3.6, 0.6]
y = [-1.4, 1.4]
psi = [-0.6, 0.6]
r = [-0.1, 0.1]
cells = [21, 14, 12, 4]
"""


#: The saturating prefixes of the benchmark (docs/reach.md, "Saturating prefixes").
PREFIX_KEYS = """prefix_levels = [1.0, -1.0]
prefix_durations = [0.1, 0.2, 0.3, 0.5, 1.0, 1.5, 2.0, 2.5]
"""


def _library_spec(bound: tuple[float, float], prefixes: bool = False):
    """The docking spec with the current bound replaced and a [library] table (with the
    prefix keys when ``prefixes``), read back from a TOML file (the opt-in path a user
    takes)."""
    import tempfile
    from pathlib import Path

    from hybridverify.data_files import resolve_data_file
    text = resolve_data_file("docking", "reach spec").path.read_text()
    text = text.replace("bound = [0.1, 0.1]", f"bound = [{bound[0]}, {bound[1]}]", 1)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "docking_library.toml"
        path.write_text(text + LIBRARY_TABLE + (PREFIX_KEYS if prefixes else ""))
        return load_spec(path)


def library_figures() -> None:
    _library_figures("library", prefixes=False)
    _library_figures("library_prefixed", prefixes=True)


def _library_figures(name: str, prefixes: bool) -> None:
    import tempfile

    from hybridverify.reach import library as lib_mod
    rng = np.random.default_rng(11)
    n = 4000
    S = np.column_stack([rng.uniform(lo, hi, n) for lo, hi in OPERATING_BOX])
    with tempfile.TemporaryDirectory() as cache_dir:
        old = os.environ.get("HYBRIDVERIFY_CACHE")
        os.environ["HYBRIDVERIFY_CACHE"] = cache_dir        # a cold cache of its own
        try:
            for label, bound in (("no_current", (0.0, 0.0)), ("box01", (0.1, 0.1))):
                spec = _library_spec(bound, prefixes)
                plain = compute_tube(dataclasses_replace(spec, library=None), cache=False)
                tube = compute_tube(spec, cache=False)
                t0 = time.perf_counter()
                lib = tube.library
                line(f"{name}_{label}_build_time", time.perf_counter() - t0, "s")
                t0 = time.perf_counter()
                again = lib_mod.library_for(Tube(spec))
                line(f"{name}_{label}_load_recheck_time", time.perf_counter() - t0, "s")
                line(f"{name}_{label}_cells", lib.grid.size, "")
                line(f"{name}_{label}_certified_cells", lib.certified_cells, "")
                line(f"{name}_{label}_candidates", lib.family.size, "")
                assert np.array_equal(again.margin, lib.margin)
                for sem in ("by", "at"):
                    for t in (-5.0, -2.0):
                        a, _ = plain.inside_many(S, t, sem)
                        b, _ = tube.inside_many(S, t, sem)
                        line(f"{name}_{label}_{sem}_t{t:g}_inside_before", float(a.mean()), "")
                        line(f"{name}_{label}_{sem}_t{t:g}_inside_after", float(b.mean()), "")
                        line(f"{name}_{label}_{sem}_t{t:g}_lost", int((a & ~b).sum()), "")
                area0 = sum(sl.area for sl in plain.slices)
                area1 = sum(sl.area for sl in tube.slices)
                line(f"{name}_{label}_slice_area_before", area0, "m^2")
                line(f"{name}_{label}_slice_area_after", area1, "m^2")
                times = []
                for i in range(600):
                    t0 = time.perf_counter()
                    tube.inside(S[i], -5.0)
                    times.append(time.perf_counter() - t0)
                times = np.array(times) * 1e3
                line(f"{name}_{label}_query_median", float(np.median(times)), "ms")
                line(f"{name}_{label}_query_p99", float(np.percentile(times, 99)), "ms")
                if prefixes:
                    ins, mar, cand = tube._evaluate(S, np.full(n, 5.0), "by")
                    lost = int((plain.inside_many(S, -5.0)[0] & ~ins).sum())
                    line(f"{name}_{label}_lost_by_t-5", lost, "")
                    G = lib.family.size
                    line(f"{name}_{label}_prefixed_inside_by_t-5", int((cand >= G).sum()),
                         f"of {n}")
                    idx = np.nonzero(ins & (cand >= G))[0]
                    hardest = idx[np.argsort(mar[idx])][:20]
                    spread = rng.choice(idx, size=min(20, idx.size), replace=False)
                    t0 = time.perf_counter()
                    rep = adversarial_search(tube, S[np.concatenate([hardest, spread])], -5.0)
                    line(f"{name}_{label}_adversarial_time", time.perf_counter() - t0, "s")
                    line(f"{name}_{label}_adversarial_worst_distance", rep.worst_distance, "m")
                    line(f"{name}_{label}_adversarial_counterexamples", rep.counterexamples,
                         f"of {len(rep.results)}")
                    line(f"{name}_{label}_adversarial_smallest_margin",
                         float(mar[hardest].min()), "m")
                elif label == "box01":
                    ins, mar, cand = tube._evaluate(S, np.full(n, 5.0), "by")
                    idx = np.nonzero(ins & (cand >= 0))[0]
                    hardest = idx[np.argsort(mar[idx])][:20]
                    spread = rng.choice(idx, size=min(20, idx.size), replace=False)
                    rep = adversarial_search(tube, S[np.concatenate([hardest, spread])], -5.0)
                    line("library_adversarial_worst_distance", rep.worst_distance, "m")
                    line("library_adversarial_counterexamples", rep.counterexamples,
                         f"of {len(rep.results)}")
        finally:
            if old is None:
                os.environ.pop("HYBRIDVERIFY_CACHE", None)
            else:
                os.environ["HYBRIDVERIFY_CACHE"] = old


def dataclasses_replace(obj, **changes):
    import dataclasses
    return dataclasses.replace(obj, **changes)


# the tube's operating box of the 4-state cross-check (x, y, psi, r): where the docking tubes
# certify states (x in [-4, 0.5] m, |y| <= 2.5 m, |psi| <= 0.91 rad at t = -5 s), |r| within
# the full-rudder turn rate, inside the DP grid (hybridverify/reach/dp.py DOCKING_GRID4)
DP4_BOX = np.array([[-4.2, 0.5], [-2.5, 2.5], [-0.9, 0.9], [-0.12, 0.12]])


def dp4_cross_check(samples: int = 10000, seed: int = 14) -> None:
    from hybridverify.reach.dp import (DOCKING_GRID4, compare, grid_nodes, halving_error,
                                       solve_grid_game)
    rng = np.random.default_rng(seed)
    S = DP4_BOX[:, 0] + rng.random((samples, 4)) * (DP4_BOX[:, 1] - DP4_BOX[:, 0])
    line("dp4_samples", samples, "")
    line("dp4_grid_coarse", "x".join(str(n) for _, _, n in DOCKING_GRID4.ranges()),
         f"h={DOCKING_GRID4.step:g}s controls={DOCKING_GRID4.controls}")
    fine_grid = DOCKING_GRID4.halved()
    line("dp4_grid_fine", "x".join(str(n) for _, _, n in fine_grid.ranges()),
         f"h={fine_grid.step:g}s controls={fine_grid.controls}")
    for current, bound in (("none", (0.0, 0.0)), ("box01", (0.1, 0.1))):
        spec = load_spec("docking").with_overrides(current_bound=bound)
        tube = compute_tube(spec, cache=True)
        times = [float(-s.t) for s in tube.slices if -s.t > 1e-9]
        model, T = tube.model, tube.horizon
        sols = {}
        for name, grid in (("coarse", DOCKING_GRID4), ("fine", fine_grid)):
            sols[name] = solve_grid_game(model, T, grid, ("by", "at"), tuple(times))
            line(f"dp4_build_time_{name}_{current}", sols[name]["by"].seconds, "s")
        nodes = grid_nodes(sols["coarse"]["by"], DP4_BOX)
        for sem in ("by", "at"):
            coarse, fine = sols["coarse"][sem], sols["fine"][sem]
            total = np.zeros(3, dtype=int)          # covered, DP inside, tube-inside DP-outside
            for tau in sorted(times):
                ins, _ = tube.inside_many(S, -tau, semantics=sem)
                err = halving_error(coarse, fine, S, tau)
                value = fine.value_at(S, tau)
                cc = compare(ins, value, err)
                key = f"dp4_{sem}_{current}_t-{tau:g}"
                near = np.abs(value) <= 0.5       # samples within 0.5 m of the DP boundary
                line(f"{key}_grid_error_shared_nodes_max",
                     float(halving_error(coarse, fine, nodes, tau).max()), "m")
                line(f"{key}_grid_error_median", float(np.median(err)), "m")
                line(f"{key}_grid_error_near_boundary_median",
                     float(np.median(err[near])) if near.any() else float("nan"), "m")
                line(f"{key}_dp_inside", cc.dp_inside, f"of {cc.samples}")
                line(f"{key}_tube_inside", cc.tube_inside, f"of {cc.samples}")
                line(f"{key}_coverage", cc.coverage, "")
                line(f"{key}_tube_inside_dp_outside", int(cc.violations.size), "")
                for i in cc.violations[:5]:
                    line(f"{key}_violation_state", np.round(S[i], 4).tolist(),
                         f"V={fine.value_at(S[i:i + 1], tau)[0]:.4f} m")
                total += (cc.covered, cc.dp_inside, cc.violations.size)
            key = f"dp4_{sem}_{current}_all_times"
            line(f"{key}_coverage", float(total[0] / max(total[1], 1)),
                 f"({total[0]} of {total[1]} DP-inside samples)")
            line(f"{key}_tube_inside_dp_outside", int(total[2]), "")


def library_dp4(seed: int = 14, samples: int = 10000) -> None:
    """Coverage of the 4-state DP inside set (dp4_cross_check's samples, grids and halving
    error) by the tube without and with the [library] table, per semantics, current and stored
    time, and the library-inside samples the DP puts outside beyond its error."""
    from hybridverify.reach.dp import DOCKING_GRID4, compare, halving_error, solve_grid_game
    import tempfile
    rng = np.random.default_rng(seed)
    S = DP4_BOX[:, 0] + rng.random((samples, 4)) * (DP4_BOX[:, 1] - DP4_BOX[:, 0])
    fine_grid = DOCKING_GRID4.halved()
    with tempfile.TemporaryDirectory() as cache_dir:
        old = os.environ.get("HYBRIDVERIFY_CACHE")
        os.environ["HYBRIDVERIFY_CACHE"] = cache_dir
        try:
            for current, bound in (("none", (0.0, 0.0)), ("box01", (0.1, 0.1))):
                spec = _library_spec(bound)
                tubes = {"before": Tube(dataclasses_replace(spec, library=None)),
                         "after": Tube(spec), "prefixed": Tube(_library_spec(bound, True))}
                t0 = time.perf_counter()
                tubes["prefixed"].library
                line(f"library_dp4_{current}_prefixed_build_time", time.perf_counter() - t0, "s")
                times = [float(-t) for t in (-5.0, -4.0, -3.0, -2.0, -1.0)]
                model, T = tubes["before"].model, tubes["before"].horizon
                coarse = solve_grid_game(model, T, DOCKING_GRID4, ("by", "at"), tuple(times))
                fine = solve_grid_game(model, T, fine_grid, ("by", "at"), tuple(times))
                for sem in ("by", "at"):
                    totals = {k: np.zeros(3, dtype=int) for k in tubes}
                    lost = 0
                    for tau in sorted(times):
                        err = halving_error(coarse[sem], fine[sem], S, tau)
                        value = fine[sem].value_at(S, tau)
                        inside = {}
                        for k, tb in tubes.items():
                            t0 = time.perf_counter()
                            ins, mar = tb.inside_many(S, -tau, semantics=sem)
                            inside[k] = ins
                            cc = compare(ins, value, err)
                            line(f"library_dp4_{sem}_{current}_t-{tau:g}_coverage_{k}",
                                 cc.coverage, f"({time.perf_counter() - t0:.1f} s)")
                            totals[k] += (cc.covered, cc.dp_inside, cc.violations.size)
                            for i in cc.violations[:5] if k == "prefixed" else ():
                                line(f"library_dp4_{sem}_{current}_t-{tau:g}_violation_state",
                                     np.round(S[i], 4).tolist(),
                                     f"V={value[i]:.4f} m, error {err[i]:.4f} m, "
                                     f"margin {mar[i]:.4f} m")
                        lost += int((inside["before"] & ~inside["prefixed"]).sum()
                                    + (inside["after"] & ~inside["prefixed"]).sum())
                    line(f"library_dp4_{sem}_{current}_prefixed_lost", lost, "")
                    for k, tot in totals.items():
                        key = f"library_dp4_{sem}_{current}_all_times"
                        line(f"{key}_coverage_{k}", float(tot[0] / max(tot[1], 1)),
                             f"({tot[0]} of {tot[1]} DP-inside samples)")
                        line(f"{key}_tube_inside_dp_outside_{k}", int(tot[2]), "")
        finally:
            if old is None:
                os.environ.pop("HYBRIDVERIFY_CACHE", None)
            else:
                os.environ["HYBRIDVERIFY_CACHE"] = old


#: the grid of the sway slices: docs/reach.md "Sway as a state" and the study note's estimates
SWAY_GRID = (np.arange(-4.0, 0.01, 0.1), np.arange(-1.5, 1.51, 0.1))
#: where the full sway tube's inside states are drawn for the 6-DOF figure (near the target:
#: it certifies no state beyond it)
SWAY_BOX = {"x": (-0.75, -0.05), "y": (-0.55, 0.55), "psi": (-0.2, 0.2), "r": (-0.02, 0.02)}


def sway_figures() -> None:
    """The "lauv-sway" tube (docking_sway.toml; docs/reach.md "Sway as a state"): build and
    query times, the t = -T slice areas at psi = 0 and -0.2 (v = r = 0, the 0.1 m grid
    x in [-4, 0], y in [-1.5, 1.5]) for the full spec and without [mismatch] / [hold], and the
    adversarial 6-DOF evaluation from 200 states the full tube calls inside (trimmed starts)."""
    import dataclasses

    from hybridverify.check.conformance import adversarial_6dof
    full = load_spec("docking_sway")
    variants = {"full": full, "held": dataclasses.replace(full, mismatch=None),
                "mismatch": dataclasses.replace(full, hold=None),
                "bare": dataclasses.replace(full, mismatch=None, hold=None)}
    # the channel constants docs/reach.md quotes, from the code that uses them
    from hybridverify.reach.disturbance import disturbance_terms, sway_operating_sups
    from hybridverify.reach.dynamics import DockingModel
    fm = DockingModel.from_spec(full)
    s_vp, s_r = sway_operating_sups(fm)
    line("sway_operating_sup_phi_vp", s_vp, "m/s")
    line("sway_operating_sup_phi_r", s_r, "m/s")
    for i, b in enumerate(disturbance_terms(fm, 3).chain_bound):
        line(f"sway_full_chain_bound_b{i + 1}", float(b), "")
    xs, ys = SWAY_GRID
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    tubes = {}
    for name, spec in variants.items():
        t0 = time.perf_counter()
        tb = compute_tube(spec, cache=False)
        line(f"sway_{name}_compute_time", time.perf_counter() - t0, "s")
        tubes[name] = tb
        for psi in (0.0, -0.2):
            S = np.stack([X.ravel(), Y.ravel(), np.full(X.size, psi), np.zeros(X.size),
                          np.zeros(X.size)], 1)
            t0 = time.perf_counter()
            ins, _ = tb.inside_many(S, -5.0)
            dt = time.perf_counter() - t0
            beyond = ins & (tb.model.distance(S) > tb.model.rho)
            line(f"sway_{name}_slice_area_psi{psi:g}", float(ins.sum()) * 0.01, "m^2")
            line(f"sway_{name}_slice_area_beyond_target_psi{psi:g}", float(beyond.sum()) * 0.01,
                 "m^2")
            line(f"sway_{name}_slice_time_per_state_psi{psi:g}", dt / len(S) * 1e3, "ms")
    tb = tubes["full"]
    state = np.array([-0.6, 0.1, 0.05, 0.0, 0.0])
    tb.inside(state, -5.0)
    n = 20
    t0 = time.perf_counter()
    for _ in range(n):
        tb.inside(state, -5.0)
    line("sway_query_time", (time.perf_counter() - t0) / n * 1e3, "ms")
    t0 = time.perf_counter()
    for _ in range(n):
        tb.decide_inside(state)
    line("sway_decide_time", (time.perf_counter() - t0) / n * 1e3, "ms")
    t0 = time.perf_counter()
    res = adversarial_6dof(tb, count=200, seed=3, box=SWAY_BOX, initial="trim", batch=1000)
    for key in ("states", "starts_outside_target", "histories_per_state", "traces", "docked",
                "missed", "collided", "claim_violations"):
        line(f"adversarial_6dof_sway_{key}", res[key], "")
    line("adversarial_6dof_sway_worst_dock_distance", res["worst_dock_distance"], "m")
    line("adversarial_6dof_sway_worst_tube_distance", res["worst_tube_distance"], "m")
    line("adversarial_6dof_sway_time", time.perf_counter() - t0, "s")


if __name__ == "__main__":
    chosen = {"dp4": [dp4_cross_check], "library": [library_figures],
              "library_prefixed": [lambda: _library_figures("library_prefixed", True)],
              "library_dp4": [library_dp4], "sway": [sway_figures]}
    for run in chosen.get(sys.argv[1] if sys.argv[1:] else "",
                          [main, dp4_cross_check, library_figures, library_dp4,
                           sway_figures]):
        run()
