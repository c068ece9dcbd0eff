"""`check --campaign DIR`: a campaign's summary and maps go into the safety report."""

import copy
import json

import pytest

from hybridverify.errors import InputError
from hybridverify.report.figures import margin_figure
from hybridverify.report.campaign_output import load_campaign
from hybridverify.report.render import write_report


def campaign_dir(tmp_path, problem):
    d = tmp_path / "camp"
    d.mkdir()
    summary = {"problem": problem, "campaign": "quick", "runs": 8, "fraction_docked": 0.875,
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


def test_campaign_of_another_problem_or_no_campaign_is_refused(tmp_path):
    d = campaign_dir(tmp_path, "problem3")
    with pytest.raises(InputError, match="problem3"):
        load_campaign(d, "problem1")
    with pytest.raises(InputError, match="not a campaign"):
        load_campaign(tmp_path, "problem1")
