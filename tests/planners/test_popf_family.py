"""POPF and OPTIC as gisdsl builds them (`gisdsl planners install popf optic`), on real
sites, every plan checked by the real VAL. Skipped where they are not installed, failed
when GISDSL_REQUIRE_PLANNERS names them (CI)."""

from __future__ import annotations

import json
import os
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from gisdsl.cli import cli
from gisdsl.planners import PlanTask, Status, run_task
from gisdsl.planners.isolate import TERM_GRACE
from planner_testkit import FIXTURES, read

ROOT = Path(__file__).resolve().parents[2]
FAMILY = ["popf", "optic"]


def plan_site(site: Path, planner: str, *args: str) -> dict:
    result = CliRunner().invoke(cli, ["plan", str(site), "--planner", planner, "--json", *args])
    assert result.exit_code in (0, 1), result.output
    return json.loads(result.stdout)["result"]


@pytest.mark.parametrize("planner", FAMILY)
def test_the_planner_solves_product_a_and_val_accepts_the_plan(planner, require_planner):
    require_planner(planner)
    result = plan_site(ROOT / "examples" / "product_a.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True and result["validator"] == "VAL"
    assert result["n_actions"] >= 4 and result["makespan"] > 0
    assert result["version"].startswith(("fmrico/popf@34fbafef91e7", "roveri-marco/optic@770a60c4e0c0"))


@pytest.mark.parametrize("planner", FAMILY)
def test_the_planner_solves_a_site_with_a_join_of_three_parents(planner, require_planner):
    require_planner(planner)
    result = plan_site(FIXTURES / "join_site.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True
    assert result["n_updates"] >= 1  # the activation of the joined step


@pytest.mark.parametrize("planner", FAMILY)
def test_the_planner_plans_with_the_numeric_travel_fluent(planner, require_planner):
    require_planner(planner)
    result = plan_site(FIXTURES / "travel_site.gis", planner, "--timeout", "60")
    assert result["status"] == "solved", result["message"]
    assert result["val_ok"] is True
    navigate = [a for a in result["plan"] if a["name"] == "navigate"]
    assert navigate and {a["duration"] for a in navigate} <= {5.0, 15.0}  # travel_time, not 10


@pytest.mark.parametrize("planner", FAMILY)
def test_a_planner_that_does_not_finish_is_killed_at_its_deadline(planner, require_planner,
                                                                  tmp_path):
    """The full grippers problem (25 steps) is far beyond a second of search."""
    require_planner(planner)
    compiled = CliRunner().invoke(cli, ["compile", str(ROOT / "examples" / "custom_grippers.gis"),
                                        "-o", str(tmp_path), "--json"])
    assert compiled.exit_code == 0, compiled.output
    task = PlanTask(planner, (tmp_path / "domain.pddl").read_text(),
                    (tmp_path / "problem.pddl").read_text(), timeout=1.0)
    t0 = time.monotonic()
    result = run_task(task, keep_dir=tmp_path / "run")
    elapsed = time.monotonic() - t0
    assert result.status is Status.TIMEOUT, result.message
    assert "killed at the hard limit" in result.message
    # the kill comes at the deadline: 1 s, then TERM_GRACE to SIGKILL; the bound is loose
    # because the machine may be loaded, the point is that it does not run on
    assert result.wall_time < 1.0 + TERM_GRACE + 3
    assert elapsed < 30
    assert not _still_running(tmp_path / "run")


def _still_running(folder: Path) -> bool:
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


def test_optic_anytime_is_an_explicit_setting_and_its_default_is_the_first_plan(require_planner):
    backend = require_planner("optic")
    assert backend.capabilities.anytime is True
    argv = backend.command(Path("d.pddl"), Path("p.pddl"), 10, 1, Path("."), False, None)
    assert argv[1:] == ["-N", "d.pddl", "p.pddl"]
    argv = backend.command(Path("d.pddl"), Path("p.pddl"), 10, 1, Path("."), True, None)
    assert argv[1:] == ["d.pddl", "p.pddl"]
    result = run_task(PlanTask("optic", read("gpp-domain.pddl"), read("gpp-small.pddl"),
                               timeout=5, anytime=True))
    assert result.status is Status.SOLVED and result.anytime is True, result.message
    assert result.val_ok is True
