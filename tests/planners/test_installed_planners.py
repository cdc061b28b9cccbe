"""Every planner `gisdsl planners install` builds (popf, optic, tfd, nextflap), on real
sites, every plan checked by the real VAL. Each test skips where its planner is not
installed, and fails instead when GISDSL_REQUIRE_PLANNERS names it (CI). What is special to
one planner is in test_popf_family.py and test_tfd_nextflap.py."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners.install import recipe_names, get_recipe
from gisdsl.planners.isolate import TERM_GRACE, grace_for
from planner_testkit import FIXTURES

ROOT = Path(__file__).resolve().parents[2]
INSTALLABLE = recipe_names()


def plan_site(site: Path, planner: str, *args: str) -> dict:
    """`gisdsl plan SITE --planner P --json`: the result."""
    result = CliRunner().invoke(cli, ["plan", str(site), "--planner", planner, "--json", *args])
    assert result.exit_code in (0, 1), result.output
    return json.loads(result.stdout)["result"]


def compiled(site: Path, folder: Path) -> tuple[str, str]:
    done = CliRunner().invoke(cli, ["compile", str(site), "-o", str(folder), "--json"])
    assert done.exit_code == 0, done.output
    return (folder / "domain.pddl").read_text(), (folder / "problem.pddl").read_text()


def still_running(folder: Path) -> bool:
    """Whether a process still has its working directory in `folder`."""
    target = str(folder.resolve())
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.readlink(entry / "cwd").startswith(target):
                    return True
            except OSError:
                continue
    return False


@pytest.mark.parametrize("planner", INSTALLABLE)
def test_the_planner_solves_product_a_and_val_accepts_the_plan(planner, study_planner):
    study_planner(planner)
    result = plan_site(ROOT / "examples" / "product_a.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True and result["validator"] == "VAL"
    assert result["n_actions"] >= 4 and result["makespan"] > 0
    pin = get_recipe(planner).pin
    assert f"{pin.repository}@{pin.short}" in result["version"]  # the pinned build ran


@pytest.mark.parametrize("planner", INSTALLABLE)
def test_the_planner_solves_a_site_with_a_join_of_three_parents(planner, study_planner):
    study_planner(planner)
    result = plan_site(FIXTURES / "join_site.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True
    assert result["n_updates"] >= 1  # the activation of the joined step


@pytest.mark.parametrize("planner", INSTALLABLE)
def test_the_planner_plans_with_the_numeric_travel_fluent_as_its_capabilities_say(
        planner, study_planner):
    backend = study_planner(planner)
    result = plan_site(FIXTURES / "travel_site.gis", planner, "--timeout", "60")
    if not backend.capabilities.numeric_fluents:
        assert result["status"] == "error" and "numeric fluents" in result["message"]
        return
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True
    navigate = [a for a in result["plan"] if a["name"] == "navigate"]
    assert navigate and {a["duration"] for a in navigate} <= {5.0, 15.0}  # travel_time, not 10


@pytest.mark.parametrize("planner", INSTALLABLE)
def test_a_planner_that_does_not_finish_is_ended_at_its_deadline(planner, study_planner,
                                                                 tmp_path):
    """The full extended grippers problem (25 steps) is far beyond a second of planning for
    each."""
    study_planner(planner)
    domain, problem = compiled(ROOT / "examples" / "grippers_extended.gis", tmp_path / "pddl")
    t0 = time.monotonic()
    result = run_task(PlanTask(planner, domain, problem, timeout=1.0), keep_dir=tmp_path / "run")
    elapsed = time.monotonic() - t0
    assert result.status is Status.TIMEOUT, result.message
    assert "deadline" in result.message or "killed at the hard limit" in result.message
    # a loose bound (the machine may be loaded): the point is that it does not run on
    assert result.wall_time < 1.0 + grace_for(1.0) + TERM_GRACE + 3
    assert elapsed < 30
    assert not still_running(tmp_path / "run")  # nothing it started is left behind
