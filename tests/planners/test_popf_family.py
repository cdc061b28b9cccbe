"""What is special to POPF and OPTIC as gisdsl builds them (the tests every installed
planner passes are in test_installed_planners.py)."""

from __future__ import annotations

from pathlib import Path

from gisdsl.planners import PlanTask, Status, run_task
from planner_testkit import read


def test_optic_anytime_is_an_explicit_setting_and_its_default_is_the_first_plan(study_planner):
    backend = study_planner("optic")
    assert backend.capabilities.anytime is True
    argv = backend.command(Path("d.pddl"), Path("p.pddl"), 10, 1, Path("."), False, None)
    assert argv[1:] == ["-N", "d.pddl", "p.pddl"]
    argv = backend.command(Path("d.pddl"), Path("p.pddl"), 10, 1, Path("."), True, None)
    assert argv[1:] == ["d.pddl", "p.pddl"]
    first = run_task(PlanTask("optic", read("gpp-domain.pddl"), read("gpp-small.pddl"), timeout=5))
    anytime = run_task(PlanTask("optic", read("gpp-domain.pddl"), read("gpp-small.pddl"),
                                timeout=3, anytime=True))
    assert first.status is Status.SOLVED and first.anytime is False, first.message
    assert anytime.status is Status.SOLVED and anytime.anytime is True, anytime.message
    assert anytime.val_ok is True
    assert anytime.makespan <= first.makespan + 1e-6  # it keeps the best plan it found


def test_popf_is_not_anytime_so_an_anytime_request_runs_it_as_usual(study_planner):
    backend = study_planner("popf")
    assert backend.capabilities.anytime is False
    result = run_task(PlanTask("popf", read("gpp-domain.pddl"), read("gpp-small.pddl"),
                               timeout=20, anytime=True))
    assert result.status is Status.SOLVED and result.anytime is False, result.message
    assert result.val_ok is True
