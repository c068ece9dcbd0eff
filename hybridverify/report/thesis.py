"""Our results beside the thesis' Tables 6.2-6.6 (docked, time, final distance, offsets).

Syntax:   rows = compare(case_results); means = mean_distance(rows)
Inputs:   case results (:class:`~hybridverify.check.results.CaseResult`, or their JSON dicts),
          the thesis tables in ``hybridverify/data/reference/thesis-tables.toml`` (package data).
Outputs:  one :class:`ComparisonRow` per case (the thesis' row, or None for a case the thesis
          does not have), and the mean final distance over the docked cases against the
          thesis' mean (0.068 m over its 15 docking cases: the issue's target is to beat it).
Notes:    the final distance is sqrt(offset_y^2 + offset_z^2) at the latch (x = 0 in the ROV
          frame), as in section 6.3.1.  A case is matched by problem number and case number.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache
from importlib import resources
from typing import Any

__all__ = ["ThesisCase", "ComparisonRow", "load_tables", "thesis_case", "problem_number",
           "compare", "mean_distance", "thesis_mean_distance"]

_FIELDS = ("docked", "time", "distance", "offset_y", "offset_z")


@dataclass(frozen=True)
class ThesisCase:
    """One row of Tables 6.2-6.6 (with its set-up from Table 6.1)."""

    problem: int
    case: int
    docked: bool
    time: float | None
    distance: float | None
    offset_y: float | None
    offset_z: float | None
    note: str = ""
    setup: tuple[tuple[str, Any], ...] = ()

    @property
    def table(self) -> str:
        """The thesis table that holds this row (problem p -> Table 6.(p+1))."""
        return f"6.{self.problem + 1}"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["setup"] = dict(self.setup)
        d["table"] = self.table
        return d


@lru_cache(maxsize=1)
def load_tables() -> tuple[ThesisCase, ...]:
    """All rows of the thesis tables, in file order (package data, read once)."""
    text = (resources.files("hybridverify.data.reference")
            .joinpath("thesis-tables.toml").read_text(encoding="utf-8"))
    data = tomllib.loads(text)
    out = []
    for row in data.get("case", []):
        res = row.get("result", {})
        setup = tuple((k, v) for k, v in row.items()
                      if k not in ("problem", "case", "result", "note"))
        out.append(ThesisCase(
            problem=int(row["problem"]), case=int(row["case"]), docked=bool(res.get("docked")),
            time=_num(res.get("time")), distance=_num(res.get("distance")),
            offset_y=_num(res.get("offset_y")), offset_z=_num(res.get("offset_z")),
            note=str(row.get("note", "")), setup=setup))
    return tuple(out)


def _num(v: Any) -> float | None:
    return None if v is None else float(v)


def problem_number(name: str | int | None) -> int | None:
    """The thesis problem number of a problem name (``problem3`` -> 3), or None."""
    if isinstance(name, int):
        return name
    if name is None:
        return None
    m = re.fullmatch(r"(?:problem|p)[-_ ]?(\d+)", str(name).strip().lower())
    return int(m.group(1)) if m else None


def thesis_case(problem: str | int, case: str | int) -> ThesisCase | None:
    """The thesis row of a problem and case, or None when the thesis has none."""
    p = problem_number(problem)
    try:
        c = int(case)
    except (TypeError, ValueError):
        return None
    for row in load_tables():
        if row.problem == p and row.case == c:
            return row
    return None


def thesis_mean_distance(problem: str | int | None = None) -> float:
    """Mean final distance over the thesis' docking cases (all problems, or one)."""
    p = problem_number(problem) if problem is not None else None
    values = [r.distance for r in load_tables()
              if r.docked and r.distance is not None and (p is None or r.problem == p)]
    return sum(values) / len(values) if values else math.nan


