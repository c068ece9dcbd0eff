"""The one schema (hybridverify.schema) and the one data-file resolver (hybridverify.data_files)."""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

from hybridverify import schema as S
from hybridverify.data_files import DataFile, builtin_data_files, resolve_data_file
from hybridverify.errors import InputError
from hybridverify.schema import FieldError, Place


@dataclass(frozen=True, kw_only=True)
class Inner:
    gain: float = S.number(1.0, gt=0.0)
    mode: str = S.choice("fast", ("fast", "slow"), what="inner mode")

    def __post_init__(self) -> None:
        S.validate_fields(self)


@dataclass(frozen=True, kw_only=True)
class Item:
    name: str = S.string()
    weight: float = S.number(1.0, ge=0.0, le=10.0)


@dataclass(frozen=True, kw_only=True)
class Doc:
    radius: float = S.number(0.5, gt=0.0)
    limit: float | None = S.number(None, optional=True, le=2.0)
    count: int = S.integer(3, ge=1, le=9)
    enabled: bool = S.flag(False)
    label: str = S.string("x", nonempty=True)
    position: tuple[float, float, float] = S.vector((0.0, 0.0, 0.0), 3)
    poles: tuple[float, ...] = S.vector((), lt=0.0)
    span: tuple[float, float] = S.range_pair((0.0, 1.0))
    fixed_or_range: tuple[float, float] | None = S.range_pair(None, scalar=True, optional=True)
    area: tuple | None = S.box(None, 2, optional=True)
    tags: tuple[str, ...] = S.strings((), choices=("a", "b"), unique=True, what="tag")
    inner: Inner = S.table(Inner)
    item: tuple[Item, ...] = S.table_list(Item)
    extra: dict = S.free_table()
    levels: dict[str, int] = S.mapping(S.integer(ge=1), what="level")
    angle: float | None = S.number(None, optional=True, key="angle_deg", convert=math.radians)

    def __post_init__(self) -> None:
        S.validate_fields(self)
        if self.limit is not None and self.limit < self.radius:
            raise FieldError("limit must be at least radius", key="limit")


TEXT = """\
radius = 1.0
count = 2
tags = ["a"]

[inner]
gain = 2.0

[[item]]
name = "first"
weight = 3.0

[[item]]
name = "second"
weight = 4.0
"""


def compose(body: str) -> str:
    """TEXT with ``body``: a table appended, or top-level keys put first (replacing theirs)."""
    if body.startswith("["):
        return TEXT + "\n" + body
    key = body.split("=")[0].strip()
    return body + "".join(line + "\n" for line in TEXT.splitlines()
                          if not line.startswith(key + " ="))


def load_text(text: str, file: str = "doc.toml") -> Doc:
    return S.load(Doc, tomllib.loads(text), Place(file=file, source=S.SourceMap(text)))


def error_of(text: str) -> InputError:
    with pytest.raises(InputError) as err:
        load_text(text)
    return err.value


def line_of(text: str, marker: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if marker in line)


def test_a_valid_document_gets_canonical_values_and_defaults():
    d = load_text(TEXT + '\n[levels]\nx = 2\n')
    assert d.radius == 1.0 and d.count == 2 and isinstance(d.count, int)
    assert d.position == (0.0, 0.0, 0.0) and d.span == (0.0, 1.0) and d.limit is None
    assert d.inner == Inner(gain=2.0) and d.inner.mode == "fast"
    assert [i.name for i in d.item] == ["first", "second"] and d.item[1].weight == 4.0
    assert d.tags == ("a",) and d.levels == {"x": 2} and d.extra == {}
    assert load_text("angle_deg = 90\n").angle == pytest.approx(math.pi / 2)
    assert load_text("fixed_or_range = 2\n").fixed_or_range == (2.0, 2.0)


