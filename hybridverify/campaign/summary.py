"""The campaign summary: counts, worst cases and the falsification result, as JSON and
Markdown (``summary.json``, ``summary.md`` in the output directory)."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from typing import Any

from hybridverify.search.runner import ERROR_OUTCOMES
from hybridverify.check.results import clean_json
from hybridverify.verdicts import Status


def _worst(rows: Sequence[Mapping[str, Any]], column: str, largest: bool = False):
    vals = [(r[column], r) for r in rows if isinstance(r.get(column), float)
            and math.isfinite(r[column])]
    if not vals:
        return None
    value, row = (max if largest else min)(vals, key=lambda t: t[0])
    return {"value": value, "run": row["run"], "outcome": row.get("outcome")}


def build_summary(*, info: Mapping[str, Any], rows: Sequence[Mapping[str, Any]],
                  properties: Sequence[str], falsification: Mapping[str, Any] | None,
                  timing: Mapping[str, Any]) -> dict[str, Any]:
    """The summary document (plain data)."""
    outcomes = Counter(str(r.get("outcome")) for r in rows)
    verdicts = Counter(str(r.get("verdict")) for r in rows
                       if r.get("outcome") not in ERROR_OUTCOMES)
    done = len(rows)
    failed = [r for r in rows if r.get("outcome") in ERROR_OUTCOMES]
    props = {}
    for name in properties:
        c = Counter(str(r.get(f"v_{name}")) for r in rows
                    if r.get("outcome") not in ERROR_OUTCOMES)
        props[name] = {**{s.value: c.get(s, 0) for s in Status},
                       "worst_margin": _worst(rows, f"m_{name}")}
    completed = done - len(failed)
    return clean_json({
        **info,
        "runs": {"planned": info.get("planned"), "done": done, "completed": completed,
                 "failed": len(failed)},
        "outcomes": dict(sorted(outcomes.items())),
        "verdicts": dict(sorted(verdicts.items())),
        "fraction_docked": (outcomes.get("docked", 0) / completed) if completed else None,
        "properties": props,
        "metrics": {"largest_final_distance": _worst(rows, "final_distance", largest=True),
                    "smallest_min_dist_rov": _worst(rows, "min_dist_rov"),
                    "longest_dock_time": _worst(rows, "dock_time", largest=True)},
        "failures": [{"run": r["run"], "outcome": r.get("outcome"), "error": r.get("error")}
                     for r in failed[:20]],
        "falsification": falsification,
        "timing": dict(timing),
    })


def _fmt(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def summary_markdown(s: Mapping[str, Any]) -> str:
    """The summary as a Markdown page."""
    lines = [f"# Campaign `{s.get('campaign')}` over {s.get('problem')}", ""]
    if s.get("description"):
        lines += [str(s["description"]), ""]
    r = s["runs"]
    lines += [f"- base case: {s.get('base_case')}; sampler: {s.get('sampler')} "
              f"(seed {s.get('seed')}); executor: {s.get('executor')}",
              f"- runs: {r['done']} of {r['planned']} planned recorded, {r['completed']} "
              f"completed, {r['failed']} failed (error, timeout or crash)",
              f"- fraction docked: {_fmt(s.get('fraction_docked'))}",
              f"- varied: " + ", ".join(f"{d[0]} in [{d[1]:g}, {d[2]:g}] {d[3]}"
                                        for d in s.get("space", {}).get("dims", [])), ""]
    lines += ["## Outcomes", "", "| outcome | runs |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in s["outcomes"].items()]
    lines += ["", "## Verdicts", "", "| verdict | runs |", "|---|---|"]
    lines += [f"| {k} | {v} |" for k, v in s["verdicts"].items()]
    lines += ["", "## Properties", "",
              "| property | " + " | ".join(Status) + " | worst margin | run |",
              "|---|---|---|---|---|---|"]
    for name, p in s["properties"].items():
        w = p.get("worst_margin") or {}
        counts = " | ".join(str(p[st]) for st in Status)
        lines.append(f"| {name} | {counts} | {_fmt(w.get('value'))} | {w.get('run', '-')} |")
    lines += ["", "## Metrics", "", "| metric | value | run | outcome |", "|---|---|---|---|"]
    for name, m in s["metrics"].items():
        m = m or {}
        lines.append(f"| {name} | {_fmt(m.get('value'))} | {m.get('run', '-')} | "
                     f"{m.get('outcome', '-')} |")
    if s.get("failures"):
        lines += ["", "## Failed runs", ""]
        lines += [f"- `{f['run']}` {f['outcome']}: {f['error']}" for f in s["failures"]]
    f = s.get("falsification")
    if f:
        lines += ["", f"## Falsification of `{f['target']}`", "",
                  f"- target: {f['description']}",
                  f"- budget {f['budget']} runs, spent {f['new_runs']} in {f['generations']} "
                  f"generations of {f['population']} (seeded from the worst samples)",
                  f"- worst case: {f.get('worst_text')} (run `{f.get('worst_run')}`, "
                  f"{'a violation' if f.get('violated') else 'no violation found'})", ""]
        if f.get("command"):
            lines += ["Reproduce it:", "", "```sh", f["command"], "```"]
        if f.get("note"):
            lines += ["", f["note"]]
    t = s.get("timing", {})
    lines += ["", "## Timing", "",
              f"- this invocation: {t.get('new_runs')} new runs in {_fmt(t.get('wall_s'))} s "
              f"({_fmt(t.get('runs_per_min'))} runs/min); {t.get('resumed_runs')} runs taken "
              "from the results file", ""]
    lines += ["## Files", ""] + [f"- `{k}`: {v}" for k, v in s.get("files", {}).items()]
    return "\n".join(lines) + "\n"
