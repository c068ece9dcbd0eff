"""`hybridverify list`: the built-in problems (and example automata), one line each."""

from __future__ import annotations

import argparse
import json
import tomllib

from hybridverify.automata import builtin_names


def register(sub) -> None:
    p = sub.add_parser("list", help="list the built-in problems and example automata")
    p.add_argument("--json", action="store_true", help="print a JSON list")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    rows = []
    for name, path in builtin_names().items():
        with open(path, "rb") as fh:
            meta = tomllib.load(fh).get("automaton", {})
        with open(path, "rb") as fh:
            ncases = len(tomllib.load(fh).get("case", []))
        kind = "problem" if "problems" in str(path) or "automata" in str(path.parent.name) \
            else "example"
        rows.append({"name": name, "kind": kind, "cases": ncases,
                     "description": meta.get("description", ""), "file": str(path)})
    if args.json:
        print(json.dumps(rows, indent=2))
    else:
        width = max(len(r["name"]) for r in rows)
        for r in rows:
            print(f"{r['name']:<{width}}  {r['kind']:<7}  {r['cases']} case(s)  {r['description']}")
    return 0