@pytest.mark.parametrize("body, message, marker, hint", [
    ("radius = 0.0\n", "radius must be positive, got 0", "radius =", None),
    ("radius = nan\n", "radius must be finite, got nan", "radius =", "nan and inf"),
    ("radius = inf\n", "radius must be finite, got inf", "radius =", None),
    ('radius = "big"\n', 'radius must be a number, got "big"', "radius =", None),
    ("limit = 3.0\n", "limit must be <= 2, got 3", "limit =", None),
    ("count = 0\n", "count must be in [1, 9], got 0", "count =", None),
    ("count = 1.5\n", "count must be an integer, got 1.5", "count =", None),
    ("count = true\n", "count must be an integer, got true", "count =", None),
    ("enabled = 1\n", "enabled must be true or false, got 1", "enabled =", None),
    ('label = " "\n', "label is empty", "label =", None),
    ("label = 3\n", "label must be a string, got 3", "label =", None),
    ("position = [1.0, 2.0]\n", "position must be a list of three numbers", "position =",
     "for example position = [0.0, 0.0, 0.0]"),
    ("position = [1.0, nan, 2.0]\n", "position entry must be finite, got nan", "position =",
     None),
    ("poles = [-1.0, 2.0]\n", "poles entry must be < 0, got 2", "poles =", None),
    ("span = [2.0, 1.0]\n", "span is inverted: [2, 1]", "span =", "write [1, 2]"),
    ("span = [nan, 1.0]\n", "span must be finite, got nan", "span =", None),
    ("span = [1.0]\n", "span must be [lo, hi]", "span =", None),
    ("fixed_or_range = [3, 1]\n", "fixed_or_range is inverted", "fixed_or_range =", None),
    ("area = [[0.0, 1.0], [2.0, -2.0]]\n", "inverted area on y: lo 2 > hi -2", "area =", None),
    ('tags = ["c"]\n', "unknown tag `c`", "tags =", "one of a, b"),
    ('tags = ["a", "a"]\n', "`a` is listed twice in tag", "tags =", None),
    ("radus = 1.0\n", "unknown top-level key `radus`", "radus =", "did you mean `radius`?"),
    ("extra = { a = [1.0, nan] }\n", "extra.a contains the non-finite number nan", "extra =",
     None),
    ("[levels]\nx = 0\n", "level `x` must be >= 1, got 0", "x = 0", None),
    ("limit = 0.1\n", "limit must be at least radius", "limit =", None),
])
def test_every_kind_rejects_bad_values_at_the_key_line(body, message, marker, hint):
    e = error_of(text := compose(body))
    assert message in e.message, e.one_line()
    assert e.file == "doc.toml"
    assert f"line {line_of(text, marker)}" in e.location, e.one_line()
    if hint is not None:
        assert e.hint and hint in e.hint, e.one_line()


def test_nested_tables_and_elements_are_located_by_path_label_and_line():
    text = TEXT.replace("gain = 2.0", "gian = 2.0")
    e = error_of(text)
    assert e.message == "unknown key `gian`" and e.hint == "did you mean `gain`?"
    assert e.location == f"[inner] key `gian`, line {line_of(text, 'gian')}"
    text = TEXT.replace("weight = 4.0", "weight = 40.0")
    e = error_of(text)
    assert e.message == "weight must be in [0, 10], got 40"
    assert e.location == f"[[item]] #2 (second) key `weight`, line {line_of(text, 'weight = 40')}"
    text = TEXT.replace('name = "second"\n', "")
    e = error_of(text)
    assert e.message == "[[item]] has no `name`"
    assert e.location == f"[[item]] #2, line {line_of(text, 'weight = 4.0') - 1}"
    e = error_of(TEXT.replace("[inner]\ngain = 2.0", 'inner = { mode = "slo" }'))
    assert e.message == "unknown inner mode `slo`" and e.hint == "did you mean `slow`?"
    assert "[inner] key `mode`, line 5" == e.location


def test_a_table_where_an_array_of_tables_is_due_is_named():
    e = error_of(TEXT.replace("[[item]]", "[item]", 1).split("[[item]]")[0])
    assert e.message == "`item` must be an array of tables, written [[item]]"


def test_without_a_source_map_the_file_is_read_for_the_line(tmp_path):
    p = tmp_path / "doc.toml"
    p.write_text(TEXT.replace("weight = 3.0", "weight = -3.0"))
    with pytest.raises(InputError) as err:
        S.load(Doc, tomllib.loads(p.read_text()), Place(file=str(p)))
    assert err.value.location.endswith(f"line {line_of(p.read_text(), 'weight = -3.0')}")


