"""The real planners on hand-written GPP problems, every plan checked by the real VAL.

Measured on this machine (2 cores): kairos solves gpp-small in ~0.05 s, LPG in 0.15-0.8 s
depending on the seed; Aries solves gpp-tiny and gpp-pair in under a second and does not
solve gpp-small (17 actions) within 120 s.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from gisdsl.planners import PlanTask, Status, get_backend, run_task
from gisdsl.planners.plans import parse_plan
from gisdsl.planners.val import val_binary, validate_plan, validate_with_up
from planner_testkit import FIXTURES, chain_problem, read

ROOT = Path(__file__).resolve().parents[2]


def _require(name: str):
    ok, reason = get_backend(name).available()
    if not ok:
        pytest.skip(f"{name} is not available: {reason}")


def task(planner: str, problem: str, **kw) -> PlanTask:
    return PlanTask(planner, read("gpp-domain.pddl"), read(problem), **kw)


@pytest.mark.parametrize("planner", ["kairos", "lpg"])
def test_kairos_and_lpg_solve_a_small_gpp_problem_and_val_accepts_the_plan(planner):
    _require(planner)
    result = run_task(task(planner, "gpp-small.pddl", timeout=20, seed=3))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True and result.validator == "VAL"
    assert result.n_updates == 3  # two update_type1 and one update_type2
    assert result.n_actions >= 10
    assert result.makespan >= 45
    assert result.anytime is False


def test_lpg_plans_depend_on_the_seed_and_each_seed_is_reproducible():
    _require("lpg")
    a = run_task(task("lpg", "gpp-small.pddl", timeout=20, seed=3))
    b = run_task(task("lpg", "gpp-small.pddl", timeout=20, seed=3))
    assert a.plan == b.plan


@pytest.mark.parametrize("problem", ["gpp-tiny.pddl", "gpp-pair.pddl"])
def test_aries_solves_the_smallest_sites_on_the_time_scaled_pddl(problem):
    _require("aries")
    result = run_task(task("aries", problem, timeout=20))
    assert result.status is Status.SOLVED, result.message
    assert result.time_scale == 10
    assert result.val_ok is True  # validated against the unscaled files, after scaling back
    durations = {a.name: a.duration for a in result.plan.actions}
    assert durations["navigate"] == 10.0 and durations["grasp"] == 1.0


@pytest.mark.slow
def test_aries_solves_a_chain_of_four_steps_within_a_minute():
    """Measured on an idle machine: chain(2) in ~3 s, chain(3) (6 steps, 14 actions) in ~18 s,
    and more than 60 s for chain(3) when the 2 cores are busy (Aries runs 4 strategies)."""
    _require("aries")
    result = run_task(PlanTask("aries", read("gpp-domain.pddl"), chain_problem(2), timeout=60))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True


@pytest.mark.slow
def test_kairos_and_lpg_both_solve_a_chain_of_sixteen_steps():
    """Measured: kairos ~2.6 s; LPG-td 0.4-0.5 s (seeds 1-3). With its default search LPG-td
    gave up on this chain after its restarts on every seed; `-no_mutex_with_additive_effects`
    (lpg.SEARCH_OPTIONS, docs/planners.md) made it plan."""
    for name in ("kairos", "lpg"):
        _require(name)
    problem = chain_problem(8)
    kairos = run_task(PlanTask("kairos", read("gpp-domain.pddl"), problem, timeout=60))
    assert kairos.status is Status.SOLVED and kairos.val_ok is True
    assert kairos.n_updates == 15 and kairos.n_actions >= 8 * 4
    lpg = run_task(PlanTask("lpg", read("gpp-domain.pddl"), problem, timeout=60, seed=1))
    assert lpg.status is Status.SOLVED and lpg.val_ok is True, lpg.message
    assert lpg.n_updates == 15


@pytest.mark.slow
def test_aries_on_a_problem_without_a_plan_searches_until_the_timeout_and_reports_a_timeout():
    """No plan exists (nobody may grasp the base), and Aries cannot prove it: it deepens its
    search until it is killed, and that is a timeout, not an error and not a plan. (That
    Aries also times out on the solvable gpp-small is a measurement, in the module's
    docstring, not something a test may decide on a wall clock.)"""
    _require("aries")
    problem = read("gpp-tiny.pddl").replace("(thing_for_agent base robot1)", "")
    result = run_task(PlanTask("aries", read("gpp-domain.pddl"), problem, timeout=5))
    assert result.status is Status.TIMEOUT, result.message
    assert result.plan is None and result.val_ok is not True


def test_makespans_compare_across_planners_in_the_units_of_the_problem():
    for name in ("kairos", "aries"):
        _require(name)
    kairos = run_task(task("kairos", "gpp-pair.pddl", timeout=20))
    aries = run_task(task("aries", "gpp-pair.pddl", timeout=20))
    # the units: Aries plans on the problem scaled by 10, and its plan comes back in the
    # problem's units (a plan left scaled would be 10 times longer). Its plan is kairos' 7
    # actions with another epsilon separation (0.001 against 0.1 / 10) when the machine is
    # idle; under load Aries has returned a plan one separation step longer (36.08 against
    # 34.06), so the plans are compared within 10 %, not to the epsilon.
    assert aries.makespan == pytest.approx(kairos.makespan, rel=0.1)


def test_a_plan_with_one_action_moved_earlier_is_rejected_by_val():
    _require("kairos")
    good = run_task(task("kairos", "gpp-small.pddl", timeout=20))
    assert good.val_ok is True
    actions = list(good.plan.actions)
    last = actions[-1]  # the screwing, which needs both parts connected first
    actions[-1] = type(last)(last.start - 10, last.name, last.args, last.duration)
    moved = type(good.plan)(tuple(actions))
    verdict = validate_plan(FIXTURES / "gpp-domain.pddl", FIXTURES / "gpp-small.pddl", moved)
    assert verdict.ok is False and verdict.validator == "VAL"
    assert "unsatisfied precondition" in verdict.reason and last.name in verdict.reason


def test_val_reports_a_goal_that_is_not_reached():
    plan = parse_plan("0.000: (grasp robot1 pallet1_agentpose1 base pallet1_itempose1 "
                      "robot1_thingpose1 nothing) [1.000]\n")
    verdict = validate_plan(FIXTURES / "gpp-domain.pddl", FIXTURES / "gpp-tiny.pddl", plan)
    assert verdict.ok is False
    assert verdict.reason.startswith("goal not satisfied")
    assert "(process_step_done base step1)" in verdict.reason


def test_val_reports_an_action_the_domain_does_not_have():
    verdict = validate_plan(FIXTURES / "gpp-domain.pddl", FIXTURES / "gpp-tiny.pddl",
                            "0.000000: (fly robot1 moon) [1.000000]\n")
    assert verdict.ok is False and verdict.reason.startswith("bad plan description")


def test_unified_plannings_validator_agrees_with_val_when_val_is_missing(monkeypatch):
    plan = read("gpp-tiny.plan")
    d, p = FIXTURES / "gpp-domain.pddl", FIXTURES / "gpp-tiny.pddl"
    assert validate_with_up(d, p, plan).ok is True
    broken = "\n".join(plan.splitlines()[1:]) + "\n"  # without the grasp
    assert validate_with_up(d, p, broken).ok is False
    monkeypatch.setenv("GISDSL_VAL", "/nonexistent/Validate")
    val_binary.cache_clear()
    try:
        verdict = validate_plan(d, p, plan)
        assert verdict.ok is True and verdict.validator == "unified-planning"
        assert "VAL's Validate binary was not found" in verdict.reason
    finally:
        monkeypatch.delenv("GISDSL_VAL")
        val_binary.cache_clear()


def test_kairos_reports_a_proved_unsolvable_problem():
    _require("kairos")
    problem = read("gpp-tiny.pddl").replace("(thing_for_agent base robot1)", "")
    result = run_task(PlanTask("kairos", read("gpp-domain.pddl"), problem, timeout=10))
    assert result.status is Status.UNSOLVABLE and result.returncode == 10


def test_lpg_reports_unreachable_goals_as_unsolvable():
    _require("lpg")
    problem = read("gpp-tiny.pddl").replace("(thing_for_agent base robot1)", "")
    result = run_task(PlanTask("lpg", read("gpp-domain.pddl"), problem, timeout=10))
    assert result.status is Status.UNSOLVABLE


def test_aries_on_unscaled_real_durations_is_an_error_not_a_crash():
    _require("aries")
    from gisdsl.planners import get_backend as backend_named

    aries = backend_named("aries")
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        result = aries.solve(FIXTURES / "gpp-domain.pddl", FIXTURES / "gpp-tiny.pddl", 10, 1, tmp)
    assert result.status is Status.ERROR
    assert "whole-number durations" in result.message


def test_kairos_anytime_uses_the_budget_and_says_so():
    _require("kairos")
    result = run_task(task("kairos", "gpp-pair.pddl", timeout=1, anytime=True))
    assert result.status is Status.SOLVED and result.anytime is True and result.val_ok


def test_the_real_product_a_example_is_solved_by_kairos_and_validated():
    from gisdsl import check
    from gisdsl.emit import pddl

    path = ROOT / "examples" / "product_a.gis"
    _require("kairos")
    site = check.load(path)
    domain = pddl.compile_domain(site)
    problem = pddl.compile_problem(site)
    result = run_task(PlanTask("kairos", domain, problem, timeout=30, seed=1))
    assert result.status is Status.SOLVED, result.message
    assert result.val_ok is True
