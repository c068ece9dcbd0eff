"""Bounds on range pairs and boxes (hybridverify.schema): one pair check, the bound named."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass

import pytest

from hybridverify import schema as S
from hybridverify.errors import InputError
from hybridverify.schema import FieldError, Place


@dataclass(frozen=True, kw_only=True)
class Bounded:
    speed: tuple[float, float] | None = S.range_pair(None, scalar=True, optional=True, ge=0.0)
    angle: tuple[float, float] = S.range_pair((0.0, 1.0), gt=-180.0, le=180.0)
    area: tuple | None = S.box(None, 2, optional=True, ge=-1.0, lt=1.0)

    def __post_init__(self) -> None:
        S.validate_fields(self)


def _error(text: str) -> InputError:
    with pytest.raises(InputError) as err:
        S.load(Bounded, tomllib.loads(text), Place(file="doc.toml", source=S.SourceMap(text)))
    return err.value


@pytest.mark.parametrize("text, message, line", [
    ("speed = [-0.5, 1.0]\n", "speed must be >= 0, got [-0.5, 1]", 1),
    ("speed = -0.5\n", "speed must be >= 0, got -0.5", 1),
    ("\nangle = [-180.0, 0.0]\n", "angle must be in (-180, 180], got [-180, 0]", 2),
    ("angle = [0.0, 190.0]\n", "angle must be in (-180, 180], got [0, 190]", 1),
    ("area = [[0.0, 0.5], [-2.0, 0.0]]\n", "area on y must be in [-1, 1), got [-2, 0]", 1),
    ("area = [[0.0, 1.0], [0.0, 0.5]]\n", "area on x must be in [-1, 1), got [0, 1]", 1),
    # the box checks each axis as a pair: the same messages for shape and finiteness
    ("area = [[0.0, nan], [0.0, 0.5]]\n", "area on x must be finite, got nan", 1),
    ("area = [[0.0], [0.0, 0.5]]\n", "area on x must be [lo, hi], got [0.0]", 1),
    ("area = [[0.5, 0.0], [0.0, 0.5]]\n", "inverted area on x: lo 0.5 > hi 0", 1),
])
def test_bounds_on_both_ends_are_named_and_located(text, message, line):
    e = _error(text)
    key = text.split("=")[0].strip()
    assert e.message == message
    assert e.location == f"top level key `{key}`, line {line}"


def test_values_within_the_bounds_load():
    d = S.load(Bounded, {"speed": 0.0, "angle": [-179.0, 180.0],
                         "area": [[-1.0, 0.5], [0.0, 0.99]]}, Place(file="doc.toml"))
    assert d.speed == (0.0, 0.0) and d.angle == (-179.0, 180.0)
    assert d.area == ((-1.0, 0.5), (0.0, 0.99))


def test_python_construction_checks_the_same_bounds():
    with pytest.raises(FieldError, match=r"speed must be >= 0, got \[-1, 0\]"):
        Bounded(speed=(-1.0, 0.0))
    with pytest.raises(FieldError, match=r"area on y must be in \[-1, 1\), got \[0, 2\]"):
        Bounded(area=((0.0, 0.5), (0.0, 2.0)))


def test_a_file_written_again_is_read_again_for_its_lines(tmp_path):
    p = tmp_path / "doc.toml"
    for text in ("speed = -1.0\n", "\n\n\nspeed = -1.0\n"):
        p.write_text(text)
        with pytest.raises(InputError) as err:
            S.load(Bounded, tomllib.loads(text), Place(file=str(p)))
        assert err.value.location == f"top level key `speed`, line {text.count(chr(10))}"
