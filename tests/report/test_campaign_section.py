"""`check --campaign DIR`: a campaign's summary and maps go into the safety report."""

import copy
import json

import pytest

from hybridverify.errors import InputError
from hybridverify.report.figures import margin_figure
from hybridverify.report.campaign_output import load_campaign
from hybridverify.report.render import write_report


def campaign_dir(tmp_path, problem, runs=8):
    d = tmp_path / "camp"
    d.mkdir()
    summary = {"problem": problem, "campaign": "quick", "runs": runs, "fraction_docked": 0.875,
               "outcomes": {"docked": 7, "missed": 1}}
    (d / "summary.json").write_text(json.dumps(summary))
    (d / "summary.md").write_text("# Campaign quick\n\n8 runs, 7 docked, 1 missed\n")
    import numpy as np
    (d / "map_start.png").write_bytes(margin_figure(np.arange(3.0), np.ones(3), "map"))
    return d


def test_campaign_summary_and_map_are_in_the_report(problem1_result, tmp_path):
    result = copy.copy(problem1_result)
    result.campaigns = [load_campaign(campaign_dir(tmp_path, result.problem), result.problem)]
    paths = write_report(result, tmp_path / "rep", ("html", "md"))
    md = open(paths["md"]).read()
    html = open(paths["html"]).read()
    assert "Campaigns" in md and "7 docked, 1 missed" in html
    assert "campaign1-map_start.png" in md
    assert json.loads(open(paths["json"]).read())["campaigns"][0]["runs"] == 8


def test_a_campaign_that_counts_its_runs_in_a_table_shows_the_runs_done(problem1_result,
                                                                        tmp_path):
    """A real campaign's summary.json holds ``runs`` as a table of counters."""
    result = copy.copy(problem1_result)
    runs = {"planned": 8, "done": 8, "completed": 7, "failed": 1}
    result.campaigns = [load_campaign(campaign_dir(tmp_path, result.problem, runs),
                                      result.problem)]
    md = open(write_report(result, tmp_path / "rep", ("md",))["md"]).read()
    assert "### Campaign quick: 8 runs" in md and "planned" not in md.split("Campaign quick")[1][:40]


def test_campaign_of_another_problem_or_no_campaign_is_refused(tmp_path):
    d = campaign_dir(tmp_path, "problem3")
    with pytest.raises(InputError, match="problem3"):
        load_campaign(d, "problem1")
    with pytest.raises(InputError, match="not a campaign"):
        load_campaign(tmp_path, "problem1")


@pytest.mark.parametrize("change, key", [
    ({"runs": "x"}, "`runs` must be a whole number"),
    ({"runs": True}, "`runs` must be a whole number"),
    ({"runs": -1}, "`runs` must be a whole number"),
    ({"runs": {"done": 1.5}}, "`runs.done` must be a whole number"),
    ({"runs": {"planned": 4}}, "no `runs.done`"),
    ({"runs": {"done": 2, "skipped": 1}}, "`runs` must be a table of planned, done"),
    ({"fraction_docked": "most"}, "`fraction_docked` must be null or a number in [0, 1]"),
    ({"fraction_docked": 1.5}, "`fraction_docked` must be null or a number in [0, 1]"),
    ({"outcomes": ["docked"]}, "`outcomes` must be a table of outcome counts"),
    ({"outcomes": {"docked": "7"}}, "`outcomes.docked` must be a whole number"),
    ({"campaign": 3}, "`campaign` must be a name"),
    ({"problem": None}, "`problem` must be a name"),
    ({"runs": None, "drop": "runs"}, "summary.json has no `runs`"),
])
def test_malformed_summary_is_one_input_error_naming_file_and_key(tmp_path, change, key):
    d = campaign_dir(tmp_path, "problem1")
    summary = json.loads((d / "summary.json").read_text())
    drop = change.pop("drop", None)
    summary.update(change)
    if drop:
        del summary[drop]
    (d / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(InputError) as exc:
        load_campaign(d, "problem1")
    line = exc.value.one_line()
    assert key in line and str(d / "summary.json") in line and "\n" not in line
    assert "rerun `hybridverify campaign`" in line


def test_summary_that_is_not_an_object_is_refused(tmp_path):
    d = campaign_dir(tmp_path, "problem1")
    (d / "summary.json").write_text("[1, 2]")
    with pytest.raises(InputError, match="must hold a JSON object"):
        load_campaign(d, "problem1")


def test_summary_as_the_campaign_command_writes_it_loads(tmp_path):
    d = campaign_dir(tmp_path, "problem1")
    summary = json.loads((d / "summary.json").read_text())
    summary.update(runs={"planned": 8, "done": 8, "completed": 8, "failed": 0},
                   fraction_docked=None)
    (d / "summary.json").write_text(json.dumps(summary))
    assert load_campaign(d, "problem1")["summary"]["runs"]["done"] == 8
