"""One run with smooth re-planning (`--replan smooth`): the loop of `run.simulate_run` when a
failure stops only what depends on it (`smooth.SmoothFloor`).

The run's first plan goes on the floor at time 0. The floor runs until an action fails (or
until it is quiet). At a failure the actions that wait for it are cancelled, and, unless
the actions that go on will do every goal step left by themselves, the planner is called at
that instant on the state the survivors will leave (`SmoothFloor.projection`), with the
same limits as every call. With `plan_time` the floor goes on while the planner thinks: the
re-plan joins the floor when the call's cost has passed, and a failure meanwhile triggers
the next re-plan at once. The end reasons are the blocking mode's; a run that ends while
survivors still run (no plan found, `max-replans`) lets them end first, so the trace holds
every action that started. The draws are made as each plan arrives, in plan order, from the
run's one `rng`, exactly as in the blocking mode: both modes meet the same floor until the
first failure.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from gisdsl.simulate.replan import remaining_goal
from gisdsl.simulate.smooth import SmoothFloor
from gisdsl.simulate.state import State
from gisdsl.simulate.trace import Trace

if TYPE_CHECKING:
    from gisdsl.planners.results import SolveResult
    from gisdsl.simulate.run import PlannerCalls, FloorRun


def smooth_run(caller: "PlannerCalls", run: "FloorRun", first: "SolveResult | None",
               horizon: int | None, max_replans: int) -> Trace:
    """Simulate one run with smooth re-planning (see the module docstring)."""
    from gisdsl.simulate.run import _END_OF, _replan_text

    prepared = caller.prepared
    floor = SmoothFloor(State.from_problem(prepared.first_problem))
    calls: list = []
    late: list[int] = []  # failures while the planner thought: the next re-plan is due

    def finish(reason: str) -> Trace:
        floor.run(stop_at_failure=False)  # the survivors end
        executed = floor.executed()
        return Trace(reason == "completed", reason, executed, tuple(calls),
                     sum(a.failed for a in executed))

    problem_text = prepared.problem_text
    while True:
        index = len(calls)
        result = first if index == 0 and first is not None else caller.solve(problem_text,
                                                                              index)
        calls.append(caller.record(result, index, floor.now, problem_text))
        plan = result.plan if result.solved else None
        if plan is None:
            return finish(_END_OF.get(result.status, "planner-error"))
        cost = caller.cost(calls[-1])
        if cost:
            late = floor.run(until=floor.now + cost, stop_at_failure=False)
        floor.add_plan(plan.actions, *run.received(plan.actions), floor.now, index,
                       prepared.shared)
        state, reason = _next_state(floor, prepared, index, bool(late))
        late = []
        while state is None and reason is None:  # the survivors finish the job: go on
            state, reason = _next_state(floor, prepared, index, False)
        if reason is not None:
            return finish(reason)
        if index >= max_replans:
            return finish("max-replans")
        problem_text = _replan_text(prepared, state, horizon, index + 1, caller.seed,
                                    run.scenario.name, floor.now)


def _next_state(floor: SmoothFloor, prepared, index: int, failed: bool
                ) -> tuple[State | None, str | None]:
    """Run the floor to the next failure (unless one is due already) or until it is quiet:
    the state to re-plan from, or the reason the run ends, or neither (a failure after
    which the survivors still do every goal step left)."""
    failed = failed or bool(floor.run())
    if failed:
        floor.cancel_dependents()
        projected = floor.projection()
        if not remaining_goal(projected, prepared.targets, prepared.order):
            return None, None
        return projected, None
    if not remaining_goal(floor.state, prepared.targets, prepared.order):
        return None, "completed"
    for k in floor.blocked():  # a plan that cannot go on: re-plan from the quiet state
        floor.actions[k].cancelled = True
    if not any(a.plan_index == index and a.end_at is not None for a in floor.actions):
        return None, "stuck"
    return floor.state.copy(), None
