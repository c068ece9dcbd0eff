"""Reading a campaign's output directory for the report (``check --campaign DIR``).

Syntax:   camp = load_campaign("campaigns/quick", "problem5")
Outputs:  {"dir": str, "summary": the parsed summary.json, "markdown": summary.md's text,
          "maps": {"map_start" | "map_current": PNG bytes}} (maps that exist).
Errors:   InputError when the directory holds no readable summary.json and summary.md, when
          summary.json lacks a field the report shows or holds one of the wrong type (see
          :func:`check_summary`), or when it is the campaign of another problem.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from hybridverify.errors import InputError

__all__ = ["MAP_NAMES", "check_summary", "load_campaign"]

MAP_NAMES = ("map_start", "map_current")


#: The run counters of ``hybridverify campaign``'s summary (``runs`` as a table).
RUN_COUNTERS = ("planned", "done", "completed", "failed")


def _is_count(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _bad(path: Path, key: str, wanted: str, value: Any) -> InputError:
    shown = json.dumps(value) if not isinstance(value, float) or math.isfinite(value) \
        else repr(value)
    return InputError(f"`{key}` must be {wanted}, got {shown[:40]}", file=str(path),
                      hint="rerun `hybridverify campaign` to rewrite summary.json")


def check_summary(summary: Any, path: Path) -> None:
    """InputError (naming ``path``, the key and the fix) unless the fields of ``summary.json``
    that the report shows have their types: ``problem`` and ``campaign`` text, ``runs`` a
    count or a table of counts (``planned``, ``done``, ``completed``, ``failed``),
    ``fraction_docked`` null or a number in [0, 1], ``outcomes`` a table of counts."""
    if not isinstance(summary, Mapping):
        raise InputError("summary.json must hold a JSON object", file=str(path),
                         hint="give the --out directory of `hybridverify campaign`")
    for key in ("problem", "campaign", "runs", "fraction_docked", "outcomes"):
        if key not in summary:
            raise InputError(f"summary.json has no `{key}`", file=str(path),
                             hint="rerun `hybridverify campaign` to rewrite summary.json")
    for key in ("problem", "campaign"):
        if not isinstance(summary[key], str) or not summary[key]:
            raise _bad(path, key, "a name", summary[key])
    runs = summary["runs"]
    if isinstance(runs, Mapping):
        for name, v in runs.items():
            if name not in RUN_COUNTERS:
                raise _bad(path, "runs", "a table of " + ", ".join(RUN_COUNTERS),
                           {name: v})
            if not (_is_count(v) or (name == "planned" and v is None)):
                raise _bad(path, f"runs.{name}", "a whole number >= 0", v)
        if "done" not in runs:
            raise InputError("summary.json has no `runs.done`", file=str(path),
                             hint="rerun `hybridverify campaign` to rewrite summary.json")
    elif not _is_count(runs):
        raise _bad(path, "runs", "a whole number >= 0 (or a table of run counters)", runs)
    fraction = summary["fraction_docked"]
    if fraction is not None and not (isinstance(fraction, (int, float))
                                     and not isinstance(fraction, bool)
                                     and 0.0 <= fraction <= 1.0):
        raise _bad(path, "fraction_docked", "null or a number in [0, 1]", fraction)
    outcomes = summary["outcomes"]
    if not isinstance(outcomes, Mapping):
        raise _bad(path, "outcomes", "a table of outcome counts", outcomes)
    for name, v in outcomes.items():
        if not _is_count(v):
            raise _bad(path, f"outcomes.{name}", "a whole number >= 0", v)


def load_campaign(directory: Path | str, problem: str) -> dict[str, Any]:
    """A campaign's summary and maps from its output directory (InputError when it is not one,
    or is another problem's)."""
    d = Path(directory)
    path = d / "summary.json"
    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
        text = (d / "summary.md").read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError, ValueError):
        raise InputError("not a campaign output directory (no readable summary.json and "
                         "summary.md)", file=str(d),
                         hint="give the --out directory of `hybridverify campaign`") from None
    check_summary(summary, path)
    if summary.get("problem") != problem:
        raise InputError(f"the campaign is of `{summary.get('problem')}`, not `{problem}`",
                         file=str(path), hint="give a campaign of the checked problem")
    maps = {}
    for name in MAP_NAMES:
        png = d / f"{name}.png"
        if png.is_file():
            maps[name] = png.read_bytes()
    return {"dir": str(d), "summary": summary, "markdown": text, "maps": maps}