@dataclass(frozen=True)
class ComparisonRow:
    """Our result for one case beside the thesis' (``thesis`` is None when it has no row)."""

    problem: str
    case: str
    label: str
    docked: bool
    time: float | None
    distance: float | None
    offset_y: float | None
    offset_z: float | None
    outcome: str
    thesis: ThesisCase | None

    @property
    def in_thesis(self) -> bool:
        return self.thesis is not None

    @property
    def distance_delta(self) -> float | None:
        """Our final distance minus the thesis' (negative: closer to the dock centre)."""
        if self.thesis is None or self.distance is None or self.thesis.distance is None:
            return None
        return self.distance - self.thesis.distance

    @property
    def time_delta(self) -> float | None:
        if self.thesis is None or self.time is None or self.thesis.time is None:
            return None
        return self.time - self.thesis.time

    def to_dict(self) -> dict[str, Any]:
        return {"problem": self.problem, "case": self.case, "label": self.label,
                "ours": {"docked": self.docked, "outcome": self.outcome, "time": self.time,
                         "distance": self.distance, "offset_y": self.offset_y,
                         "offset_z": self.offset_z},
                "thesis": None if self.thesis is None else
                {k: getattr(self.thesis, k) for k in _FIELDS} | {"table": self.thesis.table},
                "distance_delta": self.distance_delta, "time_delta": self.time_delta}


def _get(case: Any, key: str) -> Any:
    if isinstance(case, dict):
        if key == "dock_time":
            return case.get("dock_time")
        return case.get(key)
    return getattr(case, key, None)


def compare(cases: Iterable[Any]) -> list[ComparisonRow]:
    """Our results beside the thesis' rows, one per case, in the order given.

    ``cases`` are CaseResults (or their ``to_json()`` dicts).
    """
    rows = []
    for c in cases:
        problem = str(_get(c, "problem"))
        case = str(_get(c, "case"))
        docked = bool(_get(c, "docked"))
        rows.append(ComparisonRow(
            problem=problem, case=case, label=str(_get(c, "label") or ""), docked=docked,
            time=_get(c, "dock_time"), distance=_get(c, "final_distance"),
            offset_y=_get(c, "offset_y"), offset_z=_get(c, "offset_z"),
            outcome=str(_get(c, "outcome")), thesis=thesis_case(problem, case)))
    return rows


def mean_distance(rows: Sequence[ComparisonRow]) -> dict[str, Any]:
    """Mean final distance over the docking cases, ours against the thesis'.

    The comparison set is the cases the thesis docked that are among ``rows``: ``ours`` is
    our mean over those we docked too, ``thesis`` the thesis' mean over the same cases.
    ``ours_all`` is our mean over every docked row (cases the thesis does not have included).
    ``reference`` is the thesis' mean over all its 15 docking cases (0.068 m), and
    ``complete`` says whether the comparison covers all of them, all docked by us: only then
    is ``beats_reference`` the issue's target.
    """
    matched = [r for r in rows if r.thesis is not None and r.thesis.docked]
    both = [r for r in matched if r.docked and r.distance is not None]
    missed = [f"{r.problem} case {r.case}" for r in matched if not r.docked]
    ours = [r.distance for r in both]
    theirs = [r.thesis.distance for r in both if r.thesis.distance is not None]
    every = [r.distance for r in rows if r.docked and r.distance is not None]
    reference = thesis_mean_distance()
    n_reference = sum(1 for r in load_tables() if r.docked)
    ours_mean = sum(ours) / len(ours) if ours else None
    complete = len(both) == n_reference and not missed
    thesis_mean = sum(theirs) / len(theirs) if theirs else None
    return {
        "ours": ours_mean,
        "thesis": thesis_mean,
        "cases": len(both),
        "thesis_docking_cases": len(matched),
        "missed": missed,
        "ours_all": sum(every) / len(every) if every else None,
        "ours_all_cases": len(every),
        "reference": reference,
        "reference_cases": n_reference,
        "complete": complete,
        "beats_reference": (ours_mean is not None and ours_mean < reference) if complete
        else None,
        "beats_thesis_on_these": (None if ours_mean is None or thesis_mean is None or missed
                                  else ours_mean < thesis_mean),
    }
