"""Numbers and JSON-like values as the short texts of report cells.

:func:`num` formats a number (``–`` for none or NaN, ``yes``/``no`` for booleans);
:func:`value_text` any JSON-like value compactly (a box as ``name ∈ [lo, hi]`` per axis, a
long numeric list by its count and range, a matrix by its shape); :func:`verdict_cell` a
verdict word as a coloured cell.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from hybridverify.report.blocks import Cell
from hybridverify.verdicts import Status

__all__ = ["VERDICTS", "num", "value_text", "is_box", "is_numeric_list", "verdict_cell",
           "short"]

VERDICTS = tuple(s.value for s in Status)   # cells styled by verdict


def num(v: Any, spec: str = ".4g", unit: str = "") -> str:
    """``v`` formatted with ``spec`` (and `` unit``); ``–`` for None or NaN."""
    if v is None:
        return "–"
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    try:
        x = float(v)
    except (TypeError, ValueError):
        return str(v)
    if not math.isfinite(x):
        return "–" if math.isnan(x) else ("inf" if x > 0 else "-inf")
    return format(x, spec) + (f" {unit}" if unit else "")


def is_box(v: Any) -> bool:
    """A mapping with ``lower`` and ``upper`` lists (and optional ``names``): a state box."""
    return (isinstance(v, Mapping) and {"lower", "upper"} <= set(v)
            and isinstance(v.get("lower"), (list, tuple)))


def _box_text(v: Mapping) -> str:
    lo, hi = list(v["lower"]), list(v["upper"])
    names = list(v.get("names") or [f"x{i}" for i in range(len(lo))])
    return "; ".join(f"{n} ∈ [{num(a)}, {num(b)}]" for n, a, b in zip(names, lo, hi))


def is_numeric_list(v: Any) -> bool:
    return (isinstance(v, (list, tuple)) and len(v) > 0
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v))


def value_text(v: Any, limit: int = 240) -> str:
    """A compact, readable rendering of any JSON-like value."""
    if v is None or isinstance(v, (bool, int, float, np.number, np.bool_)):
        return num(v)
    if isinstance(v, str):
        return v
    if isinstance(v, np.ndarray):
        v = v.tolist()
    if is_box(v):
        return _box_text(v)
    if is_numeric_list(v):
        if len(v) <= 6:
            return "[" + ", ".join(num(x) for x in v) + "]"
        return f"{len(v)} values in [{num(min(v))}, {num(max(v))}]"
    if isinstance(v, (list, tuple)):
        if v and all(is_numeric_list(r) for r in v):
            if len(v) <= 4 and all(len(r) <= 4 for r in v):
                return "[" + "; ".join(", ".join(num(x) for x in r) for r in v) + "]"
            return f"{len(v)}×{len(v[0])} matrix"
        text = ", ".join(value_text(x, limit) for x in v)
    elif isinstance(v, Mapping):
        if "status" in v and len(v) <= 4:
            text = " ".join(str(v[k]) for k in ("status", "margin", "reason") if k in v)
        else:
            text = ", ".join(f"{k}={value_text(x, limit)}" for k, x in v.items())
    else:
        text = str(v)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def verdict_cell(status: Any) -> Cell:
    """A verdict word as a cell styled by it (``–`` for none)."""
    s = str(status) if status is not None else "–"
    return Cell(s, cls=s if s in VERDICTS else None)


def short(text: str, n: int = 70) -> str:
    """``text`` on one line, cut to ``n`` characters with an ellipsis."""
    text = " ".join(str(text).split())
    return text if len(text) <= n else text[: n - 1] + "…"
