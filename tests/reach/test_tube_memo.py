"""The per-process memos of a tube build (docs/simulation.md, "Per-process memos"): a tube built
through them is bit-identical to a fresh build, and a changed file or parameter misses them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from hybridverify.data_files import resolve_data_file
from hybridverify.reach import load_spec, reach_spec
from hybridverify.reach import membership
from hybridverify.reach.membership import Enclosure
from hybridverify.reach.reach_spec import parse_spec
from hybridverify.reach.tube import Tube
from hybridverify.schema import read_toml

CURRENTS = [(0.0, 0.0), (0.17, -0.08), (-0.06, 0.21)]


def _clear() -> None:
    reach_spec._PARSED.clear()
    membership._EXPONENTIALS.clear()


def _fresh_spec(name: str):
    """The spec as load_spec computed it before the memo: read, parse, validate."""
    path = resolve_data_file(name, "reach spec").path
    data, lines = read_toml(path, what="the reach spec")
    return parse_spec(data, file=str(path), default_name=path.stem, lines=lines)


def _states(tube: Tube, count: int = 40) -> np.ndarray:
    rng = np.random.default_rng(5)
    n = tube.model.n
    s = np.zeros((count, n))
    s[:, 0] = rng.uniform(-12.0, 0.0, count)
    s[:, 1] = rng.uniform(-3.0, 3.0, count)
    s[:, 2] = rng.uniform(-0.6, 0.6, count)
    if n > 3:
        s[:, 3:] = rng.uniform(-0.1, 0.1, (count, n - 3))
    return s


def _same_enclosure(a: Enclosure, b: Enclosure) -> None:
    for name in ("E", "directions", "delta"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.tobytes() == y.tobytes(), name
    assert a.step == b.step and a.beta == b.beta


@pytest.mark.parametrize("name", ["docking", "docking_held", "docking_6dof"])
def test_tube_through_the_memos_is_bit_identical_to_a_fresh_build(name: str) -> None:
    fresh = []
    for cur in CURRENTS:                 # each built with empty memos
        _clear()
        fresh.append(Tube(_fresh_spec(name).with_overrides(current_nominal=cur)))
    _clear()
    memo = [Tube(load_spec(name).with_overrides(current_nominal=cur)) for cur in CURRENTS]
    assert len(membership._EXPONENTIALS) == 1       # one A, step, horizon: built once
    for f, m in zip(fresh, memo):
        assert f.spec == m.spec and f.spec.digest() == m.spec.digest()
        _same_enclosure(f.enclosure, m.enclosure)
        states = _states(f)
        ins_f, mar_f = f.inside_many(states)
        ins_m, mar_m = m.inside_many(states)
        assert ins_f.tobytes() == ins_m.tobytes() and mar_f.tobytes() == mar_m.tobytes()
        assert [f.decide_inside(s) for s in states] == [m.decide_inside(s) for s in states]
    # the currents give different tubes (the check above compares something that varies)
    assert fresh[0].enclosure.delta.tobytes() != fresh[1].enclosure.delta.tobytes() or \
        fresh[0].spec.digest() != fresh[1].spec.digest()


def test_slices_through_the_memos_are_identical() -> None:
    spec = _fresh_spec("docking_held").with_overrides(current_nominal=(0.12, 0.05))
    _clear()
    fresh = Tube(spec).slices
    Tube(spec.with_overrides(current_nominal=(0.0, 0.1)))       # fills the memo
    memo = Tube(spec).slices
    assert [s.to_dict() for s in fresh] == [s.to_dict() for s in memo]
    assert [s.inside.tobytes() for s in fresh] == [s.inside.tobytes() for s in memo]


def test_spec_memo_returns_the_fresh_spec_and_misses_a_changed_file(tmp_path: Path) -> None:
    _clear()
    first = load_spec("docking_held")
    assert load_spec("docking_held") is first
    assert first == _fresh_spec("docking_held")
    src = resolve_data_file("docking_held", "reach spec").path
    text = Path(src).read_text(encoding="utf-8")
    copy = tmp_path / "held.toml"
    copy.write_text(text, encoding="utf-8")
    same = load_spec(copy)
    assert same is not first and same.source == str(copy)      # another file, its own entry
    assert "T = 5.0" in text
    copy.write_text(text.replace("T = 5.0", "T = 4.0", 1), encoding="utf-8")
    changed = load_spec(copy)
    assert changed.horizon == 4.0 and same.horizon == 5.0
    copy.write_text("not toml [", encoding="utf-8")
    with pytest.raises(Exception):
        load_spec(copy)


def test_enclosure_memo_misses_a_changed_step_or_horizon() -> None:
    _clear()
    base = Tube(load_spec("docking"))
    s, T = base.spec.options.step, base.spec.horizon
    for step, horizon in ((s, T), (s / 2, T), (s, T / 2)):
        membership._EXPONENTIALS.clear()
        fresh = Enclosure.build(base.strategy, horizon, step)
        Enclosure.build(base.strategy, T, s)          # another entry in the memo
        memo = Enclosure.build(base.strategy, horizon, step)
        _same_enclosure(fresh, memo)
    assert len(membership._EXPONENTIALS) == 2
    a = Enclosure.build(base.strategy, T, s)
    b = Enclosure.build(base.strategy, T / 2, s)
    assert a.E.shape != b.E.shape
    a.E[0, 0, 0] = 7.0                 # a caller's copy: the memo's arrays are not touched
    assert Enclosure.build(base.strategy, T, s).E[0, 0, 0] == 1.0
