"""Campaign specs: built-ins load, bad specs are one-line InputErrors (exit 2 through the CLI)."""

import pytest

from campaign_helpers import SMALL_TOML, cli
from hybridverify.campaign import Campaign, CampaignOptions, builtin_specs, load_spec, \
    parse_spec
from hybridverify.errors import InputError


def test_builtin_specs_load():
    names = builtin_specs()
    assert {"problem3-behind", "problem3-around", "quick", "hydro"} <= set(names)
    spec = load_spec("problem3-behind")
    assert spec.samples == 1000 and spec.polar_current
    assert spec.start["x"].low == -70.0 and spec.start["x"].high == -10.0    # 60 m
    assert spec.start["y"].high - spec.start["y"].low == 40.0                 # x 40 m
    assert spec.current["speed"].high == 0.4
    assert len(load_spec("hydro").derivatives) == 7


@pytest.mark.parametrize("data, message", [
    ({"start": {"hedding_deg": [0, 1]}}, "did you mean `heading_deg`"),
    ({"strat": {}}, "did you mean `start`"),
    ({"start": {"x": [float("nan"), 1.0]}}, "must be finite"),
    ({"start": {"x": [-10.0, -20.0]}}, "inverted"),
    ({"current": {"ucx": 0.1, "speed": [0, 0.4], "direction_deg": 0}}, "either as components"),
    ({"current": {"speed": [0, 0.4]}}, "needs both"),
    ({"hydrodynamics": {"derivatives": ["N_rr", "Nr"]}}, "did you mean `N_r`"),
    ({"hydrodynamics": {"derivatives": ["N_r"], "range": 0.9}}, "fraction"),
    ({"sampler": {"method": "sobel"}}, "did you mean `sobol`"),
    ({"sampler": {"samples": 0}}, "samples"),
    ({"start": {"x": [0, 1]}, "sampler": {"grid": {"y": 3}}}, "does not vary"),
])
def test_bad_specs_are_input_errors(data, message):
    with pytest.raises(InputError, match=message):
        parse_spec(data, source="bad.toml")


def test_rov_faster_than_the_final_approach_is_rejected():
    spec = parse_spec({"start": {"x": [-50.0, -40.0]}, "rov": {"surge": [0.2, 1.2]}})
    with pytest.raises(InputError, match="final_surge"):
        Campaign("problem3", spec, CampaignOptions())


def test_unknown_falsify_target_suggests_a_property():
    spec = parse_spec({"start": {"x": [-50.0, -40.0]}})
    with pytest.raises(InputError, match="did you mean `docked`"):
        Campaign("problem3", spec, CampaignOptions(falsify="dockd"))


def test_cli_spec_errors_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(SMALL_TOML.replace("x = [-50.0, -42.0]", "x = [-42.0, -50.0]"))
    typo = tmp_path / "typo.toml"
    typo.write_text(SMALL_TOML.replace("[start]", "[start]\nhedding_deg = [0.0, 10.0]"))
    nan = tmp_path / "nan.toml"
    nan.write_text(SMALL_TOML.replace("y = [-4.0, 4.0]", "y = [nan, 4.0]"))
    results = tmp_path / "done"
    results.mkdir()
    (results / "results.csv").write_text("run,index\nk,0\n")
    for args, message in [
        (["problem3", "--over", str(bad)], "inverted"),
        (["problem3", "--over", str(typo)], "did you mean `heading_deg`"),
        (["problem3", "--over", str(nan)], "finite"),
        (["problem3", "--over", "quik"], "did you mean `quick`"),
        (["problem3", "--over", "quick", "--grid", "x=3"], "missing: y"),
        (["problem3", "--over", "quick", "--samples", "0"], "at least 1"),
        (["problem3", "--over", "quick", "--out", str(results)], "--resume"),
        (["thermostat", "--over", "quick"], "no vehicle maneuvers"),
    ]:
        p = cli("campaign", *args, "--out", str(tmp_path / "o")) if "--out" not in args \
            else cli("campaign", *args)
        assert p.returncode == 2, (args, p.stderr)
        assert message in p.stderr, (args, p.stderr)
        assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr


def test_executor_choice_is_checked_when_the_options_are_built():
    from dataclasses import replace
    with pytest.raises(InputError, match=r"unknown executor `dsk` \(did you mean `dask`\?\)"):
        CampaignOptions(executor="dsk")
    with pytest.raises(InputError, match="choose from local, dask"):
        CampaignOptions(executor="threads")
    with pytest.raises(InputError, match="--scheduler needs --executor dask"):
        CampaignOptions(scheduler="tcp://127.0.0.1:8786")
    with pytest.raises(InputError, match="unknown executor"):
        replace(CampaignOptions(), executor="dsk")          # replace() re-checks
    assert CampaignOptions(executor="dask", scheduler="tcp://127.0.0.1:8786").executor == "dask"
