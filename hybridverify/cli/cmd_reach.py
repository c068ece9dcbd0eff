"""`hybridverify reach SPEC|NAME`: compute, summarize, plot and query a reach tube.

    hybridverify reach docking [--json]                    summary (times, extents, areas, cone)
    hybridverify reach docking --plot DIR                  figures like thesis 5.2 and 5.3
    hybridverify reach docking --query x,y,psi,r --time T  {"inside": bool, "margin": float}
    hybridverify reach docking --query-file FILE           CSV rows x,y,psi,r,t -> JSON list
Overrides: --semantics at|by, --current-nominal ucx,vcy, --current-bound bx,by, --horizon T,
--rov-surge U, --k K, --radius RHO.  Bad values raise InputError (exit 2).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import sys
from pathlib import Path

from hybridverify.cli.args import floats, number
from hybridverify.errors import InputError


def register(subparsers) -> None:
    p = subparsers.add_parser("reach", help="backward reach tube of a docking reach spec",
                              description=__doc__,
                              formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", metavar="SPEC|NAME", help="a reach/*.toml path or a built-in name")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    p.add_argument("--plot", metavar="DIR", help="write figures (fig5_2.png, fig5_3.png, ...)")
    p.add_argument("--query", metavar="x,y,psi,r", help="one ROV-frame state")
    p.add_argument("--time", metavar="T", help="query time t in [-T, 0] (default -T)")
    p.add_argument("--query-file", metavar="FILE", help="CSV rows x,y,psi,r,t")
    p.add_argument("--semantics", choices=("at", "by"))
    p.add_argument("--current-nominal", metavar="ucx,vcy")
    p.add_argument("--current-bound", metavar="bx,by")
    p.add_argument("--horizon", metavar="T")
    p.add_argument("--rov-surge", metavar="U")
    p.add_argument("--k", metavar="K")
    p.add_argument("--radius", metavar="RHO")
    p.add_argument("--no-cache", action="store_true", help="recompute, do not use the cache")
    p.set_defaults(func=run)


def _spec(args):
    from hybridverify.reach import load_spec
    spec = load_spec(args.spec)
    kw = {}
    if args.semantics:
        kw["semantics"] = args.semantics
    if args.current_nominal is not None:
        kw["current_nominal"] = tuple(floats(args.current_nominal, 2, "--current-nominal"))
    if args.current_bound is not None:
        kw["current_bound"] = tuple(floats(args.current_bound, 2, "--current-bound"))
    for name, flag in (("horizon", "--horizon"), ("rov_surge", "--rov-surge"), ("k", "--k"),
                       ("radius", "--radius")):
        v = getattr(args, name)
        if v is not None:
            kw[name] = number(v, flag)
    return spec.with_overrides(**kw) if kw else spec


def _read_queries(path: str, n: int) -> tuple[list, list]:
    try:
        text = Path(path).read_text()
    except OSError as exc:
        raise InputError(f"cannot read query file: {exc.strerror}", file=path) from None
    states, times = [], []
    for lineno, row in enumerate(csv.reader(text.splitlines()), start=1):
        if not row or all(not c.strip() for c in row) or row[0].lstrip().startswith("#"):
            continue
        if len(row) != n + 1:
            if lineno == 1 and not _is_number(row[0]):
                continue   # a header line
            raise InputError(f"expected {n + 1} values ({n} state entries and t), got "
                             f"{len(row)}", file=path, location=f"line {lineno}")
        try:
            vals = [float(c) for c in row]
        except ValueError:
            if lineno == 1:
                continue
            raise InputError("values must be numbers", file=path,
                             location=f"line {lineno}") from None
        if not all(math.isfinite(v) for v in vals):
            raise InputError("values must be finite", file=path, location=f"line {lineno}")
        states.append(vals[:n])
        times.append(vals[n])
    return states, times


def _is_number(s: str) -> bool:
    try:
        float(s)
        return True
    except ValueError:
        return False


def _print_summary(s: dict) -> None:
    m = s["model"]
    c = m["coefficients"]
    print(f"reach tube `{s['name']}`: semantics {s['semantics']}, horizon {s['horizon']:g} s")
    print(f"model {m['dynamics']}: U = {m['surge']:g} m/s (water), u_rov = {m['rov_surge']:g} "
          f"m/s; r' = a r + c|r|r + b delta with a = {c['a']:.4f}, c = {c['c']:.4f}, "
          f"b = {c['b']:.4f}; limit {m['control_limit']:.4f}")
    print(f"current {m['current_nominal']} +/- {m['current_bound']} m/s ({m['current_shape']}); "
          f"target sqrt(x^2+y^2+{m['k']:g} psi^2) <= {m['radius']:g} m")
    print(f"slices at psi = {s['slice_at']['psi']:g}, r = {s['slice_at']['r']:g} "
          "(certified inner approximation):")
    for sl in s["slices"]:
        if sl["x"] is None:
            print(f"  t = {sl['t']:6.2f} s: empty")
        else:
            print(f"  t = {sl['t']:6.2f} s: x in [{sl['x'][0]:.2f}, {sl['x'][1]:.2f}], "
                  f"y in [{sl['y'][0]:.2f}, {sl['y'][1]:.2f}], area {sl['area']:.3f} m^2")
    ch = s["cone_heading_deg"]
    print("cone axis heading: " + ("n/a" if ch is None else f"{ch:.2f} deg"))
    cons = s["conservatism"]
    if cons["ratio"] is not None:
        print(f"certified / optimal-control outer estimate area: {cons['ratio']:.3f}")
    if s["compute_seconds"] is not None:
        print(f"computed in {s['compute_seconds']:.2f} s")


def run(args) -> int:
    from hybridverify.reach import compute_tube
    from hybridverify.reach.tube import Tube
    spec = _spec(args)
    if args.time is not None and args.query is None:
        raise InputError("--time goes with --query")
    if args.query is not None or args.query_file is not None:
        tube = Tube(spec)   # membership needs no slices or boundary solves
        n = tube.model.n
        if args.query is not None:
            state = tuple(floats(args.query, n, "--query"))
            t = -spec.horizon if args.time is None else number(args.time, "--time")
            ok, margin = tube.inside(state, t)
            out = {"inside": ok, "margin": round(margin, 9)}
            if spec.hold is not None or spec.mismatch is not None:
                out["claim"] = tube.claim   # what a qualified answer rests on
            print(json.dumps(out))
        if args.query_file is not None:
            states, times = _read_queries(args.query_file, n)
            out = []
            if states:
                ins, mar = tube.inside_many(states, times)
                out = [{"inside": bool(a), "margin": round(float(b), 9)}
                       for a, b in zip(ins, mar)]
            print(json.dumps(out))
        return 0
    tube = compute_tube(spec, cache=not args.no_cache)
    summary = tube.summary()
    if args.plot:
        from hybridverify.reach.plots import plot_tube
        out = Path(args.plot)
        try:
            out.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"cannot create plot directory: {exc.strerror}",
                             file=str(out)) from None
        ucx = spec.current.nominal[0]
        t52 = compute_tube(spec.with_overrides(current_nominal=(ucx, 0.0)),
                           cache=not args.no_cache)
        t53 = compute_tube(spec.with_overrides(current_nominal=(ucx, 0.4)),
                           cache=not args.no_cache)
        files = [plot_tube(t52, out / "fig5_2.png", "Figure 5.2: no nominal current"),
                 plot_tube(t53, out / "fig5_3.png", "Figure 5.3: lateral current 0.4 m/s"),
                 plot_tube(tube, out / f"tube_{spec.name}.png")]
        summary["figures"] = [str(f) for f in files]
    if args.json:
        json.dump(summary, sys.stdout, indent=2, sort_keys=True)
        print()
    else:
        _print_summary(summary)
        for f in summary.get("figures", []):
            print(f"wrote {f}")
    return 0
