"""`validate --sample-per-nps K`: K situations of each n_ps in the campaign's configuration
(and its id only when asked for), never together with --sample, and a real campaign with
kairos whose per-n_ps table has K runs at each n_ps."""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl import __version__
from gisdsl.campaign.run import CampaignConfig, campaign_id
from gisdsl.campaign.sites import SiteSource
from gisdsl.campaign.store import Store
from gisdsl.check import load
from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
SITE = ROOT / "examples" / "product_a.gis"
# product_a at 3 scenes: 60, 45, 18 and 3 situations at n_ps = 1, 2, 3, 4
STRATA = ("--planners", "kairos", "--nps", "1,2,3,4", "--scenes", "3", "--sample-per-nps", "5")


def test_a_configuration_without_a_stratified_sample_hashes_as_before_it_existed():
    config = CampaignConfig.of(("kairos",), (4, 6), 250, 1, 10.0, gpp="published")  # as before
    before = json.dumps({"model": "m", "config": {
        "planners": ["kairos"], "nps": [4, 6], "scenes": 250, "seed": 1, "timeout": 10.0,
        "sample": None, "memory_mb": None}, "gisdsl": __version__}, sort_keys=True)
    assert "sample_per_nps" not in config.as_json()
    assert campaign_id("m", config) == hashlib.sha256(before.encode()).hexdigest()[:16]
    strata = CampaignConfig.of(("kairos",), (4, 6), 250, 1, 10.0, sample_per_nps=20,
                               gpp="published")
    assert campaign_id("m", strata) != campaign_id("m", config)
    assert CampaignConfig.from_json(strata.as_json()) == strata


def test_a_configuration_samples_all_n_ps_together_or_each_on_its_own_not_both():
    with pytest.raises(ValueError, match="not both"):
        CampaignConfig.of(("kairos",), (4,), 250, 1, 10.0, sample=60, sample_per_nps=20)


def test_a_site_source_plans_k_of_each_n_ps_and_names_the_n_ps_that_have_fewer():
    source = SiteSource(load(SITE), (1, 2, 3, 4), 3, seed=1, per_nps=5)
    assert source.population_by_nps() == {1: 60, 2: 45, 3: 18, 4: 3}
    assert source.drawn_by_nps() == {1: 5, 2: 5, 3: 5, 4: 3} and source.count() == 18
    assert Counter(s.n_ps for s in source.situations()) == source.drawn_by_nps()
    assert source.short_strata() == {4: 3} and source.population() == 126


@pytest.mark.parametrize("as_json", [False, True])
def test_sample_and_sample_per_nps_together_are_exit_2_before_anything_is_written(tmp_path, as_json):
    db = tmp_path / "r.sqlite"
    result = CliRunner().invoke(cli, ["validate", str(SITE), "--sample", "60",
                                      "--sample-per-nps", "20", "--db", str(db),
                                      *(["--json"] if as_json else [])])
    assert result.exit_code == 2, result.output
    assert "--sample and --sample-per-nps are two ways of sampling: give one" in result.output
    assert "--sample-per-nps 20 draws 20 at each n_ps" in result.output
    assert "Traceback" not in result.output and not db.exists()
    if as_json:
        assert json.loads(result.output)["ok"] is False


@pytest.fixture(scope="module")
def stratified(tmp_path_factory):
    """A stratified campaign with kairos on product_a, its JSON and what stderr said."""
    folder = tmp_path_factory.mktemp("strata")
    db = folder / "r.sqlite"
    args = ["validate", str(SITE), *STRATA, "--db", str(db), "--quiet", "--jobs", "2"]
    result = CliRunner().invoke(cli, [*args, "--json",
                                                      "--report", str(folder / "report")])
    assert result.exit_code in (0, 1), result.output
    return db, folder / "report", json.loads(result.stdout), args


def test_a_stratified_campaign_plans_k_situations_at_each_n_ps_and_all_of_a_smaller_one(stratified):
    db, _, report, _ = stratified
    assert report["complete"] and report["stored"] == report["total"] == 18
    cells = {c["n_ps"]: c["runs"] for c in report["cells"] if c["planner"] == "kairos"}
    assert cells == {1: 5, 2: 5, 3: 5, 4: 3, None: 18}
    sample = report["sample"]
    assert sample["stratified"] and sample["per_nps"] == 5 and sample["fewer_than_asked"] == [4]
    assert [(s["n_ps"], s["drawn"], s["population"], s["every_one"]) for s in sample["strata"]] == [
        (1, 5, 60, False), (2, 5, 45, False), (3, 5, 18, False), (4, 3, 3, True)]
    with Store(db) as store:
        runs = store.runs(report["campaign"])
    assert Counter(r.n_ps for r in runs) == {1: 5, 2: 5, 3: 5, 4: 3}
    assert all(r.val_ok is True for r in runs if r.status == "solved")
    assert report["config"]["sample_per_nps"] == 5 and report["config"]["sample"] is None


def test_the_stratified_campaign_resumes_from_its_resume_command_with_nothing_left(stratified):
    db, _, report, args = stratified
    assert "--sample-per-nps 5" in report["resume"] and "--sample " not in report["resume"]
    again = CliRunner().invoke(cli, [*args, "--json"])
    assert again.exit_code in (0, 1) and json.loads(again.stdout)["skipped"] == 18
    assert json.loads(again.stdout)["campaign"] == report["campaign"]


def test_the_report_and_results_say_the_sample_was_k_at_each_n_ps(stratified):
    db, folder, report, _ = stratified
    md = (folder / "report.md").read_text()
    assert "- planned: a stratified sample, 5 situations at each n_ps (n_ps = 4 has 3: every one)" in md
    assert "| sample | 5 per n_ps |" in md and "sample_per_nps" not in md
    assert "n_ps = 4: 3 of 3 (every one: fewer than 5)" in md
    assert "Planned: a stratified sample" in (folder / "index.html").read_text()
    listed = CliRunner().invoke(cli, ["results", str(db)])
    assert listed.exit_code == 0 and "5 per n_ps" in listed.output
    shown = CliRunner().invoke(cli, ["results", str(db), "--campaign", report["campaign"]])
    assert "18 situations sampled from 126, 5 at each n_ps" in shown.output


def test_validate_announces_the_stratified_sample_and_the_n_ps_that_have_fewer(tmp_path):
    result = CliRunner().invoke(cli, [
        "validate", str(SITE), *STRATA[:-1], "2", "--nps", "4", "--db", str(tmp_path / "r.sqlite")])
    assert result.exit_code in (0, 1), result.output
    assert "2 situations (2 per n_ps, sampled from 3) x 1 planner = 2 runs" in result.stderr
    assert "note: n_ps" not in result.stderr  # n_ps = 4 has 3, more than 2
    result = CliRunner().invoke(cli, [
        "validate", str(SITE), *STRATA, "--nps", "4", "--db", str(tmp_path / "r.sqlite")])
    assert ("note: n_ps = 4 has only 3 situations, fewer than --sample-per-nps 5: every one "
            "of them is planned") in result.stderr
