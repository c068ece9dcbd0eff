"""Reach spec loading and validation (model data apart from options)."""

from __future__ import annotations

import math

import pytest

from hybridverify.errors import InputError
from hybridverify.reach import builtin_names, load_spec, parse_spec
from hybridverify.vehicles import LAUV


def write(tmp_path, text: str):
    p = tmp_path / "spec.toml"
    p.write_text(text)
    return p


def test_builtin_specs_load():
    names = builtin_names()
    assert {"docking", "docking_lateral04", "docking_kinematic"} <= set(names)
    s = load_spec("docking")
    assert s.horizon == 5.0 and s.semantics == "by"
    assert s.target.k == 0.3 and s.target.radius == 0.5
    assert s.model.surge == 1.0 and s.model.rov_surge == 0.3
    assert s.current.bound == (0.1, 0.1) and s.current.nominal == (0.0, 0.0)
    assert s.model.rudder_limit is None          # the vehicle's fin limit is used
    assert load_spec("docking_lateral04").current.nominal == (0.0, 0.4)


def test_repo_root_symlink_path_loads():
    from pathlib import Path
    root = Path(__file__).resolve().parents[2] / "reach" / "docking.toml"
    assert load_spec(root).name == "docking"
    assert load_spec(root).digest() == load_spec("docking").digest()   # the same spec


def test_unknown_name_suggests_the_close_one():
    with pytest.raises(InputError, match="did you mean `docking`"):
        load_spec("dockng")


def test_unknown_key_is_an_error_with_a_suggestion(tmp_path):
    p = write(tmp_path, "[target]\nradious = 0.5\n")
    with pytest.raises(InputError) as e:
        load_spec(p)
    assert "radious" in str(e.value) and "did you mean `radius`" in str(e.value)
    p = write(tmp_path, "[optoins]\nstep = 0.1\n")
    with pytest.raises(InputError, match="did you mean `options`"):
        load_spec(p)
    p = write(tmp_path, "[options]\nstepp = 0.1\n")
    with pytest.raises(InputError, match="did you mean `step`"):
        load_spec(p)


@pytest.mark.parametrize("body, match", [
    ("[current]\nbound = [nan, 0.1]\n", "finite"),
    ("[current]\nbound = [-0.1, 0.1]\n", "inverted"),
    ("[current]\nbox = [[0.1, -0.1], [0.0, 0.1]]\n", "inverted box"),
    ("[current]\nbox = [[0.0, nan], [0.0, 0.1]]\n", "finite"),
    ("[current]\nnominal = [inf, 0.0]\n", "finite"),
    ("[target]\nradius = 0.0\n", "radius"),
    ("[target]\nk = nan\n", "finite"),
    ("[horizon]\nT = -5.0\n", "horizon"),
    ("[horizon]\nsemantics = \"bye\"\n", "did you mean `by`"),
    ("[model]\nsurge = 0.0\n", "surge"),
    ("[model]\nrudder_limit_deg = 35.0\n", "rudder limit"),
    ("[model]\nturn_rate_limit = 0.2\n", "kinematic"),
    ("[model]\ndynamics = \"lauv-yav\"\n", "did you mean `lauv-yaw`"),
    ("[options]\nstrategy_poles = [-1.0, 2.0, -3.0]\n", "negative"),
    ("[options]\nslice_times = [1.0]\n", "slice_times"),
    ("[current]\nbound = [0.1]\n", "two numbers"),
])
def test_bad_values_are_input_errors(tmp_path, body, match):
    with pytest.raises(InputError, match=match):
        load_spec(write(tmp_path, body))


def test_asymmetric_box_is_centre_plus_symmetric_box(tmp_path):
    s = load_spec(write(tmp_path, "[current]\nnominal = [0.0, 0.2]\n"
                                  "box = [[-0.1, 0.3], [0.0, 0.1]]\n"))
    assert s.current.nominal == pytest.approx((0.1, 0.25))
    assert s.current.bound == pytest.approx((0.2, 0.05))


def test_overrides_are_validated_and_keep_options():
    s = load_spec("docking")
    o = s.with_overrides(semantics="at", current_nominal=(0.0, 0.4), current_bound=(0.05, 0.1),
                         horizon=4.0, rov_surge=0.2, k=0.2, radius=0.6)
    assert (o.semantics, o.horizon, o.model.rov_surge, o.target.k, o.target.radius) == \
        ("at", 4.0, 0.2, 0.2, 0.6)
    assert o.current.nominal == (0.0, 0.4) and o.options == s.options
    assert o.digest() != s.digest()
    for kw in ({"radius": float("nan")}, {"current_bound": (0.1, -0.1)}, {"semantics": "bye"},
               {"horizon": 0.0}):
        with pytest.raises(InputError):
            s.with_overrides(**kw)


def test_digest_is_stable_and_roundtrips():
    from hybridverify.reach.reach_spec import ReachSpec
    s = load_spec("docking")
    assert s.digest() == load_spec("docking").digest()
    assert ReachSpec.from_dict(s.to_dict()).digest() == s.digest()


def test_rudder_limit_defaults_to_the_vehicle(tmp_path):
    from hybridverify.reach.dynamics import DockingModel
    m = DockingModel.from_spec(load_spec("docking"))
    assert m.control_limit == LAUV().fin_limit
    s = parse_spec({"model": {"rudder_limit_deg": 10.0}})
    assert DockingModel.from_spec(s).control_limit == pytest.approx(math.radians(10.0))
