"""Reading a campaign's output directory for the report (``check --campaign DIR``).

Syntax:   camp = load_campaign("campaigns/quick", "problem5")
Outputs:  {"dir": str, "summary": the parsed summary.json, "markdown": summary.md's text,
          "maps": {"map_start" | "map_current": PNG bytes}} (maps that exist).
Errors:   InputError when the directory holds no readable summary.json and summary.md, or
          is the campaign of another problem.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from hybridverify.errors import InputError

__all__ = ["MAP_NAMES", "load_campaign"]

MAP_NAMES = ("map_start", "map_current")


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
    if summary.get("problem") != problem:
        raise InputError(f"the campaign is of `{summary.get('problem')}`, not `{problem}`",
                         file=str(path), hint="give a campaign of the checked problem")
    maps = {}
    for name in MAP_NAMES:
        png = d / f"{name}.png"
        if png.is_file():
            maps[name] = png.read_bytes()
    return {"dir": str(d), "summary": summary, "markdown": text, "maps": maps}
