"""`gisdsl validate` and `gisdsl results` on bad input and narrow outputs, without running a
planner: a results file is filled by hand."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.campaign.store import CampaignInfo, Run, Store
from gisdsl.cli import cli

ROOT = Path(__file__).resolve().parents[2]
SITE = str(ROOT / "examples" / "product_a.gis")
NPS = (4, 6, 8, 10, 12)
PLANNERS = ("kairos", "lpg", "aries")
IDS = ("8109dcd0a1b2c3d4", "8109dcd0ffffeeee")  # two ids that share a long prefix


@pytest.fixture
def db(tmp_path) -> Path:
    path = tmp_path / "results.sqlite"
    config = {"planners": list(PLANNERS), "nps": list(NPS), "scenes": 250, "seed": 1,
              "timeout": 10.0, "sample": 60, "memory_mb": None}
    with Store(path) as store:
        for ident in IDS:
            store.open_campaign(CampaignInfo(ident, "grippers", "examples/grippers_extended.gis",
                                             "0" * 64, config, 180, "2024-01-01T00:00:00",
                                             9_308_000))
            for n in NPS:
                for s in range(12):
                    sid = f"{n}-{s}"
                    store.add(ident, Run(sid, n, s, "kairos", 1, "solved", 1.7, 10.0, 5))
                    store.add(ident, Run(sid, n, s, "lpg", 1, "error", 4.8,
                                         message="LPG gave up after its restarts"))
                    store.add(ident, Run(sid, n, s, "aries", 1, "timeout", 14.0))
    return path


def invoke(*args: str, columns: int | None = None):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": None if columns is None
                                                    else str(columns)})


def table_lines(text: str) -> list[str]:
    """The lines of the tables (a title naming a long path may be longer: piped text is never
    wrapped)."""
    return [line for line in text.splitlines() if line[:1] in "┏┃┡│├└" or "(equation" in line]


def test_results_at_80_columns_lists_every_campaign_id_whole(db):
    result = invoke("results", str(db), columns=80)
    assert result.exit_code == 0, result.output
    assert max(map(len, table_lines(result.output))) <= 80 and "…" not in result.output
    for ident in IDS:
        assert ident in result.output


def test_results_of_one_campaign_at_80_columns_shows_every_wilson_interval_whole(db):
    result = invoke("results", str(db), "--campaign", IDS[0], columns=80)
    assert result.exit_code == 0, result.output
    assert max(map(len, table_lines(result.output))) <= 80 and "…" not in result.output
    assert "100 [94.0–100]" in result.output and "0 [0–6.0]" in result.output
    assert "100 [75.8–100]" in result.output  # kairos at one n_ps: 12 of 12


def test_piped_tables_without_columns_are_as_wide_as_they_need(db):
    result = invoke("results", str(db), "--campaign", IDS[0])
    assert result.exit_code == 0, result.output
    assert "| n_ps=12 |" not in result.output and "n_ps=12" in result.output  # the wide layout
    assert any(len(line) > 120 for line in result.output.splitlines())
    assert "…" not in result.output


def test_results_say_which_planners_solved_nothing_and_why(db):
    result = invoke("results", str(db), "--campaign", IDS[0])
    assert "solved nothing: lpg (error in 60 of 60 runs" in result.output
    assert "aries (timeout in 60 of 60 runs)" in result.output


def test_an_ambiguous_campaign_prefix_says_so_and_a_unique_one_is_taken(db):
    assert invoke("results", str(db), "--campaign", "8109").exit_code == 2
    result = invoke("results", str(db), "--campaign", "8109dcd0f", "--json")
    assert result.exit_code == 0 and json.loads(result.output)["campaign"] == IDS[1]


def test_an_unknown_planner_gets_a_did_you_mean_and_the_command_that_lists_planners(tmp_path):
    result = invoke("validate", SITE, "--planners", "kairo", "--db", str(tmp_path / "r.sqlite"))
    assert result.exit_code == 2
    assert "did you mean 'kairos'?" in result.output
    assert "`gisdsl planners`" in result.output and "plugins" not in result.output


def test_a_missing_results_file_hints_at_the_command_that_makes_one(tmp_path):
    result = invoke("results", str(tmp_path / "nope.sqlite"))
    assert result.exit_code == 2
    assert f"--db {tmp_path / 'nope.sqlite'}` first, or check the path" in result.output


def test_a_file_that_is_not_a_results_file_gets_a_hint_for_results_and_not_for_db(tmp_path):
    notes = tmp_path / "notes.txt"
    notes.write_text("not a database, " * 100)
    result = invoke("results", str(notes))
    assert result.exit_code == 2 and "give --db" not in result.output
    assert "hint:" in result.output and "Traceback" not in result.output


@pytest.mark.parametrize("where", ["missing folder", "under a file"])
def test_an_unwritable_csv_file_is_exit_2_with_the_reason_and_a_hint(db, tmp_path, where):
    target = (tmp_path / "no" / "such" / "x.csv" if where == "missing folder"
              else db / "x.csv")
    result = invoke("results", str(db), "--csv", str(target))
    assert result.exit_code == 2, result.output
    assert f"cannot write {target}:" in result.output and "hint:" in result.output
    assert "Traceback" not in result.output


def test_an_unwritable_report_folder_is_exit_2_with_the_reason_and_a_hint(db):
    result = invoke("results", str(db), "--campaign", IDS[0], "--report", str(db / "report"))
    assert result.exit_code == 2, result.output
    assert f"cannot write {db / 'report'}: {db} is a file, not a folder" in result.output
    assert "hint: give --report a folder" in result.output


def test_validate_checks_the_report_folder_before_planning_anything(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    db = tmp_path / "r.sqlite"
    result = invoke("validate", SITE, "--planners", "kairos", "--nps", "1", "--scenes", "1",
                    "--db", str(db), "--report", str(blocker / "report"), "--quiet")
    assert result.exit_code == 2 and f"cannot write {blocker / 'report'}" in result.output
    assert not db.exists()


def test_a_results_file_under_a_file_is_exit_2_naming_that_file(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    result = invoke("validate", SITE, "--planners", "kairos", "--nps", "1", "--scenes", "1",
                    "--db", str(blocker / "r.sqlite"), "--quiet")
    assert result.exit_code == 2 and f"{blocker} is a file, not a folder" in result.output


def test_validate_takes_the_timeout_and_memory_limits_of_plan(tmp_path):
    db = str(tmp_path / "r.sqlite")
    assert "x>=0.1" in invoke("validate", SITE, "--timeout", "0.05", "--db", db).output
    assert "x>=16" in invoke("validate", SITE, "--memory", "15", "--db", db).output
    # 0.1 s and 16 MiB pass the options: what fails then is the planner's name.
    result = invoke("validate", SITE, "--timeout", "0.1", "--memory", "16", "--db", db,
                    "--planners", "kairo")
    assert result.exit_code == 2 and "unknown planner 'kairo'" in result.output


def test_an_n_ps_past_the_process_is_exit_2_with_the_range_the_site_has(tmp_path):
    product_a = Path(__file__).resolve().parents[2] / "examples" / "product_a.gis"
    result = CliRunner().invoke(cli, ["validate", str(product_a), "--nps", "5",
                                      "--db", str(tmp_path / "r.sqlite")])
    assert result.exit_code == 2
    assert "its process has 4 steps, so n_ps is from 1 to 4" in result.output
    assert "--nps 1,2,3,4" in result.output


def test_found_csv_exports_every_improving_plan_of_each_run_beside_the_runs_csv(tmp_path):
    """The table found_plan as CSV: one row per plan of a run's stream, in the order found,
    with its campaign, situation and planner; a run without a stream has no row."""
    import csv

    from gisdsl.campaign.store import FoundPlanRow

    path = tmp_path / "results.sqlite"
    config = {"planners": ["portfolio:kairos+lpg", "aries"], "nps": [4], "scenes": 1,
              "seed": 1, "timeout": 10.0, "sample": None, "memory_mb": None}
    with Store(path) as store:
        store.open_campaign(CampaignInfo(IDS[0], "grippers", "g.gis", "0" * 64, config, 2,
                                         "2024-01-01T00:00:00", 2))
        store.add(IDS[0], Run("4-0", 4, 0, "portfolio:kairos+lpg", 1, "solved", 3.0, 40.0, 9),
                  (FoundPlanRow("4-0", "portfolio:kairos+lpg", 0, 0.5, 55.0, 11, True, False,
                                False),
                   FoundPlanRow("4-0", "portfolio:kairos+lpg", 1, 2.25, 40.0, 9, True, True,
                                True)))
        store.add(IDS[0], Run("4-0", 4, 0, "aries", 1, "timeout", 10.0))
    plans, runs = tmp_path / "plans.csv", tmp_path / "runs.csv"
    result = invoke("results", str(path), "--found-csv", str(plans), "--csv", str(runs))
    assert result.exit_code == 0, result.output
    assert "2 plans written to" in result.output and "2 runs written to" in result.output
    rows = list(csv.reader(plans.open(newline="")))
    assert rows == [["campaign", "situation", "planner", "rank", "time", "makespan",
                     "n_actions", "val_ok", "floor_ok", "valid"],
                    [IDS[0], "4-0", "portfolio:kairos+lpg", "0", "0.5", "55.0", "11", "True",
                     "False", "False"],
                    [IDS[0], "4-0", "portfolio:kairos+lpg", "1", "2.25", "40.0", "9", "True",
                     "True", "True"]]
    again = invoke("results", str(path), "--campaign", IDS[0], "--found-csv", "-")
    assert again.exit_code == 0 and again.output == plans.read_text()


def test_both_csv_tables_on_the_standard_output_is_bad_input(db):
    result = invoke("results", str(db), "--csv", "-", "--found-csv", "-")
    assert result.exit_code == 2 and "write one of them into a file" in result.output
