"""A re-plan that VAL rejects (or a planner that crashes on one) ends the run with
`planner-error` and is recorded; nothing raises. The planner is a double here (this is a
unit test of the run loop); the first plan is kairos' real one."""

from __future__ import annotations

import gisdsl.planners as planners
from gisdsl.model import Execution, FailureRate
from gisdsl.planners.results import SolveResult, Status
from gisdsl.simulate.run import simulate_run

ALWAYS_FAILS = Execution(failures=(FailureRate("navigate", 0.999999),
                                   FailureRate("grasp", 0.999999)))


def _first(grippers_plan):
    return SolveResult("kairos", Status.SOLVED, grippers_plan, val_ok=True)


def test_a_replan_that_val_rejects_ends_the_run_with_a_planner_error_and_is_recorded(
        grippers, grippers_plan, monkeypatch):
    def rejected(task):
        return SolveResult(task.planner, Status.INVALID, grippers_plan, val_ok=False,
                           val_reason="precondition of grasp unsatisfied",
                           message="VAL rejects the plan: precondition of grasp unsatisfied")

    monkeypatch.setattr(planners, "run_task", rejected)
    trace = simulate_run(grippers.site, "kairos", seed=1, execution=ALWAYS_FAILS,
                         first=_first(grippers_plan))
    assert not trace.completed and trace.reason == "planner-error"
    assert trace.failures >= 1 and len(trace.calls) == 2
    last = trace.calls[-1]
    assert last.status == "invalid" and last.valid is False and "VAL" in last.message
    assert not any(a.plan == 1 for a in trace.executed)  # the rejected plan never ran


def test_a_planner_that_crashes_on_a_replan_ends_the_run_with_a_planner_error(
        grippers, grippers_plan, monkeypatch):
    monkeypatch.setattr(planners, "run_task", lambda task: SolveResult(
        task.planner, Status.CRASHED, message="killed by signal SIGSEGV"))
    trace = simulate_run(grippers.site, "kairos", seed=1, execution=ALWAYS_FAILS,
                         first=_first(grippers_plan))
    assert trace.reason == "planner-error" and trace.calls[-1].status == "crashed"