def test_a_mapping_from_python_code_keeps_a_fixed_location():
    with pytest.raises(InputError) as err:
        S.load(Inner, {"gain": -1.0}, Place(fixed="maneuver `x`"))
    assert err.value.location == "maneuver `x`" and "gain must be positive" in err.value.message


def test_python_construction_runs_the_same_checks_as_a_file():
    assert Inner(gain=3).gain == 3.0 and isinstance(Inner(gain=3).gain, float)
    with pytest.raises(ValueError, match="gain must be positive") as err:
        Inner(gain=0.0)
    assert isinstance(err.value, FieldError) and err.value.key == "gain"
    with pytest.raises(FieldError) as err:
        Doc(inner={"gain": float("nan")})
    assert "finite" in err.value.message
    assert Doc(inner={"gain": 2.0}).inner == Inner(gain=2.0)
    with pytest.raises(FieldError, match="inverted"):
        Doc(span=(1.0, 0.0))


def test_declared_keys_follow_the_file_names():
    assert S.declared_keys(Doc)[-1] == "angle_deg" and "angle" not in S.declared_keys(Doc)


def test_read_toml_locates_syntax_errors_and_missing_files(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('a = 1\nb = "unterminated\n')
    with pytest.raises(InputError) as err:
        S.read_toml(p, what="the spec")
    assert err.value.message.startswith("TOML syntax error") and "line 2" in err.value.location
    with pytest.raises(InputError, match="the spec not found"):
        S.read_toml(tmp_path / "none.toml", what="the spec")
    doc, lines = S.read_toml(_write(tmp_path, "[t]\nk = 1\n"), what="the spec")
    assert doc == {"t": {"k": 1}} and lines.line("t", None, "k") == 2


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "ok.toml"
    p.write_text(text)
    return p


def test_source_map_moved_to_a_leaf_and_is_re_exported():
    from hybridverify.automata.tomlpos import SourceMap as Old
    from hybridverify.source_map import SourceMap
    assert Old is SourceMap is S.SourceMap


# -- the resolver --------------------------------------------------------------------------
def test_resolver_answers_every_kind_with_one_type(tmp_path):
    for kind, name in (("automaton", "problem5"), ("automaton", "thermostat"),
                       ("reach spec", "docking"), ("campaign spec", "quick")):
        found = resolve_data_file(name, kind)
        assert isinstance(found, DataFile) and found.builtin == name and found.name == name
        assert found.path == builtin_data_files(kind)[name] and found.path.is_file()
    p = _write(tmp_path, "[model]\n")
    found = resolve_data_file(str(p), "reach spec")
    assert found == DataFile("reach spec", p, None) and found.name == "ok"


def test_resolver_errors_name_the_close_match_or_the_missing_file(tmp_path):
    with pytest.raises(InputError) as err:
        resolve_data_file("dockng", "reach spec")
    assert err.value.message == "no reach spec file or built-in reach spec named `dockng`"
    assert err.value.hint == "did you mean `docking`?"
    with pytest.raises(InputError) as err:
        resolve_data_file("zzzz", "campaign spec")
    assert "built-in campaign specs: " in err.value.hint and "quick" in err.value.hint
    with pytest.raises(InputError) as err:
        resolve_data_file(tmp_path / "none.toml", "automaton")
    assert err.value.message == "automaton file not found"
    assert err.value.file == str(tmp_path / "none.toml")
    with pytest.raises(ValueError):
        builtin_data_files("figure")


def test_every_layer_uses_the_one_resolver():
    from hybridverify.automata import resolve_path
    from hybridverify.campaign.campaign_spec import resolve_spec
    from hybridverify.reach import builtin_names
    assert resolve_path("problem1") == resolve_data_file("problem1", "automaton").path
    assert resolve_spec("quick") == resolve_data_file("quick", "campaign spec").path
    assert builtin_names() == sorted(builtin_data_files("reach spec"))
