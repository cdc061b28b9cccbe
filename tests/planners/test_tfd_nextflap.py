"""TFD and NextFLAP as gisdsl builds them (`gisdsl planners install tfd nextflap`), on real
sites, every plan checked by the real VAL. Skipped where they are not installed, failed
when GISDSL_REQUIRE_PLANNERS names them (CI)."""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners.isolate import TERM_GRACE, grace_for
from planner_testkit import FIXTURES
from test_popf_family import _still_running, plan_site

ROOT = Path(__file__).resolve().parents[2]
PLANNERS = ["tfd", "nextflap"]
VERSIONS = {"tfd": "TFD 0.4 roveri-marco/tfd@20293e9bb7f3",
            "nextflap": "NextFLAP aiplan4eu/up-nextflap@596b1422a7bb"}


def compiled(site: Path, folder: Path) -> tuple[str, str]:
    done = CliRunner().invoke(cli, ["compile", str(site), "-o", str(folder), "--json"])
    assert done.exit_code == 0, done.output
    return (folder / "domain.pddl").read_text(), (folder / "problem.pddl").read_text()


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_planner_solves_product_a_and_val_accepts_the_plan(planner, require_planner):
    require_planner(planner)
    result = plan_site(ROOT / "examples" / "product_a.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True and result["validator"] == "VAL"
    assert result["n_actions"] >= 4 and result["makespan"] > 0
    assert result["version"].startswith(VERSIONS[planner])


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_planner_solves_a_site_with_a_join_of_three_parents(planner, require_planner):
    require_planner(planner)
    result = plan_site(FIXTURES / "join_site.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True
    assert result["n_updates"] >= 1  # the activation of the joined step


@pytest.mark.parametrize("planner", PLANNERS)
def test_the_planner_plans_with_the_numeric_travel_fluent_on_python_3(planner, require_planner,
                                                                      tmp_path):
    """product_a with a travel block: navigate lasts travel_time(from, to), a numeric fluent
    given in the initial state (what the sea-bass translator crashed on)."""
    require_planner(planner)
    text = (ROOT / "examples" / "product_a.gis").read_text()
    site = tmp_path / "travel.gis"
    site.write_text(text.replace("human human1\n", "human human1\ntravel { within room 7 "
                                 "between rooms 15 }\n", 1))
    domain, problem = compiled(site, tmp_path / "pddl")
    assert ":numeric-fluents" in domain and "(= (travel_time " in problem
    result = run_task(PlanTask(planner, domain, problem, timeout=60))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True
    navigates = [a for a in result.plan.actions if a.name == "navigate"]
    assert navigates and all(a.duration == pytest.approx(7) for a in navigates)


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_planner_that_does_not_finish_is_ended_at_its_deadline(planner, require_planner,
                                                                 tmp_path):
    """The full grippers problem (25 steps) is far beyond a second of planning for both;
    for TFD the deadline covers its three stages (translate alone takes about a second)."""
    require_planner(planner)
    domain, problem = compiled(ROOT / "examples" / "custom_grippers.gis", tmp_path / "pddl")
    t0 = time.monotonic()
    result = run_task(PlanTask(planner, domain, problem, timeout=1.0), keep_dir=tmp_path / "run")
    elapsed = time.monotonic() - t0
    assert result.status is Status.TIMEOUT, result.message
    assert "deadline" in result.message or "killed at the hard limit" in result.message
    # the loose bound: a loaded machine; the point is that it does not run on
    assert result.wall_time < 1.0 + grace_for(1.0) + TERM_GRACE + 3
    assert elapsed < 30
    assert not _still_running(tmp_path / "run")  # no stage is left behind


@pytest.mark.parametrize("planner", PLANNERS)
def test_anytime_is_an_explicit_setting_and_still_gives_a_valid_plan(planner, require_planner,
                                                                    tmp_path):
    backend = require_planner(planner)
    assert backend.capabilities.anytime is True
    domain, problem = compiled(ROOT / "examples" / "product_a.gis", tmp_path)
    first = run_task(PlanTask(planner, domain, problem, timeout=3))
    anytime = run_task(PlanTask(planner, domain, problem, timeout=3, anytime=True))
    assert first.status is Status.SOLVED and first.anytime is False, first.message
    assert anytime.status is Status.SOLVED and anytime.anytime is True, anytime.message
    assert anytime.val_ok is True
    assert anytime.makespan <= first.makespan + 1e-6  # it keeps the best plan it found
