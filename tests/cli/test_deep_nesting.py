"""Deeply nested guards and properties through the real CLI (`python -m hybridverify check FILE`).

Beyond the declared depth (hybridverify.automata.expr.MAX_DEPTH) an expression is bad input:
one line naming the file, the key, the line and the column, exit 2, no traceback (it used to
be a RecursionError traceback and exit 1).  Up to it, the check runs as for the flat text.
"""

from pathlib import Path

import pytest
from file_edits import edited

from hybridverify.automata.expr import MAX_DEPTH

ROOT = Path(__file__).resolve().parents[2]
GOOD = (ROOT / "hybridverify/data/automata/problem1.toml").read_text()
GUARD = 'guard = "maneuver_done"'
NUMERIC_GUARD = 'guard = "x_rel >= 0"'
FORMULA = 'formula = "eventually latched"'


def _with(old: str, new: str) -> str:
    return edited(GOOD, old, new)


DEEP = {
    "guard in 5000 parentheses": (_with(GUARD, 'guard = "' + "(" * 5000 + "maneuver_done"
                                        + ")" * 5000 + '"'), "key `guard`"),
    "property in 5000 parentheses": (_with(FORMULA, 'formula = "' + "(" * 5000
                                           + "eventually latched" + ")" * 5000 + '"'),
                                     "key `formula`"),
    "guard under 5000 nots": (_with(GUARD, 'guard = "' + "not " * 5000 + 'maneuver_done"'),
                              "key `guard`"),
    "guard under 5000 minus signs": (_with(NUMERIC_GUARD, 'guard = "' + "- " * 5000
                                           + 'x_rel >= 0"'), "key `guard`"),
    "property under 5000 nots": (_with(FORMULA, 'formula = "' + "not " * 5000
                                       + 'eventually latched"'), "key `formula`"),
    "property under 5000 always": (_with(FORMULA, 'formula = "' + "always " * 5000
                                         + 'latched"'), "key `formula`"),
}


@pytest.mark.parametrize("name", sorted(DEEP))
def test_deep_nesting_is_a_one_line_input_error(name, cli, tmp_path):
    text, key = DEEP[name]
    path = tmp_path / "deep.toml"
    path.write_text(text)
    code, out, err = cli("check", path, "--no-report")
    assert code == 2, err
    assert "Traceback" not in err and "RecursionError" not in err
    lines = [line for line in err.strip().splitlines() if line.strip()]
    assert len(lines) == 1, err
    line = lines[0]
    assert f"nested deeper than {MAX_DEPTH} levels" in line
    assert "deep.toml" in line and key in line and ", line " in line and ", column " in line
    assert len(line) < 600                   # the 10,000-character text is quoted shortened


def test_nesting_up_to_the_limit_checks_as_the_flat_text(cli, tmp_path):
    flat = tmp_path / "flat.toml"
    flat.write_text(GOOD)
    deep = tmp_path / "deep.toml"
    pairs = (MAX_DEPTH - 10) // 2          # trees about MAX_DEPTH - 10 levels deep
    deep.write_text(GOOD.replace(GUARD, 'guard = "' + "(" * 5 + "not not " * pairs
                                 + "maneuver_done" + ")" * 5 + '"', 1)
                    .replace(NUMERIC_GUARD, 'guard = "' + "- - " * pairs + 'x_rel >= 0"', 1)
                    .replace(FORMULA, 'formula = "' + "not not " * pairs
                             + '(eventually latched)"', 1))
    code_flat, out_flat, err_flat = cli("check", flat, "--case", "1", "--no-report")
    code_deep, out_deep, err_deep = cli("check", deep, "--case", "1", "--no-report")
    assert "Traceback" not in err_deep, err_deep
    assert code_deep == code_flat, err_deep
    assert out_flat.strip() and out_deep.replace("deep.toml", "flat.toml") == out_flat
